// One solve of the leader-follower game (eqns game_running_reward, determine_preceding_vehicle,
// cum_reward, follower_decision_strategy, leader_decision_strategy).
#include <cmath>
#include <cstdint>

#include "ecodrive/game/game.hpp"

namespace ecodrive::game {

namespace {

constexpr double kBig = 1.0e300;

bool finite(double x) { return std::isfinite(x); }

bool finite_state(const VehicleState& x) { return finite(x.s) && finite(x.v) && finite(x.l); }

double absd(double x) { return (x < 0.0) ? -x : x; }

GameStatus check_params(const GameParams& p, const Geometry& g) {
  bool ok = finite(p.dt_s) && p.dt_s > 0.0 && finite(p.lambda) && p.lambda > 0.0 && p.lambda <= 1.0;
  ok = ok && finite(p.a_mild) && finite(p.a_hard) && finite(p.tau_desired_s) && p.tau_desired_s >= 0.0;
  ok = ok && finite(p.v_min) && finite(p.v_max) && p.v_max > 0.0 && p.v_min <= p.v_max;
  ok = ok && finite(p.l_target_m) && finite(p.follower_rel_tol) && p.follower_rel_tol >= 0.0;
  for (int i = 0; i < 6; ++i) { ok = ok && finite(p.omega[i]) && p.omega[i] >= 0.0; }
  ok = ok && finite(g.length_m) && g.length_m > 0.0 && finite(g.width_m) && g.width_m > 0.0;
  ok = ok && finite(g.lane_width_m) && g.lane_width_m > 0.0;
  ok = ok && p.collision_substeps >= 1 && p.collision_substeps <= kMaxCollisionSubsteps;
  return ok ? GameStatus::kOk : GameStatus::kInvalidParams;
}

GameStatus check_scene(const GameScene& sc) {
  if (sc.n_traffic < 0 || sc.n_traffic > kMaxTraffic) { return GameStatus::kInvalidScene; }
  bool ok = finite_state(sc.ego) && finite_state(sc.cutin);
  for (int i = 0; i < sc.n_traffic; ++i) { ok = ok && finite_state(sc.traffic[i]); }
  return ok ? GameStatus::kOk : GameStatus::kInvalidScene;
}

/// Constants of one solve shared by all evaluations.
struct Context {
  const GameParams* p;
  const Geometry* g;
  double discount[kHorizon];   // lambda^k
  double coll_value[32];       // -omega1 sum_{k in mask} lambda^k
  double head_value[32];       // -omega2 sum_{k in mask} lambda^k
  VehicleState traffic[kHorizon][kMaxTraffic];  // vehicles 2, 3 after step k
  VehicleState traffic0[kMaxTraffic];           // vehicles 2, 3 now
  int n_traffic;
  int sub;                                      // collision_substeps
};

/// One sequence seen step by step: state before and after step k and the step's input.
struct SeqView {
  const VehicleState* x[kHorizon];
  const VehicleState* prev[kHorizon];
  const VehicleInput* u[kHorizon];
};

void make_context(Context& c, const GameParams& p, const Geometry& g, const GameScene& sc) {
  c.p = &p;
  c.g = &g;
  double d = 1.0;
  for (int k = 0; k < kHorizon; ++k) {
    c.discount[k] = d;
    d *= p.lambda;
  }
  for (unsigned m = 0U; m < 32U; ++m) {
    double cv = 0.0;
    double hv = 0.0;
    for (int k = 0; k < kHorizon; ++k) {
      if (((m >> static_cast<unsigned>(k)) & 1U) != 0U) {
        cv -= p.omega[0] * c.discount[k];
        hv -= p.omega[1] * c.discount[k];
      }
    }
    c.coll_value[m] = cv;
    c.head_value[m] = hv;
  }
  c.n_traffic = sc.n_traffic;
  c.sub = p.collision_substeps;
  for (int i = 0; i < sc.n_traffic; ++i) { c.traffic0[i] = sc.traffic[i]; }
  for (int k = 0; k < kHorizon; ++k) {
    for (int i = 0; i < sc.n_traffic; ++i) {
      const double t = static_cast<double>(k + 1) * p.dt_s;
      c.traffic[k][i] = VehicleState{sc.traffic[i].s + sc.traffic[i].v * t, sc.traffic[i].v, sc.traffic[i].l};
    }
  }
}

/// Box overlap (r1): |ds| < L_veh and |dl| < W_veh.
bool overlap(const Geometry& g, const VehicleState& a, const VehicleState& b) {
  return absd(a.s - b.s) < g.length_m && absd(a.l - b.l) < g.width_m;
}

/// Box overlap at the inner instants j dt / sub (j = 1 .. sub-1) of a game step that starts at
/// a0, b0 with inputs ua, ub (the end of the step is checked by overlap()).
bool overlap_within(const Context& c, const VehicleState& a0, const VehicleInput& ua,
                    const VehicleState& b0, const VehicleInput& ub) {
  for (int j = 1; j < c.sub; ++j) {
    const double h = c.p->dt_s * static_cast<double>(j) / static_cast<double>(c.sub);
    if (overlap(*c.g, kinematics_step(a0, ua, h), kinematics_step(b0, ub, h))) { return true; }
  }
  return false;
}

/// r2 against one candidate preceding vehicle o (eqn determine_preceding_vehicle): o is eligible
/// when 0 <= h and |dl| <= W_veh; the minimum eligible headway is below v tau exactly when one
/// eligible headway is, so r2 is the OR over candidates.
bool too_close(const GameParams& p, const Geometry& g, const VehicleState& self, const VehicleState& o) {
  const double h = o.s - self.s - g.length_m;
  return h >= 0.0 && absd(o.l - self.l) <= g.width_m && h < self.v * p.tau_desired_s;
}

/// Roll out a trie (parents before children) and fill the per-sequence reward of every prefix.
template <class Table, int NNodes>
void rollout(const Context& c, const Table& t, const VehicleState& x0, PlayerNodes<NNodes>& nodes) {
  static_assert(Table::kNodes <= NNodes, "workspace too small for the table");
  const GameParams& p = *c.p;
  const Geometry& g = *c.g;
  nodes.x[0] = x0;
  nodes.u[0] = VehicleInput{0.0, 0.0};
  nodes.reward[0] = 0.0;
  nodes.traffic_coll[0] = 0U;
  nodes.traffic_head[0] = 0U;
  for (int n = 1; n < Table::kNodes; ++n) {
    const int par = t.parent[n];
    const int k = t.depth[n] - 1;
    const VehicleState& xp = nodes.x[par];
    const VehicleInput u = action_input(p, g, static_cast<Action>(t.action[n]), xp, p.dt_s);
    const VehicleState x = kinematics_step(xp, u, p.dt_s);
    bool coll = false;
    bool head = false;
    for (int i = 0; i < c.n_traffic; ++i) {
      coll = coll || overlap(g, x, c.traffic[k][i]);
      head = head || too_close(p, g, x, c.traffic[k][i]);
      if (!coll && c.sub > 1) {
        const VehicleState& t0 = (k == 0) ? c.traffic0[i] : c.traffic[k - 1][i];
        coll = overlap_within(c, xp, u, t0, VehicleInput{0.0, 0.0});
      }
    }
    const double r = -p.omega[0] * (coll ? 1.0 : 0.0) - p.omega[1] * (head ? 1.0 : 0.0) +
                     p.omega[2] * x.s + p.omega[3] * (x.v - p.v_max) / p.v_max -
                     p.omega[4] * absd(x.l - p.l_target_m) -
                     p.omega[5] * std::sqrt(u.a * u.a + u.v_l * u.v_l);
    nodes.x[n] = x;
    nodes.u[n] = u;
    nodes.reward[n] = nodes.reward[par] + c.discount[k] * r;
    const unsigned b = 1U << static_cast<unsigned>(k);
    nodes.traffic_coll[n] = static_cast<std::uint8_t>(nodes.traffic_coll[par] | (coll ? b : 0U));
    nodes.traffic_head[n] = static_cast<std::uint8_t>(nodes.traffic_head[par] | (head ? b : 0U));
  }
}

/// Subtree bounds of the inner ego nodes: for every inner node and step, the range of s and l
/// and the largest v over the sequences through the node.
void ego_bounds(GameWorkspace& ws, bool with_prev) {
  for (int n = 0; n < kEgoInnerNodes; ++n) {
    for (int k = 0; k < kHorizon; ++k) {
      ws.s_lo[n][k] = kBig;
      ws.s_hi[n][k] = -kBig;
      ws.l_lo[n][k] = kBig;
      ws.l_hi[n][k] = -kBig;
      ws.v_hi[n][k] = -kBig;
    }
  }
  for (int i = 0; i < kEgoSequences; ++i) {
    for (int j = -1; j < kHorizon - 1; ++j) {  // the root and the inner nodes on the path
      const int n = kEgoTable.inner[(j < 0) ? 0 : kEgoTable.path[i][j]];
      for (int k = 0; k < kHorizon; ++k) {
        // With sub-step collision checks the whole step counts: include the state before it
        // (s and l are monotone within a step since v >= v_min >= 0 there).
        for (int side = (with_prev ? 0 : 1); side < 2; ++side) {
          const int nd = (side == 1) ? kEgoTable.path[i][k] : ((k == 0) ? 0 : kEgoTable.path[i][k - 1]);
          const VehicleState& x = ws.ego.x[nd];
          if (x.s < ws.s_lo[n][k]) { ws.s_lo[n][k] = x.s; }
          if (x.s > ws.s_hi[n][k]) { ws.s_hi[n][k] = x.s; }
          if (x.l < ws.l_lo[n][k]) { ws.l_lo[n][k] = x.l; }
          if (x.l > ws.l_hi[n][k]) { ws.l_hi[n][k] = x.l; }
          if (x.v > ws.v_hi[n][k]) { ws.v_hi[n][k] = x.v; }
        }
      }
    }
  }
}

/// Pruning rule: can the cut-in sequence (states xc[k]) have a non-zero pairwise term with any
/// ego sequence through the inner node of inner index n? Needs, at one step, |dl| <= W_veh and
/// -L - v_e tau <= s_e - s_c <= L + v_c tau (closed, hence conservative).
bool may_interact(const Context& c, const GameWorkspace& ws, const SeqView& sc, int n) {
  const double L = c.g->length_m;
  const double W = c.g->width_m;
  const double tau = c.p->tau_desired_s;
  for (int k = 0; k < kHorizon; ++k) {
    const VehicleState& x = *sc.x[k];
    double s_lo = x.s;
    double s_hi = s_lo;
    double l_lo = x.l;
    double l_hi = l_lo;
    if (c.sub > 1) {  // the whole step, as in ego_bounds
      const VehicleState& xp = *sc.prev[k];
      s_lo = (xp.s < s_lo) ? xp.s : s_lo;
      s_hi = (xp.s > s_hi) ? xp.s : s_hi;
      l_lo = (xp.l < l_lo) ? xp.l : l_lo;
      l_hi = (xp.l > l_hi) ? xp.l : l_hi;
    }
    const bool lat = l_hi >= ws.l_lo[n][k] - W && l_lo <= ws.l_hi[n][k] + W;
    const double ve = (ws.v_hi[n][k] > 0.0) ? ws.v_hi[n][k] : 0.0;
    const double vc = (x.v > 0.0) ? x.v : 0.0;
    const bool lon = ws.s_hi[n][k] >= s_lo - L - ve * tau && ws.s_lo[n][k] <= s_hi + L + vc * tau;
    if (lat && lon) { return true; }
  }
  return false;
}

/// Pairwise terms of one pair as a bit mask (layout: kPair*Shift).
std::uint16_t eval_pair(const Context& c, const SeqView& a, const SeqView& e) {
  unsigned m = 0U;
  for (int k = 0; k < kHorizon; ++k) {
    const unsigned b = 1U << static_cast<unsigned>(k);
    const VehicleState& xc = *a.x[k];
    const VehicleState& xe = *e.x[k];
    bool coll = overlap(*c.g, xc, xe);
    if (!coll && c.sub > 1) { coll = overlap_within(c, *a.prev[k], *a.u[k], *e.prev[k], *e.u[k]); }
    if (coll) { m |= b << kPairCollShift; }
    if (too_close(*c.p, *c.g, xe, xc)) { m |= b << kPairEgoHeadShift; }
    if (too_close(*c.p, *c.g, xc, xe)) { m |= b << kPairCutHeadShift; }
  }
  return static_cast<std::uint16_t>(m);
}

/// Pairwise reward correction of a player: collision and headway steps not already penalised by
/// the traffic vehicles (r1, r2 are indicators, so a second cause adds nothing).
double pair_value(const Context& c, unsigned coll, unsigned head, unsigned tcoll, unsigned thead) {
  return c.coll_value[coll & ~tcoll & 31U] + c.head_value[head & ~thead & 31U];
}

double rel_tol(double q, double rel) { return rel * absd(q); }

/// Step-by-step view of cut-in sequence ci.
template <class Table>
void cut_view(const GameWorkspace& ws, const Table& ct, int ci, SeqView& v) {
  for (int k = 0; k < kHorizon; ++k) {
    const int n = ct.path[ci][k];
    v.x[k] = &ws.cut.x[n];
    v.prev[k] = &ws.cut.x[ct.parent[n]];
    v.u[k] = &ws.cut.u[n];
  }
}

/// Step-by-step view of ego sequence e.
void ego_view(const GameWorkspace& ws, int e, SeqView& v) {
  for (int k = 0; k < kHorizon; ++k) {
    const int n = kEgoTable.path[e][k];
    v.x[k] = &ws.ego.x[n];
    v.prev[k] = &ws.ego.x[kEgoTable.parent[n]];
    v.u[k] = &ws.ego.u[n];
  }
}

template <class Table>
void solve_with(const Context& c, const Table& ct, const GameScene& sc, GameWorkspace& ws,
                GameSolution& sol) {
  constexpr int kNc = Table::kSequences;
  constexpr int kNe = kEgoSequences;
  const GameParams& p = *c.p;
  rollout(c, ct, sc.cutin, ws.cut);
  rollout(c, kEgoTable, sc.ego, ws.ego);
  ego_bounds(ws, c.sub > 1);

  // Pass 1 (pruned): the follower min-terms of both games.
  for (int e = 0; e < kNe; ++e) { ws.min_pair_ego[e] = 0.0; }
  int evaluations = 0;
  for (int ci = 0; ci < kNc; ++ci) {
    SeqView xc{};
    cut_view(ws, ct, ci, xc);
    const int cleaf = ct.path[ci][kHorizon - 1];
    const unsigned ctc = ws.cut.traffic_coll[cleaf];
    const unsigned cth = ws.cut.traffic_head[cleaf];
    ws.row_active[ci] = may_interact(c, ws, xc, 0) ? 1U : 0U;
    double min_c = 0.0;
    int n = (ws.row_active[ci] != 0U) ? 1 : kEgoNodes;
    while (n < kEgoNodes) {  // preorder walk: each iteration advances n, so < kEgoNodes steps
      // Leaves are evaluated directly (the bound test costs as much as the pair itself).
      if (kEgoTable.depth[n] < kHorizon && !may_interact(c, ws, xc, kEgoTable.inner[n])) {
        n = kEgoTable.skip[n];
        continue;
      }
      if (kEgoTable.depth[n] == kHorizon) {
        const int e = kEgoTable.first_seq[n];
        SeqView xe{};
        ego_view(ws, e, xe);
        const unsigned m = eval_pair(c, xc, xe);
        ++evaluations;
        if (m != 0U) {
          const unsigned coll = (m >> kPairCollShift) & 31U;
          const int eleaf = kEgoTable.path[e][kHorizon - 1];
          const double vc = pair_value(c, coll, (m >> kPairCutHeadShift) & 31U, ctc, cth);
          const double ve = pair_value(c, coll, (m >> kPairEgoHeadShift) & 31U,
                                       ws.ego.traffic_coll[eleaf], ws.ego.traffic_head[eleaf]);
          if (vc < min_c) { min_c = vc; }
          if (ve < ws.min_pair_ego[e]) { ws.min_pair_ego[e] = ve; }
        }
      }
      ++n;
    }
    ws.min_pair_cut[ci] = min_c;
  }
  sol.pairs_total = kNc * kNe;
  const int screened = evaluations;

  // Game A: cut-in leader, ego follower. Q_f(e) = P_e + min_c pair_e (eqn follower_decision_strategy).
  {
    double qmax = -kBig;
    for (int e = 0; e < kNe; ++e) {
      ws.q_ego[e] = ws.ego.reward[kEgoTable.path[e][kHorizon - 1]] + ws.min_pair_ego[e];
      if (ws.q_ego[e] > qmax) { qmax = ws.q_ego[e]; }
    }
    const double thr = qmax - rel_tol(qmax, p.follower_rel_tol);
    int ns = 0;
    for (int e = 0; e < kNe; ++e) {
      if (ws.q_ego[e] >= thr) { ws.set_list[ns++] = static_cast<std::uint16_t>(e); }
    }
    const int lead = role_index(Role::kLeader);
    sol.ego_seq[lead] = ws.set_list[0];
    sol.ego_value[lead] = ws.q_ego[ws.set_list[0]];
    sol.follower_set_size[lead] = ns;
    // Pass 2: Q_l(c) = P_c + min_{e in U_f*} pair_c (eqn leader_decision_strategy); first max
    // wins. Pairs are re-evaluated (no pair table); rows that interact with nothing are skipped.
    int best = 0;
    double best_q = -kBig;
    for (int ci = 0; ci < kNc; ++ci) {
      const int cleaf = ct.path[ci][kHorizon - 1];
      double mn = 0.0;
      if (ws.row_active[ci] != 0U) {
        SeqView xc{};
        cut_view(ws, ct, ci, xc);
        for (int j = 0; j < ns; ++j) {
          SeqView xe{};
          ego_view(ws, ws.set_list[j], xe);
          const unsigned m = eval_pair(c, xc, xe);
          ++evaluations;
          const double v = pair_value(c, (m >> kPairCollShift) & 31U, (m >> kPairCutHeadShift) & 31U,
                                      ws.cut.traffic_coll[cleaf], ws.cut.traffic_head[cleaf]);
          if (v < mn) { mn = v; }
        }
      }
      const double q = ws.cut.reward[cleaf] + mn;
      if (q > best_q) {
        best_q = q;
        best = ci;
      }
    }
    sol.cutin_seq[lead] = static_cast<std::uint16_t>(best);
    sol.cutin_value[lead] = best_q;
  }

  // Game B: cut-in follower, ego leader.
  {
    double qmax = -kBig;
    for (int ci = 0; ci < kNc; ++ci) {
      ws.q_cut[ci] = ws.cut.reward[ct.path[ci][kHorizon - 1]] + ws.min_pair_cut[ci];
      if (ws.q_cut[ci] > qmax) { qmax = ws.q_cut[ci]; }
    }
    const double thr = qmax - rel_tol(qmax, p.follower_rel_tol);
    int ns = 0;
    for (int ci = 0; ci < kNc; ++ci) {
      if (ws.q_cut[ci] >= thr) { ws.set_list[ns++] = static_cast<std::uint16_t>(ci); }
    }
    const int fol = role_index(Role::kFollower);
    sol.cutin_seq[fol] = ws.set_list[0];
    sol.cutin_value[fol] = ws.q_cut[ws.set_list[0]];
    sol.follower_set_size[fol] = ns;
    for (int e = 0; e < kNe; ++e) { ws.q_ego[e] = 0.0; }
    for (int j = 0; j < ns; ++j) {
      const int ci = ws.set_list[j];
      if (ws.row_active[ci] == 0U) { continue; }
      SeqView xc{};
      cut_view(ws, ct, ci, xc);
      for (int e = 0; e < kNe; ++e) {
        SeqView xe{};
        ego_view(ws, e, xe);
        const unsigned m = eval_pair(c, xc, xe);
        ++evaluations;
        const int eleaf = kEgoTable.path[e][kHorizon - 1];
        const double v = pair_value(c, (m >> kPairCollShift) & 31U, (m >> kPairEgoHeadShift) & 31U,
                                    ws.ego.traffic_coll[eleaf], ws.ego.traffic_head[eleaf]);
        if (v < ws.q_ego[e]) { ws.q_ego[e] = v; }
      }
    }
    int best = 0;
    double best_q = -kBig;
    for (int e = 0; e < kNe; ++e) {
      const double q = ws.ego.reward[kEgoTable.path[e][kHorizon - 1]] + ws.q_ego[e];
      if (q > best_q) {
        best_q = q;
        best = e;
      }
    }
    sol.ego_seq[fol] = static_cast<std::uint16_t>(best);
    sol.ego_value[fol] = best_q;
  }
  sol.pair_evaluations = evaluations;
  sol.leader_pass_evaluations = evaluations - screened;
}

}  // namespace

const char* game_status_name(GameStatus s) {
  switch (s) {
    case GameStatus::kOk: return "ok";
    case GameStatus::kInvalidParams: return "invalid_params";
    case GameStatus::kInvalidScene: return "invalid_scene";
    case GameStatus::kInvalidArgument: return "invalid_argument";
    case GameStatus::kNotSolved: return "not_solved";
  }
  return "unknown";
}

bool cutin_between_lanes(const GameParams& p, const Geometry& g, double l) {
  const double to_target = absd(l - p.l_target_m);
  const double to_origin = absd(l - (p.l_target_m + g.lane_width_m));
  return !(to_target < p.lane_done_m) && !(to_origin < p.lane_keep_tol_m);
}

GameStatus solve_game(const GameParams& p, const Geometry& g, const GameScene& scene,
                      GameWorkspace& ws, GameSolution& sol) {
  sol = GameSolution{};
  GameStatus st = check_params(p, g);
  if (st == GameStatus::kOk) { st = check_scene(scene); }
  if (st != GameStatus::kOk) {
    sol.status = st;
    return st;
  }
  Context c{};
  make_context(c, p, g, scene);
  sol.cutin_between_lanes = cutin_between_lanes(p, g, scene.cutin.l);
  if (sol.cutin_between_lanes) {
    solve_with(c, kBetweenLanesTable, scene, ws, sol);
  } else {
    solve_with(c, kOwnLaneTable, scene, ws, sol);
  }
  sol.status = GameStatus::kOk;
  return GameStatus::kOk;
}

Action cutin_sequence_action(bool between_lanes, int seq, int k) {
  const int kk = (k < 0) ? 0 : ((k >= kHorizon) ? kHorizon - 1 : k);
  if (between_lanes) {
    if (seq < 0 || seq >= kBetweenLanesSequences) { return Action::kMaintain; }
    return static_cast<Action>(kBetweenLanesTable.actions[seq][kk]);
  }
  if (seq < 0 || seq >= kOwnLaneSequences) { return Action::kMaintain; }
  return static_cast<Action>(kOwnLaneTable.actions[seq][kk]);
}

Action cutin_action(const GameSolution& sol, Role r, int k) {
  if (sol.status != GameStatus::kOk || role_index(r) > 1) { return Action::kMaintain; }
  return cutin_sequence_action(sol.cutin_between_lanes, sol.cutin_seq[role_index(r)], k);
}

Action ego_action(const GameSolution& sol, Role r, int k) {
  if (sol.status != GameStatus::kOk || role_index(r) > 1) { return Action::kMaintain; }
  const int kk = (k < 0) ? 0 : ((k >= kHorizon) ? kHorizon - 1 : k);
  const int e = sol.ego_seq[role_index(r)];
  if (e >= kEgoSequences) { return Action::kMaintain; }
  return static_cast<Action>(kEgoTable.actions[e][kk]);
}

GameStatus predict_cutin(const GameParams& p, const Geometry& g, const GameSolution& sol, Role r,
                         const VehicleState& x0, double dt_fine, int steps, VehicleState* out) {
  if (sol.status != GameStatus::kOk) { return GameStatus::kNotSolved; }
  if (out == nullptr || steps < 0 || !(dt_fine > 0.0) || !finite(dt_fine) || role_index(r) > 1) {
    return GameStatus::kInvalidArgument;
  }
  if (check_params(p, g) != GameStatus::kOk) { return GameStatus::kInvalidParams; }
  if (!finite_state(x0)) { return GameStatus::kInvalidScene; }
  out[0] = x0;
  for (int j = 0; j < steps; ++j) {
    // Game step of fine step j: floor(j dt_fine / dt_game), with a guard against rounding down.
    const double t = static_cast<double>(j) * dt_fine / p.dt_s;
    const double kd = std::floor(t + 1.0e-9);
    const int k = (kd >= static_cast<double>(kHorizon)) ? kHorizon - 1 : static_cast<int>(kd);
    out[j + 1] = step_with_action(p, g, cutin_action(sol, r, k), out[j], dt_fine);
  }
  return GameStatus::kOk;
}

}  // namespace ecodrive::game
