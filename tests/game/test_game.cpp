// Leader-follower game: sequence tables, strategies on hand-built scenes, pruning against a
// brute-force all-pairs reference written here from the paper's equations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ecodrive/game/game.hpp"
#include "ecodrive/step_budget.hpp"

namespace ecodrive::game {
namespace {

using A = Action;

// ---------------------------------------------------------------------------------------------
// Sequence tables
// ---------------------------------------------------------------------------------------------

template <class T>
int code_of(const T& t, int i) {
  int c = 0;
  for (int k = 0; k < kHorizon; ++k) { c = c * kActionCount + t.actions[i][k]; }
  return c;
}

bool in(std::uint8_t a, std::initializer_list<A> set) {
  for (A x : set) {
    if (a == static_cast<std::uint8_t>(x)) { return true; }
  }
  return false;
}

TEST(GameSequences, CountsMatchParametersMd) {
  EXPECT_EQ(kOwnLaneTable.kSequences, 351);
  EXPECT_EQ(kOwnLaneTable.group_begin[1], 243);  // 243 straight, then 108 lane change
  EXPECT_EQ(kOwnLaneTable.group_begin[2], 351);
  // Between lanes: continue (SR for r steps) then abort (SL for a steps), sized by (r, a).
  EXPECT_EQ(kBetweenR2A1.kSequences, 43);
  EXPECT_EQ(kBetweenR2A1.group_begin[1], 27);  // 27 continue, then 16 abort
  EXPECT_EQ(kBetweenR1A1.kSequences, 97);
  EXPECT_EQ(kBetweenR1A1.group_begin[1], 81);
  EXPECT_EQ(kBetweenR1A2.kSequences, 89);
  EXPECT_EQ(kBetweenR1A2.group_begin[1], 81);
  EXPECT_EQ(kBetweenR2A2.kSequences, 35);
  EXPECT_EQ(kEgoTable.kSequences, 243);
}

// Steering steps of each between-lanes sequence: exactly `n` leading `steer` actions, the rest
// from `rest`, strictly increasing codes (lexicographic, no duplicates) inside the group.
template <class T>
void check_between_group(const T& b, int first, int end, A steer, int n, std::initializer_list<A> rest) {
  for (int i = first; i < end; ++i) {
    for (int k = 0; k < kHorizon; ++k) {
      if (k < n) {
        EXPECT_EQ(b.actions[i][k], static_cast<std::uint8_t>(steer)) << i << " " << k;
      } else {
        EXPECT_TRUE(in(b.actions[i][k], rest)) << i << " " << k;
      }
    }
    if (i > first) { EXPECT_LT(code_of(b, i - 1), code_of(b, i)); }
  }
}

TEST(GameSequences, BetweenLanesSetFollowsTheRemainingLateralDistance) {
  const std::initializer_list<A> lane_change = {A::kMaintain, A::kHardAcc, A::kHardDec};
  const std::initializer_list<A> abort = {A::kMaintain, A::kHardDec};
  check_between_group(kBetweenR2A1, 0, 27, A::kSteerRight, 2, lane_change);
  check_between_group(kBetweenR2A1, 27, 43, A::kSteerLeft, 1, abort);
  check_between_group(kBetweenR1A1, 0, 81, A::kSteerRight, 1, lane_change);
  check_between_group(kBetweenR1A1, 81, 97, A::kSteerLeft, 1, abort);
  check_between_group(kBetweenR1A2, 0, 81, A::kSteerRight, 1, lane_change);
  check_between_group(kBetweenR1A2, 81, 89, A::kSteerLeft, 2, abort);
  check_between_group(kBetweenR2A2, 0, 27, A::kSteerRight, 2, lane_change);
  check_between_group(kBetweenR2A2, 27, 35, A::kSteerLeft, 2, abort);
  // Which set a re-solve mid lane change uses (W_lane = 4 m, 2 m per steering step; target l = 0,
  // origin l = 4; between lanes from 0.5 m off the origin to 1 m from the target).
  const GameParams p{};
  const Geometry g{};
  EXPECT_EQ(cutin_set_at(p, g, 4.0), SetKind::kCutinOwnLane);
  EXPECT_EQ(cutin_set_at(p, g, 3.6), SetKind::kCutinOwnLane);
  EXPECT_EQ(cutin_set_at(p, g, 3.4), SetKind::kCutinBetweenR2A1);  // 3.4 m to go: 2 steps; 0.6 back: 1
  EXPECT_EQ(cutin_set_at(p, g, 3.0), SetKind::kCutinBetweenR2A1);
  EXPECT_EQ(cutin_set_at(p, g, 2.0), SetKind::kCutinBetweenR1A1);  // exactly one step either way
  EXPECT_EQ(cutin_set_at(p, g, 1.5), SetKind::kCutinBetweenR1A2);  // 1.5 to go, 2.5 back
  EXPECT_EQ(cutin_set_at(p, g, 1.0), SetKind::kCutinBetweenR1A2);
  EXPECT_EQ(cutin_set_at(p, g, 0.9), SetKind::kCutinOwnLane);  // the cut-in is done (< 1 m)
}

TEST(GameSequences, GroupsHoldTheirActionsInLexicographicOrder) {
  const auto& t = kOwnLaneTable;
  for (int i = 0; i < 243; ++i) {
    for (int k = 0; k < kHorizon; ++k) { EXPECT_TRUE(in(t.actions[i][k], {A::kMaintain, A::kMildAcc, A::kMildDec})); }
  }
  int starts[4] = {0, 0, 0, 0};
  for (int i = 243; i < 351; ++i) {
    int first_sr = -1;
    int n_sr = 0;
    for (int k = 0; k < kHorizon; ++k) {
      if (t.actions[i][k] == static_cast<std::uint8_t>(A::kSteerRight)) {
        if (first_sr < 0) { first_sr = k; }
        ++n_sr;
      } else {
        EXPECT_TRUE(in(t.actions[i][k], {A::kMaintain, A::kHardAcc, A::kHardDec})) << i;
      }
    }
    ASSERT_EQ(n_sr, 2) << i;
    ASSERT_GE(first_sr, 0);
    ASSERT_LE(first_sr, 3);
    EXPECT_EQ(t.actions[i][first_sr + 1], static_cast<std::uint8_t>(A::kSteerRight));
    ++starts[first_sr];
  }
  for (int b = 0; b < 4; ++b) { EXPECT_EQ(starts[b], 27); }
  // Strictly increasing codes inside each group: lexicographic, no duplicates.
  for (int i = 1; i < 351; ++i) {
    if (i != 243) { EXPECT_LT(code_of(t, i - 1), code_of(t, i)); }
  }
  // Ego: all of {M, MA, MD}^5, first sequence MMMMM.
  std::set<int> codes;
  for (int i = 0; i < 243; ++i) { codes.insert(code_of(kEgoTable, i)); }
  EXPECT_EQ(codes.size(), 243U);
  EXPECT_EQ(code_of(kEgoTable, 0), 0);
}

template <class T>
void check_trie(const T& t) {
  // Every node is one prefix: sequences share node k exactly when their first k+1 actions agree.
  for (int i = 0; i < t.kSequences; ++i) {
    for (int k = 0; k < kHorizon; ++k) {
      const int n = t.path[i][k];
      EXPECT_EQ(t.depth[n], k + 1);
      EXPECT_EQ(t.action[n], t.actions[i][k]);
      EXPECT_EQ(t.parent[n], (k == 0) ? 0 : t.path[i][k - 1]);
    }
    for (int j = 0; j < t.kSequences; ++j) {
      for (int k = 0; k < kHorizon; ++k) {
        const bool same_prefix = std::memcmp(t.actions[i], t.actions[j], static_cast<std::size_t>(k + 1)) == 0;
        ASSERT_EQ(t.path[i][k] == t.path[j][k], same_prefix) << i << " " << j << " " << k;
      }
    }
  }
}

TEST(GameSequences, TriesSharePrefixes) {
  check_trie(kOwnLaneTable);
  check_trie(kBetweenR2A1);
  check_trie(kBetweenR1A1);
  check_trie(kBetweenR1A2);
  check_trie(kBetweenR2A2);
  check_trie(kEgoTable);
  // Prefix sharing: far fewer nodes than steps of all sequences.
  EXPECT_EQ(kEgoTable.kNodes, 1 + 3 + 9 + 27 + 81 + 243);
  EXPECT_LT(kOwnLaneTable.kNodes, 351 * kHorizon / 2);
  EXPECT_TRUE(kEgoTable.preorder);
  for (int n = 0; n < kEgoTable.kNodes; ++n) {
    EXPECT_EQ(kEgoTable.end_seq[n] - kEgoTable.first_seq[n],
              static_cast<int>(std::pow(3.0, kHorizon - kEgoTable.depth[n])));
  }
}

// ---------------------------------------------------------------------------------------------
// Actions
// ---------------------------------------------------------------------------------------------

TEST(GameActions, InputsKeepSpeedAndLaneBounds) {
  const GameParams p{};
  const Geometry g{};
  const VehicleInput ma = action_input(p, g, A::kMildAcc, VehicleState{0.0, 20.0, 4.0}, 1.0);
  EXPECT_DOUBLE_EQ(ma.a, 1.33);
  EXPECT_DOUBLE_EQ(ma.v_l, 0.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kHardAcc, VehicleState{0.0, 29.0, 4.0}, 1.0).a, 1.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kHardDec, VehicleState{0.0, 1.0, 4.0}, 1.0).a, -1.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerRight, VehicleState{0.0, 16.0, 4.0}, 1.0).v_l, -2.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerRight, VehicleState{0.0, 16.0, 1.0}, 1.0).v_l, -1.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerRight, VehicleState{0.0, 16.0, 0.0}, 1.0).v_l, 0.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerLeft, VehicleState{0.0, 16.0, 3.0}, 1.0).v_l, 1.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerLeft, VehicleState{0.0, 16.0, 3.0}, 0.1).v_l, 2.0);
  EXPECT_DOUBLE_EQ(action_input(p, g, A::kSteerRight, VehicleState{0.0, 16.0, 4.0}, 1.0).a, 0.0);
  const VehicleState x = step_with_action(p, g, A::kMildDec, VehicleState{1.0, 10.0, 4.0}, 0.1);
  EXPECT_NEAR(x.s, 1.0 + 1.0 - 0.5 * 1.33 * 0.01, 1e-12);
  EXPECT_NEAR(x.v, 10.0 - 0.133, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Brute-force reference (eqns game_running_reward, determine_preceding_vehicle, cum_reward,
// follower/leader_decision_strategy), every pair evaluated, no decomposition.
// ---------------------------------------------------------------------------------------------

struct Traj {
  VehicleState x0;
  VehicleState x[kHorizon];
  VehicleInput u[kHorizon];
};

Traj roll(const GameParams& p, const Geometry& g, const std::uint8_t* acts, VehicleState x) {
  Traj t{};
  t.x0 = x;
  for (int k = 0; k < kHorizon; ++k) {
    t.u[k] = action_input(p, g, static_cast<A>(acts[k]), x, p.dt_s);
    x = kinematics_step(x, t.u[k], p.dt_s);
    t.x[k] = x;
  }
  return t;
}

double ref_reward(const GameParams& p, const Geometry& g, const Traj& self, const Traj& other, const GameScene& sc) {
  double total = 0.0;
  double disc = 1.0;
  for (int k = 0; k < kHorizon; ++k) {
    const VehicleState& x = self.x[k];
    std::vector<VehicleState> others{other.x[k]};
    for (int i = 0; i < sc.n_traffic; ++i) {
      const double t = (k + 1) * p.dt_s;
      others.push_back(VehicleState{sc.traffic[i].s + sc.traffic[i].v * t, sc.traffic[i].v, sc.traffic[i].l});
    }
    double r1 = 0.0;
    for (const auto& o : others) {
      if (std::fabs(o.s - x.s) < g.length_m && std::fabs(o.l - x.l) < g.width_m) { r1 = -1.0; }
    }
    // Optional collision check on a finer grid inside the step (GameParams::collision_substeps).
    for (int j = 1; j < p.collision_substeps; ++j) {
      const double h = p.dt_s * j / p.collision_substeps;
      const VehicleState& s0 = (k == 0) ? self.x0 : self.x[k - 1];
      const VehicleState& o0 = (k == 0) ? other.x0 : other.x[k - 1];
      std::vector<VehicleState> inner{kinematics_step(o0, other.u[k], h)};
      for (int i = 0; i < sc.n_traffic; ++i) {
        const double t = k * p.dt_s + h;
        inner.push_back(VehicleState{sc.traffic[i].s + sc.traffic[i].v * t, sc.traffic[i].v, sc.traffic[i].l});
      }
      const VehicleState xs = kinematics_step(s0, self.u[k], h);
      for (const auto& o : inner) {
        if (std::fabs(o.s - xs.s) < g.length_m && std::fabs(o.l - xs.l) < g.width_m) { r1 = -1.0; }
      }
    }
    double best_h = 1e300;
    bool has_p = false;
    for (const auto& o : others) {
      const double h = o.s - x.s - g.length_m;
      if (h >= 0.0 && std::fabs(o.l - x.l) <= g.width_m && h < best_h) {
        best_h = h;
        has_p = true;
      }
    }
    const double r2 = (has_p && best_h < x.v * p.tau_desired_s) ? -1.0 : 0.0;
    const double r[6] = {r1,
                         r2,
                         x.s,
                         (x.v - p.v_max) / p.v_max,
                         -std::fabs(x.l - p.l_target_m),
                         -std::hypot(self.u[k].a, self.u[k].v_l)};
    double R = 0.0;
    for (int i = 0; i < 6; ++i) { R += p.omega[i] * r[i]; }
    total += disc * R;
    disc *= p.lambda;
  }
  return total;
}

struct RefSolution {
  int cutin_seq[2];
  int ego_seq[2];
  double cutin_value[2];
  double ego_value[2];
  int set_size[2];
};

template <class T>
RefSolution brute_force(const GameParams& p, const Geometry& g, const GameScene& sc, const T& ct) {
  const int nc = ct.kSequences;
  const int ne = kEgoSequences;
  std::vector<Traj> tc(static_cast<std::size_t>(nc)), te(static_cast<std::size_t>(ne));
  for (int i = 0; i < nc; ++i) { tc[static_cast<std::size_t>(i)] = roll(p, g, ct.actions[i], sc.cutin); }
  for (int e = 0; e < ne; ++e) { te[static_cast<std::size_t>(e)] = roll(p, g, kEgoTable.actions[e], sc.ego); }
  std::vector<double> Rc(static_cast<std::size_t>(nc * ne)), Re(static_cast<std::size_t>(nc * ne));
  for (int i = 0; i < nc; ++i) {
    for (int e = 0; e < ne; ++e) {
      Rc[static_cast<std::size_t>(i * ne + e)] =
          ref_reward(p, g, tc[static_cast<std::size_t>(i)], te[static_cast<std::size_t>(e)], sc);
      Re[static_cast<std::size_t>(i * ne + e)] =
          ref_reward(p, g, te[static_cast<std::size_t>(e)], tc[static_cast<std::size_t>(i)], sc);
    }
  }
  auto rc = [&](int i, int e) { return Rc[static_cast<std::size_t>(i * ne + e)]; };
  auto re = [&](int i, int e) { return Re[static_cast<std::size_t>(i * ne + e)]; };
  RefSolution s{};
  // Cut-in leader, ego follower.
  {
    std::vector<double> qf(static_cast<std::size_t>(ne));
    double qmax = -1e300;
    for (int e = 0; e < ne; ++e) {
      double m = 1e300;
      for (int i = 0; i < nc; ++i) { m = std::min(m, re(i, e)); }
      qf[static_cast<std::size_t>(e)] = m;
      qmax = std::max(qmax, m);
    }
    std::vector<int> uf;
    for (int e = 0; e < ne; ++e) {
      if (qf[static_cast<std::size_t>(e)] >= qmax - p.follower_rel_tol * std::fabs(qmax)) { uf.push_back(e); }
    }
    s.ego_seq[0] = uf[0];
    s.ego_value[0] = qf[static_cast<std::size_t>(uf[0])];
    s.set_size[0] = static_cast<int>(uf.size());
    double best = -1e300;
    for (int i = 0; i < nc; ++i) {
      double m = 1e300;
      for (int e : uf) { m = std::min(m, rc(i, e)); }
      if (m > best) {
        best = m;
        s.cutin_seq[0] = i;
      }
    }
    s.cutin_value[0] = best;
  }
  // Cut-in follower, ego leader.
  {
    std::vector<double> qf(static_cast<std::size_t>(nc));
    double qmax = -1e300;
    for (int i = 0; i < nc; ++i) {
      double m = 1e300;
      for (int e = 0; e < ne; ++e) { m = std::min(m, rc(i, e)); }
      qf[static_cast<std::size_t>(i)] = m;
      qmax = std::max(qmax, m);
    }
    std::vector<int> uf;
    for (int i = 0; i < nc; ++i) {
      if (qf[static_cast<std::size_t>(i)] >= qmax - p.follower_rel_tol * std::fabs(qmax)) { uf.push_back(i); }
    }
    s.cutin_seq[1] = uf[0];
    s.cutin_value[1] = qf[static_cast<std::size_t>(uf[0])];
    s.set_size[1] = static_cast<int>(uf.size());
    double best = -1e300;
    for (int e = 0; e < ne; ++e) {
      double m = 1e300;
      for (int i : uf) { m = std::min(m, re(i, e)); }
      if (m > best) {
        best = m;
        s.ego_seq[1] = e;
      }
    }
    s.ego_value[1] = best;
  }
  return s;
}

GameWorkspace& workspace() {
  static GameWorkspace ws;  // ~77 kB: static, as on the ECU
  return ws;
}

GameScene scenario(double s1, double v1, double l1, double v0) {
  GameScene sc{};
  sc.ego = VehicleState{0.0, v0, 0.0};
  sc.cutin = VehicleState{s1, v1, l1};
  sc.traffic[0] = VehicleState{100.0, 16.0, 0.0};
  sc.traffic[1] = VehicleState{s1 + 30.0, 16.0, 4.0};
  sc.n_traffic = 2;
  return sc;
}

void expect_matches_reference(const GameParams& p, const GameScene& sc, const char* what) {
  const Geometry g{};
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kOk);
  RefSolution ref{};
  switch (sol.cutin_set) {
    case SetKind::kCutinBetweenR2A1: ref = brute_force(p, g, sc, kBetweenR2A1); break;
    case SetKind::kCutinBetweenR1A1: ref = brute_force(p, g, sc, kBetweenR1A1); break;
    case SetKind::kCutinBetweenR1A2: ref = brute_force(p, g, sc, kBetweenR1A2); break;
    case SetKind::kCutinBetweenR2A2: ref = brute_force(p, g, sc, kBetweenR2A2); break;
    default: ref = brute_force(p, g, sc, kOwnLaneTable); break;
  }
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(sol.cutin_seq[r], ref.cutin_seq[r]) << what << " role " << r;
    EXPECT_EQ(sol.ego_seq[r], ref.ego_seq[r]) << what << " role " << r;
    EXPECT_NEAR(sol.cutin_value[r], ref.cutin_value[r], 1e-9 * (1.0 + std::fabs(ref.cutin_value[r]))) << what;
    EXPECT_NEAR(sol.ego_value[r], ref.ego_value[r], 1e-9 * (1.0 + std::fabs(ref.ego_value[r]))) << what;
    EXPECT_EQ(sol.follower_set_size[r], ref.set_size[r]) << what << " role " << r;
  }
  EXPECT_LE(sol.pair_evaluations - sol.leader_pass_evaluations, sol.pairs_total);
}

