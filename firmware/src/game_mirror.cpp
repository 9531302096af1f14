// Both sides: the game's mirror at its input and output (game/mirror.hpp).
#include "ecodrive/game/mirror.hpp"

namespace ecodrive::game {

Side side_of(const GameParams& p, double l) { return (l >= p.l_target_m) ? Side::kLeft : Side::kRight; }

VehicleState mirror_state(const GameParams& p, Side side, const VehicleState& x) {
  if (side == Side::kLeft) { return x; }
  VehicleState m = x;
  m.l = 2.0 * p.l_target_m - x.l;
  return m;
}

GameScene mirror_scene(const GameParams& p, Side side, const GameScene& scene) {
  if (side == Side::kLeft) { return scene; }
  GameScene m = scene;
  m.ego = mirror_state(p, side, scene.ego);
  m.cutin = mirror_state(p, side, scene.cutin);
  for (int i = 0; i < kMaxTraffic; ++i) { m.traffic[i] = mirror_state(p, side, scene.traffic[i]); }
  return m;
}

GameStatus solve_game_sided(const GameParams& p, const Geometry& g, const GameScene& scene, Side side,
                            GameWorkspace& ws, GameSolution& sol) {
  if (side == Side::kLeft) { return solve_game(p, g, scene, ws, sol); }
  const GameScene mirrored = mirror_scene(p, side, scene);
  return solve_game(p, g, mirrored, ws, sol);
}

VehicleState step_with_action_sided(const GameParams& p, const Geometry& g, Action a, const VehicleState& x, double dt,
                                    Side side) {
  if (side == Side::kLeft) { return step_with_action(p, g, a, x, dt); }
  return mirror_state(p, side, step_with_action(p, g, a, mirror_state(p, side, x), dt));
}

VehicleInput action_input_sided(const GameParams& p, const Geometry& g, Action a, const VehicleState& x, double dt,
                                Side side) {
  if (side == Side::kLeft) { return action_input(p, g, a, x, dt); }
  VehicleInput u = action_input(p, g, a, mirror_state(p, side, x), dt);
  u.v_l = -u.v_l;
  return u;
}

}  // namespace ecodrive::game
