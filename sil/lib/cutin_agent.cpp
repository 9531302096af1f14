// SIL cut-in vehicle: 2 Hz game re-solve with zero-order hold, then OVM car following.
#include "ecodrive_sil/cutin_agent.hpp"

#include <cmath>
#include <cstdlib>

#include "ecodrive/ovm.hpp"

namespace ecodrive::sil {

namespace {

double clamp(double x, double lo, double hi) { return (x < lo) ? lo : ((x > hi) ? hi : x); }

/// Longitudinal command after the cut-in: OVM on the nearest vehicle ahead in the same lane
/// (eqn determine_preceding_vehicle among the ego and the traffic), free road otherwise.
double follow_accel(const CutinAgent& a, const game::GameScene& w) {
  const Geometry& g = a.cfg.geometry;
  double best_h = 1.0e9;
  double best_v = a.cfg.ovm.v_max;
  const VehicleState* cands[1 + game::kMaxTraffic];
  int n = 0;
  cands[n++] = &w.ego;
  for (int i = 0; i < w.n_traffic; ++i) { cands[n++] = &w.traffic[i]; }
  for (int i = 0; i < n; ++i) {
    const double h = cands[i]->s - a.x.s - g.length_m;
    if (h >= 0.0 && std::fabs(cands[i]->l - a.x.l) <= g.width_m && h < best_h) {
      best_h = h;
      best_v = cands[i]->v;
    }
  }
  return ovm_accel(a.cfg.ovm, best_h, a.x.v, best_v);
}

}  // namespace

void agent_reset(CutinAgent& a, const AgentConfig& cfg, const VehicleState& x0) {
  a.cfg = cfg;
  a.x = x0;
  a.side = game::side_of(cfg.game, x0.l);
  a.phase = AgentPhase::kGame;
  a.held_action = game::Action::kMaintain;
  a.last_solution = game::GameSolution{};
  a.step = 0;
  a.solves = 0;
  a.finished_t = -1.0;
  a.rng.seed(cfg.seed);
  if (!a.ws) { a.ws = std::make_unique<game::GameWorkspace>(); }
}

VehicleState agent_step(CutinAgent& a, const game::GameScene& world_now, double t, double dt) {
  const GameParams& gp = a.cfg.game;
  const Geometry& g = a.cfg.geometry;
  VehicleInput u{};
  if (a.phase == AgentPhase::kGame) {
    if (a.step % game::replan_steps(gp, dt) == 0) {
      game::GameScene scene = world_now;
      scene.cutin = a.x;
      if (game::solve_game_sided(gp, g, scene, a.side, *a.ws, a.last_solution) == game::GameStatus::kOk) {
        a.held_action = game::cutin_action(a.last_solution, a.cfg.role, 0);
      }  // on an error the previous action stays held (last_solution.status says why)
      ++a.solves;
    }
    u = game::action_input_sided(gp, g, a.held_action, a.x, dt, a.side);
  } else {
    const double v_lat = 0.5 * g.lane_width_m;
    u.v_l = clamp((gp.l_target_m - a.x.l) / dt, -v_lat, v_lat);
    const double acc = follow_accel(a, world_now);
    u.a = clamp(acc, std::fmin((gp.v_min - a.x.v) / dt, 0.0), std::fmax((gp.v_max - a.x.v) / dt, 0.0));
  }
  VehicleState x = kinematics_step(a.x, u, dt);
  if (a.cfg.noise) {
    std::normal_distribution<double> n01(0.0, 1.0);
    x.s += std::sqrt(a.cfg.noise_w[0]) * n01(a.rng);
    x.v += std::sqrt(a.cfg.noise_w[1]) * n01(a.rng);
    x.l += std::sqrt(a.cfg.noise_w[2]) * n01(a.rng);
  }
  a.x = x;
  if (a.phase == AgentPhase::kGame && std::fabs(x.l - gp.l_target_m) < gp.lane_done_m) {
    a.phase = AgentPhase::kFollow;
    a.finished_t = t + dt;
  }
  ++a.step;
  return x;
}

}  // namespace ecodrive::sil