TEST(GameSolve, PrunedSolveEqualsBruteForceOnScenarioScenes) {
  const GameParams p{};
  expect_matches_reference(p, scenario(30.0, 16.0, 4.0, 20.0), "in front, t=0");
  expect_matches_reference(p, scenario(0.0, 16.0, 4.0, 20.0), "from behind, t=0");
  expect_matches_reference(p, scenario(15.0, 16.0, 4.0, 20.0), "15 m ahead");
  expect_matches_reference(p, scenario(0.0, 16.0, 3.0, 16.0), "between lanes alongside");
  expect_matches_reference(p, scenario(20.0, 17.0, 2.0, 20.0), "between lanes ahead");
  expect_matches_reference(p, scenario(15.0, 16.0, 1.5, 20.0), "between lanes, 1.5 m to go");
  expect_matches_reference(p, scenario(5.0, 18.0, 2.0, 16.0), "between lanes, one step to go, close");
  GameParams lit = p;
  lit.omega[4] = 0.0;  // paper_literal weights
  expect_matches_reference(lit, scenario(30.0, 16.0, 4.0, 20.0), "omega5 = 0");
  GameParams fine = p;
  fine.collision_substeps = 10;  // r1 on the 0.1 s grid
  expect_matches_reference(fine, scenario(0.0, 16.0, 4.0, 20.0), "from behind, 0.1 s collision grid");
  expect_matches_reference(fine, scenario(-3.0, 16.0, 3.0, 16.0), "alongside, 0.1 s collision grid");
  expect_matches_reference(fine, scenario(8.0, 18.0, 4.0, 20.0), "8 m ahead, 0.1 s collision grid");
}

