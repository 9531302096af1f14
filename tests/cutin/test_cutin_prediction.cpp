// Crossing step, Sigma, fused prediction and the chance-constraint role selection
// (eqns crossing_step, subset_roles, fused_prediction; eta of eqn mpc_discrete).
#include <gtest/gtest.h>

#include <cmath>

#include "ecodrive/cutin_prediction.hpp"
#include "ecodrive/game/game.hpp"

namespace ecodrive {
namespace {

// A straight-line cut-in: from l = 4 at 2 m/s to the right from step `start`, speed v.
void lane_change(VehicleState* out, double s0, double v, int start) {
  for (int k = 0; k <= kMpcHorizon; ++k) {
    const double t = 0.1 * k;
    const double tl = (k > start) ? 0.1 * (k - start) : 0.0;
    const double l = 4.0 - 2.0 * tl;
    out[k] = VehicleState{s0 + v * t, v, (l > 0.0) ? l : 0.0};
  }
}

TEST(CrossingStep, FirstSampleWithinHalfALaneOfTheEgo) {
  VehicleState cut[kMpcHorizon + 1];
  lane_change(cut, 30.0, 16.0, 0);  // l(k) = 4 - 0.2 k: |l| <= 2 first at k = 10
  const Geometry g{};
  EXPECT_EQ(crossing_step(g, cut, 0.0), 10);
  lane_change(cut, 30.0, 16.0, 45);  // l = 4 - 0.2 (k - 45) > 2 for all k <= 50
  EXPECT_EQ(crossing_step(g, cut, 0.0), -1);
}

TEST(Sigma, OnlyVehiclesAheadOfTheNoCutinPlanAfterCrossing) {
  VehicleState cut[kMpcHorizon + 1];
  lane_change(cut, 30.0, 16.0, 0);
  double ego[kMpcHorizon + 1];
  for (int k = 0; k <= kMpcHorizon; ++k) { ego[k] = 20.0 * 0.1 * k; }  // ego closes at 4 m/s
  EXPECT_TRUE(cuts_in_front(cut, ego, 10, 0.0));
  // Parallel start: the ego is ahead from k = 1 on, the cut-in vehicle merges behind it.
  lane_change(cut, 0.0, 16.0, 0);
  EXPECT_FALSE(cuts_in_front(cut, ego, 10, 0.0));
  EXPECT_FALSE(cuts_in_front(cut, ego, -1, 0.0));  // never crosses
}

TEST(FusedPrediction, SwitchesFromPredecessorToCutinAtTheCrossingStep) {
  PredecessorPrediction nc;
  predict_constant_speed(nc, 100.0, 16.0, 0.1);
  VehicleState cut[kMpcHorizon + 1];
  lane_change(cut, 30.0, 17.0, 0);
  PredecessorPrediction fused;
  fuse_prediction(nc, cut, 10, fused);
  EXPECT_TRUE(fused.present);
  for (int k = 0; k < 10; ++k) { EXPECT_DOUBLE_EQ(fused.s[k], nc.s[k]) << k; }
  for (int k = 10; k <= kMpcHorizon; ++k) {
    EXPECT_DOUBLE_EQ(fused.s[k], cut[k].s) << k;
    EXPECT_DOUBLE_EQ(fused.v[k], 17.0) << k;
  }
}

TEST(ChanceConstraint, DropsOnlyRolesWhoseTotalProbabilityIsAtMostEta) {
  bool keep[3];  // up to three roles below
  const double certain[2] = {0.99, 0.01};
  select_enforced_roles(certain, 2, 0.03, keep);
  EXPECT_TRUE(keep[0]);
  EXPECT_FALSE(keep[1]);
  const double unsure[2] = {0.9, 0.1};
  select_enforced_roles(unsure, 2, 0.03, keep);
  EXPECT_TRUE(keep[0]);
  EXPECT_TRUE(keep[1]);
  const double tiny[3] = {0.97, 0.015, 0.015};  // both small ones fit: 0.03 <= eta
  select_enforced_roles(tiny, 3, 0.03, keep);
  EXPECT_TRUE(keep[0]);
  EXPECT_FALSE(keep[1]);
  EXPECT_FALSE(keep[2]);
  // Two roles of 0.02 with eta = 0.03: one fits (0.02 <= eta), both do not (0.04 > eta), so
  // exactly one is dropped - keeping both would enforce more than the chance constraint asks.
  const double even[2] = {0.02, 0.02};
  select_enforced_roles(even, 2, 0.03, keep);
  EXPECT_NE(keep[0], keep[1]) << "exactly one of two equally unlikely roles is dropped";
  // With eta = 0.05 both would fit, but the last role is never dropped: again exactly one kept.
  select_enforced_roles(even, 2, 0.05, keep);
  EXPECT_NE(keep[0], keep[1]) << "never drop every role, never keep a droppable one";
}

// A game solution of the paper's in-front scene at t = 0 (the leader steers right at once).
game::GameSolution solved_front_scene(const ModelParams& p) {
  static game::GameWorkspace ws;  // ~77 kB: static, as on the ECU
  game::GameScene sc{};
  sc.ego = VehicleState{0.0, 20.0, 0.0};
  sc.cutin = VehicleState{30.0, 16.0, 4.0};
  sc.traffic[0] = VehicleState{100.0, 16.0, 0.0};
  sc.traffic[1] = VehicleState{60.0, 16.0, 4.0};
  sc.n_traffic = 2;
  game::GameSolution sol{};
  EXPECT_EQ(game::solve_game(p.game, p.geometry, sc, ws, sol), game::GameStatus::kOk);
  return sol;
}

TEST(RoleTrajectory, HoldsEachGameActionForTheRestOfItsGameStep) {
  // predict_role_trajectory (the prediction the controller uses, eqn cut_in_prediction_prob):
  // from x0, the role's action of game step floor((elapsed + k dt) / dt_game) is applied over
  // fine step k, the last action beyond the game horizon.
  const ModelParams p = paper_fit();
  const game::GameSolution sol = solved_front_scene(p);
  const VehicleState x0{30.0, 16.0, 4.0};
  for (game::Role r : {game::Role::kLeader, game::Role::kFollower}) {
    for (double elapsed : {0.0, 0.3, 0.5, 4.2}) {
      VehicleState out[kMpcHorizon + 1];
      predict_role_trajectory(p, sol, r, x0, elapsed, out);
      EXPECT_EQ(out[0].s, x0.s);
      EXPECT_EQ(out[0].l, x0.l);
      VehicleState x = x0;
      for (int k = 0; k < kMpcHorizon; ++k) {
        const int game_step = static_cast<int>(std::floor((elapsed + 0.1 * k) / p.game.dt_s + 1e-9));
        x = game::step_with_action(p.game, p.geometry, game::cutin_action(sol, r, game_step), x, 0.1);
        EXPECT_NEAR(out[k + 1].s, x.s, 1e-9) << "elapsed " << elapsed << ", k " << k;
        EXPECT_NEAR(out[k + 1].l, x.l, 1e-12) << "elapsed " << elapsed << ", k " << k;
        EXPECT_NEAR(out[k + 1].v, x.v, 1e-12) << "elapsed " << elapsed << ", k " << k;
      }
    }
  }
  // The leader steers right at once: from l = 4 it reaches the ego lane's edge (|l| <= 2) after
  // one game step (fine step 10); the follower stays out longer.
  ASSERT_EQ(game::cutin_action(sol, game::Role::kLeader, 0), game::Action::kSteerRight);
  VehicleState now[kMpcHorizon + 1];
  predict_role_trajectory(p, sol, game::Role::kLeader, x0, 0.0, now);
  EXPECT_EQ(crossing_step(p.geometry, now, 0.0), 10);
  EXPECT_GT(now[9].l, 2.0 + 1e-9);
  EXPECT_NEAR(now[10].l, 2.0, 1e-9);
  VehicleState follower[kMpcHorizon + 1];
  predict_role_trajectory(p, sol, game::Role::kFollower, x0, 0.0, follower);
  const int follower_cross = crossing_step(p.geometry, follower, 0.0);
  EXPECT_TRUE(follower_cross == -1 || follower_cross > 10) << follower_cross;
}

TEST(Candidate, AdjacentLaneVehicleApproachingTrafficAheadOfIt) {
  const ModelParams p = paper_fit();
  TrackedObject obj[3];
  obj[0] = TrackedObject{VehicleState{100.0, 16.0, 0.0}, 2, true};  // ego lane
  obj[1] = TrackedObject{VehicleState{30.0, 16.0, 4.0}, 1, true};   // left lane, blocked by 3
  obj[2] = TrackedObject{VehicleState{60.0, 16.0, 4.0}, 3, true};   // left lane, nobody ahead
  const VehicleState ego{0.0, 20.0, 0.0};
  EXPECT_EQ(find_cutin_candidate(p, ego, obj, 3), 1);
  obj[2].valid = false;  // vehicle 1 no longer approaches anybody: no motivation to cut in
  EXPECT_EQ(find_cutin_candidate(p, ego, obj, 3), -1);
  obj[2].valid = true;
  obj[1].x.l = 0.5;  // cut-in finished (|l - l_ego| < delta_l)
  EXPECT_EQ(find_cutin_candidate(p, ego, obj, 3), -1);
}

}  // namespace
}  // namespace ecodrive
