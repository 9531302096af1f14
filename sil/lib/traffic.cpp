// Constant-speed traffic and the initial cut-in scene of the SIL.
#include "ecodrive_sil/traffic.hpp"

namespace ecodrive::sil {

VehicleState traffic_step(const VehicleState& x, double dt) {
  return kinematics_step(x, VehicleInput{0.0, 0.0}, dt);
}

game::GameScene cutin_scenario(const Geometry& g, const GameParams& gp, const CutinScenarioConfig& c) {
  game::GameScene s{};
  const double left = gp.l_target_m + g.lane_width_m;
  s.ego = VehicleState{0.0, c.ego_v0, gp.l_target_m};
  s.cutin = VehicleState{c.cutin_s0, c.others_v0, left};
  s.traffic[0] = VehicleState{s.ego.s + c.ego_headway0 + g.length_m, c.others_v0, gp.l_target_m};
  s.traffic[1] = VehicleState{c.cutin_s0 + c.cutin_headway0 + g.length_m, c.others_v0, left};
  s.n_traffic = 2;
  return s;
}

void traffic_advance(game::GameScene& scene, double dt) {
  for (int i = 0; i < scene.n_traffic; ++i) { scene.traffic[i] = traffic_step(scene.traffic[i], dt); }
}

}  // namespace ecodrive::sil
