// Cut-in-aware prediction of the preceding vehicle (eqns crossing_step, subset_roles,
// fused_prediction) and the chance-constraint role selection.
#include "ecodrive/cutin_prediction.hpp"

namespace ecodrive {
namespace {

constexpr double abs_of(double x) { return (x < 0.0) ? -x : x; }

}  // namespace

int find_cutin_candidate(const ModelParams& p, const VehicleState& ego, const TrackedObject* objects, int n) {
  const Geometry& g = p.geometry;
  int best = -1;
  double best_ds = 0.0;
  for (int i = 0; i < n; ++i) {
    const TrackedObject& o = objects[i];
    if (!o.valid) { continue; }
    const double dl = abs_of(o.x.l - ego.l);
    const double ds = o.x.s - ego.s;
    const bool adjacent = (dl >= p.game.lane_done_m) && (dl <= 1.5 * g.lane_width_m);
    const bool near = (ds >= -p.cutin.look_behind_m) && (ds <= p.cutin.look_ahead_m);
    if (!adjacent || !near || (best >= 0 && abs_of(ds) >= best_ds)) { continue; }
    const int ahead = find_predecessor(g, o.x, objects, n);
    const bool blocked = (ahead >= 0) && (objects[ahead].x.s - o.x.s - g.length_m <= p.cutin.blocked_gap_m);
    if (blocked) {
      best = i;
      best_ds = abs_of(ds);
    }
  }
  return best;
}

void predict_role_trajectory(const ModelParams& p, const game::GameSolution& sol, game::Role role,
                             const VehicleState& x0, double elapsed_s, VehicleState* out) {
  const double dt = p.mpc.dt_s;
  out[0] = x0;
  for (int k = 0; k < kMpcHorizon; ++k) {
    // Game step whose action is held at fine step k (clamped to the last one by cutin_action).
    const double t_game = elapsed_s + dt * static_cast<double>(k);
    const int step = static_cast<int>(t_game / p.game.dt_s + 1e-9);
    const game::Action a = game::cutin_action(sol, role, step);
    out[k + 1] = game::step_with_action(p.game, p.geometry, a, out[k], dt);
  }
}

int crossing_step(const Geometry& g, const VehicleState* cut, double ego_l) {
  for (int k = 1; k <= kMpcHorizon; ++k) {
    if (abs_of(cut[k].l - ego_l) <= 0.5 * g.lane_width_m) { return k; }
  }
  return -1;
}

bool cuts_in_front(const VehicleState* cut, const double* ego_s_nocutin, int k_cross, double delta_s) {
  if (k_cross < 1) { return false; }
  for (int k = k_cross; k <= kMpcHorizon; ++k) {
    if (cut[k].s - ego_s_nocutin[k] >= delta_s) { return true; }
  }
  return false;
}

void fuse_prediction(const PredecessorPrediction& nocutin, const VehicleState* cut, int k_cross,
                     PredecessorPrediction& out) {
  for (int k = 0; k <= kMpcHorizon; ++k) {
    const bool after = (k_cross >= 1) && (k >= k_cross);
    out.s[k] = after ? cut[k].s : nocutin.s[k];
    out.v[k] = after ? cut[k].v : nocutin.v[k];
  }
  // From the crossing step on somebody is ahead even when no predecessor was.
  out.present = nocutin.present || (k_cross >= 1);
  if (!nocutin.present) {
    // Before the crossing nobody is ahead: carry the cut-in's position backwards so the
    // reference is defined; those steps carry no safety meaning (the cut-in is still outside).
    for (int k = 0; (k_cross >= 1) && (k < k_cross); ++k) {
      out.s[k] = cut[k_cross].s;
      out.v[k] = cut[k_cross].v;
    }
  }
}

void select_enforced_roles(const double* probability, int count, double eta, bool* enforce) {
  for (int i = 0; i < count; ++i) { enforce[i] = true; }
  double dropped = 0.0;
  // Drop the least likely roles first (bounded: count passes over count entries).
  for (int pass = 0; pass < count; ++pass) {
    int least = -1;
    for (int i = 0; i < count; ++i) {
      if (enforce[i] && (least < 0 || probability[i] < probability[least])) { least = i; }
    }
    if (least < 0 || dropped + probability[least] > eta) { break; }
    // Never drop the last role.
    int kept = 0;
    for (int i = 0; i < count; ++i) { kept += enforce[i] ? 1 : 0; }
    if (kept <= 1) { break; }
    enforce[least] = false;
    dropped += probability[least];
  }
}

}  // namespace ecodrive