TEST(GameSolve, PrunedSolveEqualsBruteForceOnRandomScenes) {
  std::mt19937_64 rng(7U);
  std::uniform_real_distribution<double> us(-25.0, 40.0), uv(8.0, 28.0), ul(0.0, 4.0);
  const GameParams p{};
  for (int trial = 0; trial < 12; ++trial) {
    GameScene sc = scenario(us(rng), uv(rng), (trial % 3 == 0) ? 4.0 : ul(rng), uv(rng));
    sc.n_traffic = trial % 3;
    sc.ego.l = (trial == 5) ? 4.0 : 0.0;  // one scene with the ego in the cut-in's lane
    GameParams q = p;
    q.collision_substeps = (trial % 4 == 1) ? 5 : 1;
    expect_matches_reference(q, sc, "random");
  }
}

// Bit equality of two solutions (doubles compared as bits).
void expect_same_solution(const GameSolution& a, const GameSolution& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.cutin_set, b.cutin_set) << what;
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(a.cutin_seq[r], b.cutin_seq[r]) << what;
    EXPECT_EQ(a.ego_seq[r], b.ego_seq[r]) << what;
    EXPECT_EQ(std::memcmp(&a.cutin_value[r], &b.cutin_value[r], sizeof(double)), 0) << what;
    EXPECT_EQ(std::memcmp(&a.ego_value[r], &b.ego_value[r], sizeof(double)), 0) << what;
    EXPECT_EQ(a.follower_set_size[r], b.follower_set_size[r]) << what;
  }
  EXPECT_EQ(a.pair_evaluations, b.pair_evaluations) << what;
  EXPECT_EQ(a.leader_pass_evaluations, b.leader_pass_evaluations) << what;
  EXPECT_EQ(a.pairs_total, b.pairs_total) << what;
}

