#pragma once
// Both sides (issue 9 item 3): the game models a cut-in from the adjacent lane on the LEFT of the
// ego lane (origin lane centre l_target + W_lane, steering SteerRight towards l_target). A cut-in
// from the right is solved by the same game on the mirrored scene: every lateral position is
// reflected at the ego lane's centre, l -> 2 l_target - l, the game runs unchanged, and the
// predicted states are reflected back. The mirror is applied only at the game's input and output
// (scene, one-step prediction, role trajectories); for the left side it is the identity and no
// arithmetic is done, so left-side results are bit-identical to the unmirrored game.

#include <cstdint>

#include "ecodrive/game/actions.hpp"
#include "ecodrive/game/game.hpp"
#include "ecodrive/params.hpp"
#include "ecodrive/vehicle.hpp"

namespace ecodrive::game {

/// The adjacent lane a cut-in vehicle comes from, seen from the ego lane.
enum class Side : std::uint8_t {
  kLeft = 0,   ///< l > l_target: the game's own frame
  kRight = 1,  ///< l < l_target: solved on the mirrored scene
};

/// Side of a vehicle at lateral position l (l >= l_target: left, the game's frame).
Side side_of(const GameParams& p, double l);

/// State x in the game's frame for a cut-in from `side` (l reflected at l_target for kRight;
/// the identity for kLeft). The reflection is its own inverse: it also maps back.
VehicleState mirror_state(const GameParams& p, Side side, const VehicleState& x);

/// The whole scene (both players and the traffic) in the game's frame for `side`.
GameScene mirror_scene(const GameParams& p, Side side, const GameScene& scene);

/// solve_game on the scene mirrored for `side` (the sequences then hold the game-frame actions:
/// SteerRight moves towards the ego lane on either side).
GameStatus solve_game_sided(const GameParams& p, const Geometry& g, const GameScene& scene, Side side,
                            GameWorkspace& ws, GameSolution& sol);

/// step_with_action for a vehicle on `side`: x mirrored into the game's frame, one step of the
/// game-frame action a, the result mirrored back (eqn prediction_residue on either side).
VehicleState step_with_action_sided(const GameParams& p, const Geometry& g, Action a, const VehicleState& x, double dt,
                                    Side side);

/// action_input for a vehicle on `side`: the input of the game-frame action a at the mirrored
/// state, its lateral speed mirrored back (the SIL agent's input on either side).
VehicleInput action_input_sided(const GameParams& p, const Geometry& g, Action a, const VehicleState& x, double dt,
                                Side side);

}  // namespace ecodrive::game
