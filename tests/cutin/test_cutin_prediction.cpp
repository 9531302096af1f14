// Crossing step, Sigma, fused prediction and the chance-constraint role selection
// (eqns crossing_step, subset_roles, fused_prediction; eta of eqn mpc_discrete).
#include <gtest/gtest.h>

#include "ecodrive/cutin_prediction.hpp"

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
  const double even[2] = {0.02, 0.02};  // never drop every role
  select_enforced_roles(even, 2, 0.03, keep);
  EXPECT_TRUE(keep[0] || keep[1]);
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