TEST(GameSolve, SlicedSolveEqualsOneSolveAndNoSliceExceedsItsQuota) {
  // The time-sliced solve (game_start + game_run_slice) gives the same solution bit for bit as one
  // solve, for every quota from the largest item up, and no slice uses more units than its quota.
  std::mt19937_64 rng(11U);
  std::uniform_real_distribution<double> us(-25.0, 40.0), uv(8.0, 28.0), ul(0.0, 4.0);
  const Geometry g{};
  static GameSolution one{};
  static GameJob job{};
  int multi_slice = 0;
  for (int trial = 0; trial < 24; ++trial) {
    GameScene sc = scenario(us(rng), uv(rng), (trial % 3 == 0) ? 4.0 : ul(rng), uv(rng));
    sc.n_traffic = trial % 3;
    sc.ego.l = (trial % 6 == 5) ? 4.0 : 0.0;  // the ego in the cut-in's lane: (almost) all pairs
    GameParams p{};
    p.collision_substeps = (trial % 4 == 1) ? 3 : 1;
    ASSERT_EQ(solve_game(p, g, sc, workspace(), one), GameStatus::kOk);
    const int max_item = game_max_item_units(p);
    for (const int quota : {max_item, kGameSliceUnits, 3 * max_item + 7}) {
      const std::string what = "trial " + std::to_string(trial) + " quota " + std::to_string(quota);
      ASSERT_EQ(game_start(p, g, sc, job), GameStatus::kOk);
      int slices = 0;
      int units = 0;
      while (game_running(job) && slices < 100000) {
        const int used = game_run_slice(p, g, workspace(), job, quota);
        EXPECT_LE(used, quota) << what << " slice " << slices;
        EXPECT_GT(used, 0) << what;
        units += used;
        ++slices;
      }
      ASSERT_EQ(job.phase, GamePhase::kDone) << what;
      EXPECT_EQ(job.slices, slices) << what;
      EXPECT_EQ(job.units, units) << what;
      multi_slice += (slices > 1) ? 1 : 0;
      expect_same_solution(job.sol, one, what);
    }
  }
  EXPECT_GT(multi_slice, 24);  // the quotas do split solves
}

TEST(GameSolve, SliceOfAnIdleOrFinishedJobDoesNothingAndBadInputIsNamed) {
  const GameParams p{};
  const Geometry g{};
  static GameJob job{};
  EXPECT_FALSE(game_running(job));
  EXPECT_EQ(game_run_slice(p, g, workspace(), job, kGameSliceUnits), 0);
  GameScene bad = scenario(30.0, 16.0, 4.0, 20.0);
  bad.cutin.v = std::nan("");
  EXPECT_EQ(game_start(p, g, bad, job), GameStatus::kInvalidScene);
  EXPECT_EQ(job.sol.status, GameStatus::kInvalidScene);
  EXPECT_FALSE(game_running(job));
  EXPECT_EQ(game_run_slice(p, g, workspace(), job, kGameSliceUnits), 0);
  ASSERT_EQ(game_start(p, g, scenario(30.0, 16.0, 4.0, 20.0), job), GameStatus::kOk);
  EXPECT_TRUE(game_running(job));
  EXPECT_GT(game_run_slice(p, g, workspace(), job, kUnboundedQuota), 0);
  EXPECT_EQ(job.phase, GamePhase::kDone);
  EXPECT_EQ(game_run_slice(p, g, workspace(), job, kGameSliceUnits), 0);
  // The paper's game fits a slice item by item (controller_init checks the same).
  EXPECT_LE(game_max_item_units(p), kGameSliceUnits);
}

TEST(GameSolve, PruningSkipsPairsThatCannotInteract) {
  const GameParams p{};
  const Geometry g{};
  GameSolution sol{};
  // In-front scene: the 243 straight cut-in sequences never leave l = 4 (|dl| = 4 > W_veh).
  ASSERT_EQ(solve_game(p, g, scenario(30.0, 16.0, 4.0, 20.0), workspace(), sol), GameStatus::kOk);
  EXPECT_EQ(sol.pairs_total, 351 * 243);
  EXPECT_GT(sol.pair_evaluations, 0);
  EXPECT_LE(sol.pair_evaluations - sol.leader_pass_evaluations, 108 * 243);
  EXPECT_LE(sol.leader_pass_evaluations, 108 * (sol.follower_set_size[0] + sol.follower_set_size[1] * 243));
  // Players 500 m apart: nothing to evaluate.
  ASSERT_EQ(solve_game(p, g, scenario(500.0, 16.0, 4.0, 20.0), workspace(), sol), GameStatus::kOk);
  EXPECT_EQ(sol.pair_evaluations, 0);
  // Ego alongside in the cut-in's own lane: every pair interacts (fixed worst case).
  GameScene worst = scenario(0.0, 16.0, 4.0, 16.0);
  worst.ego.l = 4.0;
  ASSERT_EQ(solve_game(p, g, worst, workspace(), sol), GameStatus::kOk);
  EXPECT_EQ(sol.pair_evaluations - sol.leader_pass_evaluations, sol.pairs_total);
  // The leader passes re-evaluate U_f* x (active rows): |U_f*(ego)| x 351 + |U_f*(cut-in)| x 243.
  EXPECT_EQ(sol.leader_pass_evaluations, sol.follower_set_size[0] * 351 + sol.follower_set_size[1] * 243);
}

// ---------------------------------------------------------------------------------------------
// Hand-built positions
// ---------------------------------------------------------------------------------------------

template <class T>
Traj cutin_traj(const GameParams& p, const T& t, int seq, const VehicleState& x0) {
  return roll(p, Geometry{}, t.actions[seq], x0);
}

bool any_overlap(const Traj& a, const Traj& b) {
  for (int k = 0; k < kHorizon; ++k) {
    if (std::fabs(a.x[k].s - b.x[k].s) < 5.0 && std::fabs(a.x[k].l - b.x[k].l) < 2.5) { return true; }
  }
  return false;
}

TEST(GameSolve, ImminentCollisionIsAlwaysAvoided) {
  const Geometry g{};
  // Mid lane change right beside the ego (l = 3, same speed): continuing collides at once.
  // The follower (max-min) always aborts; the leader aborts when the overlap would last (ds = 0).
  // With omega5 = 40 a leader 3 m off accepts a one-step clip (400 < the lateral liveness it
  // gains, docs/game.md); with omega5 = 5 it aborts too.
  for (double w5 : {40.0, 5.0}) {
    GameParams p{};
    p.omega[4] = w5;
    for (double ds : {-3.0, 0.0, 3.0}) {
      const GameScene sc = scenario(ds, 16.0, 3.0, 16.0);
      GameSolution sol{};
      ASSERT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kOk);
      ASSERT_EQ(sol.cutin_set, SetKind::kCutinBetweenR2A1);
      for (Role r : {Role::kLeader, Role::kFollower}) {
        const bool must_avoid = r == Role::kFollower || ds == 0.0 || w5 < 10.0;
        const Traj c = cutin_traj(p, kBetweenR2A1, sol.cutin_seq[role_index(r)], sc.cutin);
        const Traj e = roll(p, g, kEgoTable.actions[sol.ego_seq[role_index(r)]], sc.ego);
        if (must_avoid) {
          EXPECT_EQ(cutin_action(sol, r, 0), Action::kSteerLeft) << "ds " << ds << " w5 " << w5;
          EXPECT_FALSE(any_overlap(c, e)) << "ds " << ds << " w5 " << w5;
        } else {
          EXPECT_TRUE(any_overlap(c, e)) << "the documented one-step clip, ds " << ds;
        }
      }
    }
  }
  const GameParams p{};
  // Alongside in its own lane: neither role steers into the ego at step 0.
  const GameScene sc = scenario(0.0, 20.0, 4.0, 20.0);
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kOk);
  for (Role r : {Role::kLeader, Role::kFollower}) {
    EXPECT_NE(cutin_action(sol, r, 0), Action::kSteerRight);
    const Traj c = cutin_traj(p, kOwnLaneTable, sol.cutin_seq[role_index(r)], sc.cutin);
    const Traj e = roll(p, g, kEgoTable.actions[sol.ego_seq[role_index(r)]], sc.ego);
    EXPECT_FALSE(any_overlap(c, e));
  }
}

TEST(GameSolve, LeaderWithAFreeGapCutsInAtOnce) {
  const GameParams p{};
  GameSolution sol{};
  // Scenario "cut-in in front" at t = 0: 30 m ahead of the ego, slow vehicle 3 30 m ahead.
  ASSERT_EQ(solve_game(p, Geometry{}, scenario(30.0, 16.0, 4.0, 20.0), workspace(), sol), GameStatus::kOk);
  EXPECT_EQ(cutin_action(sol, Role::kLeader, 0), Action::kSteerRight);
  EXPECT_EQ(cutin_action(sol, Role::kLeader, 1), Action::kSteerRight);
  // The follower's first action differs (what makes the role observable).
  EXPECT_NE(cutin_action(sol, Role::kFollower, 0), cutin_action(sol, Role::kLeader, 0));
}

TEST(GameSolve, FollowerYieldsToAClosingEgo) {
  const GameParams p{};
  const Geometry g{};
  // Cut-in 15 m ahead at 16 m/s, ego closing at 20 m/s.
  const GameScene sc = scenario(15.0, 16.0, 4.0, 20.0);
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kOk);
  auto first_in_lane = [](const Traj& t) {
    for (int k = 0; k < kHorizon; ++k) {
      if (std::fabs(t.x[k].l) <= 2.0) { return k; }
    }
    return kHorizon;
  };
  const Traj lead = cutin_traj(p, kOwnLaneTable, sol.cutin_seq[role_index(Role::kLeader)], sc.cutin);
  const Traj fol = cutin_traj(p, kOwnLaneTable, sol.cutin_seq[role_index(Role::kFollower)], sc.cutin);
  const Traj ego_a = roll(p, g, kEgoTable.actions[sol.ego_seq[role_index(Role::kLeader)]], sc.ego);
  const Traj ego_b = roll(p, g, kEgoTable.actions[sol.ego_seq[role_index(Role::kFollower)]], sc.ego);
  const int kl = first_in_lane(lead);
  const int kf = first_in_lane(fol);
  ASSERT_LT(kl, kHorizon);
  EXPECT_GT(lead.x[kl].s, ego_a.x[kl].s) << "the leader cuts in front of the ego";
  EXPECT_GT(kf, kl) << "the follower waits";
  if (kf < kHorizon) { EXPECT_LT(fol.x[kf].s, ego_b.x[kf].s) << "the follower goes behind the ego"; }
  EXPECT_FALSE(any_overlap(fol, ego_b));
}

TEST(GameSolve, TiesGoToTheFirstSequenceAndSolvesAreDeterministic) {
  GameParams p{};
  for (double& w : p.omega) { w = 0.0; }  // every pair ties at 0
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, Geometry{}, scenario(30.0, 16.0, 4.0, 20.0), workspace(), sol), GameStatus::kOk);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(sol.cutin_seq[r], 0);
    EXPECT_EQ(sol.ego_seq[r], 0);
  }
  EXPECT_EQ(sol.follower_set_size[role_index(Role::kLeader)], 243);
  EXPECT_EQ(sol.follower_set_size[role_index(Role::kFollower)], 351);
  // Only lateral liveness counts, between lanes: the 27 "continue" sequences tie (l = 1, 0, 0, 0,
  // 0 whatever the longitudinal steps), every abort is worse; the first continue (SR SR M M M)
  // wins and the ego (indifferent) takes MMMMM.
  p.omega[4] = 1.0;
  ASSERT_EQ(solve_game(p, Geometry{}, scenario(30.0, 16.0, 3.0, 20.0), workspace(), sol), GameStatus::kOk);
  ASSERT_EQ(sol.cutin_set, SetKind::kCutinBetweenR2A1);
  EXPECT_EQ(sol.follower_set_size[role_index(Role::kFollower)], 27);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(sol.cutin_seq[r], 0);
    EXPECT_EQ(sol.ego_seq[r], 0);
  }
  EXPECT_EQ(cutin_action(sol, Role::kLeader, 2), Action::kMaintain);
  // Repeated solves are bit-identical.
  const GameParams q{};
  GameSolution a{}, b{};
  ASSERT_EQ(solve_game(q, Geometry{}, scenario(12.0, 17.0, 4.0, 21.0), workspace(), a), GameStatus::kOk);
  ASSERT_EQ(solve_game(q, Geometry{}, scenario(12.0, 17.0, 4.0, 21.0), workspace(), b), GameStatus::kOk);
  EXPECT_EQ(std::memcmp(a.cutin_seq, b.cutin_seq, sizeof(a.cutin_seq)), 0);
  EXPECT_EQ(std::memcmp(a.ego_seq, b.ego_seq, sizeof(a.ego_seq)), 0);
  EXPECT_EQ(a.cutin_value[0], b.cutin_value[0]);
  EXPECT_EQ(a.pair_evaluations, b.pair_evaluations);
}

TEST(GameSolve, CollisionGridCatchesABoxPassedBetweenGameSteps) {
  // Ego at 30 m/s, a stopped vehicle 12 m ahead in its lane: after 1 s every ego sequence is
  // beyond it (no overlap at the step ends) but drove through it. With r1 checked on the
  // 0.1 s grid each ego sequence pays omega1 once (step 0) and nothing else changes.
  GameScene sc{};
  sc.ego = VehicleState{0.0, 30.0, 0.0};
  sc.cutin = VehicleState{-300.0, 16.0, 4.0};
  sc.traffic[0] = VehicleState{12.0, 0.0, 0.0};
  sc.n_traffic = 1;
  GameParams coarse{};
  GameParams fine{};
  fine.collision_substeps = 10;
  GameSolution a{}, b{};
  ASSERT_EQ(solve_game(coarse, Geometry{}, sc, workspace(), a), GameStatus::kOk);
  ASSERT_EQ(solve_game(fine, Geometry{}, sc, workspace(), b), GameStatus::kOk);
  const int lead = role_index(Role::kLeader);
  EXPECT_EQ(a.ego_seq[lead], b.ego_seq[lead]);
  EXPECT_NEAR(a.ego_value[lead] - b.ego_value[lead], coarse.omega[0], 1e-9);
  EXPECT_EQ(b.pair_evaluations, 0);
}

TEST(GameSolve, BadInputGivesANamedStatus) {
  const GameParams p{};
  const Geometry g{};
  GameSolution sol{};
  GameScene sc = scenario(30.0, 16.0, 4.0, 20.0);
  sc.n_traffic = 3;
  EXPECT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kInvalidScene);
  EXPECT_EQ(sol.status, GameStatus::kInvalidScene);
  EXPECT_EQ(cutin_action(sol, Role::kLeader, 0), Action::kMaintain);
  sc.n_traffic = 2;
  sc.cutin.v = std::nan("");
  EXPECT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kInvalidScene);
  sc.cutin.v = 16.0;
  GameParams bad = p;
  bad.lambda = 0.0;
  EXPECT_EQ(solve_game(bad, g, sc, workspace(), sol), GameStatus::kInvalidParams);
  bad = p;
  bad.collision_substeps = 0;
  EXPECT_EQ(solve_game(bad, g, sc, workspace(), sol), GameStatus::kInvalidParams);
  bad = p;
  bad.omega[0] = -1.0;
  EXPECT_EQ(solve_game(bad, g, sc, workspace(), sol), GameStatus::kInvalidParams);
  EXPECT_STREQ(game_status_name(GameStatus::kInvalidScene), "invalid_scene");
}

TEST(GamePredict, LeaderReachesTheEgoLaneAfterItsSteeringBlock) {
  const GameParams p{};
  const Geometry g{};
  const GameScene sc = scenario(30.0, 16.0, 4.0, 20.0);
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, g, sc, workspace(), sol), GameStatus::kOk);
  // The leader (SR SR ...) reaches the ego lane boundary |l| <= 2 after 1 s and the lane centre
  // after 2 s; cutin_action holds the last action beyond the horizon.
  const Traj t = cutin_traj(p, kOwnLaneTable, sol.cutin_seq[role_index(Role::kLeader)], sc.cutin);
  EXPECT_NEAR(t.x[0].l, 2.0, 1e-9);
  EXPECT_NEAR(t.x[1].l, 0.0, 1e-9);
  EXPECT_EQ(cutin_action(sol, Role::kLeader, kHorizon + 3), cutin_action(sol, Role::kLeader, kHorizon - 1));
  GameSolution none{};
  EXPECT_EQ(cutin_action(none, Role::kLeader, 0), Action::kMaintain);
}

}  // namespace
}  // namespace ecodrive::game

namespace ecodrive::game {
namespace {

TEST(GameSolve, MidLaneChangeWithOneStepLeftMayAccelerateAfterIt) {
  // l = 2 (one steering step to the ego lane): the continue sequences steer once and are free to
  // accelerate from the second step; a second SteerRight (which would move nothing and forbid
  // acceleration for a game step, docs/game.md) is not in the set.
  const GameParams p{};
  GameSolution sol{};
  ASSERT_EQ(solve_game(p, Geometry{}, scenario(20.0, 16.0, 2.0, 20.0), workspace(), sol), GameStatus::kOk);
  ASSERT_EQ(sol.cutin_set, SetKind::kCutinBetweenR1A1);
  for (Role r : {Role::kLeader, Role::kFollower}) {
    EXPECT_EQ(cutin_action(sol, r, 0), Action::kSteerRight);
    EXPECT_NE(cutin_action(sol, r, 1), Action::kSteerRight);
  }
}

}  // namespace
}  // namespace ecodrive::game
