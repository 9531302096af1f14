// Graded response below the MPC's safety margin (issue 9 item 4, docs/mpc.md): a vehicle that
// changes into the ego lane closer than the MPC margin (tau_min v + d_min + d_margin) but outside
// the safety envelope's RSS distance is answered by a comfortable braking, not by full braking;
// one inside the RSS distance still gets the hard braking it requires.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "ecodrive/controller.hpp"
#include "ecodrive_sil/plant.hpp"

namespace ecodrive {
namespace {

struct Outcome {
  double min_command = 0.0;  // smallest a_d commanded [m/s^2]
  double min_gap = 1e9;      // bumper gap while laterally overlapping [m]
  double min_margin = 1e9;   // smallest gap - (tau_min v + d_min) once the car is in the lane [m]
  int violated_steps = 0;    // steps the envelope reported a violation
};

// Closed loop (sil::EgoPlant, 0.6 s delay): the ego at v0 and one car at (s0 + L_veh ahead,
// v_car, side * 4) that moves toward the ego lane centre at 2 m/s and keeps its speed.
Outcome run(ControllerKind kind, double v0, double gap0, double v_car, double side) {
  ModelParams p = paper_fit();
  p.mpc.graded_response = true;  // off by default (docs/mpc.md); this test is about the rule itself
  auto c = std::make_unique<Controller>();
  ControllerConfig cfg;
  cfg.params = p;
  cfg.kind = kind;
  cfg.mpc_delay_steps = 6;
  EXPECT_TRUE(controller_init(*c, cfg));
  sil::EgoPlant plant;
  EXPECT_TRUE(sil::plant_reset(plant, p.powertrain, VehicleState{0.0, v0, 0.0}, 0.1));
  VehicleState o{gap0 + p.geometry.length_m, v_car, 4.0 * side};
  Outcome r;
  for (int k = 0; k < 100; ++k) {
    ControllerInput in{};
    in.t_s = 0.1 * k;
    in.ego = plant.x;
    in.n_objects = 1;
    in.objects[0] = TrackedObject{o, 2U, true};
    ControllerOutput out{};
    controller_step(*c, in, out);
    r.min_command = std::min(r.min_command, out.accel_command);
    r.violated_steps += out.envelope.violated ? 1 : 0;
    sil::plant_step(plant, p.powertrain, out.powertrain_command, 0.1);
    VehicleState n = kinematics_step(o, VehicleInput{0.0, 0.0}, 0.1);
    n.l = (std::fabs(o.l) <= 0.2) ? 0.0 : o.l - std::copysign(0.2, o.l);
    o = n;
    if (std::fabs(o.l - plant.x.l) < p.geometry.width_m) {
      const double gap = o.s - plant.x.s - p.geometry.length_m;
      r.min_gap = std::min(r.min_gap, gap);
      r.min_margin = std::min(r.min_margin, gap - (p.mpc.tau_min_s * plant.x.v + p.mpc.d_min_m));
    }
  }
  return r;
}

TEST(GradedResponse, CutInBelowTheMarginButRssSafeIsClosedByComfortableBraking) {
  const ModelParams p = paper_fit();
  for (const ControllerKind kind : {ControllerKind::kEcoBaseline, ControllerKind::kCutinAware}) {
    for (const double side : {1.0, -1.0}) {
      // 20 m/s behind a car changing in 12 m ahead at 22 m/s: the MPC margin (0.67 s x 20 m/s +
      // 3 m = 16.4 m, plus d_margin(k)) is violated, the RSS distance (about 9 m) is not.
      const Outcome r = run(kind, 20.0, 12.0, 22.0, side);
      SCOPED_TRACE(::testing::Message() << "kind " << static_cast<int>(kind) << " side " << side);
      EXPECT_LT(r.min_margin, 0.0) << "the case must start below the MPC margin";
      EXPECT_EQ(r.violated_steps, 0) << "the case must stay RSS-safe";
      EXPECT_GE(r.min_command, -p.mpc.comfort_decel - 1e-6);
      EXPECT_GT(r.min_gap, 0.0);
    }
  }
}

TEST(GradedResponse, RssUnsafeCutInStillBrakesHard) {
  for (const ControllerKind kind : {ControllerKind::kEcoBaseline, ControllerKind::kCutinAware}) {
    for (const double side : {1.0, -1.0}) {
      // 20 m/s behind a car changing in 3 m ahead at 14 m/s: inside the RSS distance.
      const Outcome r = run(kind, 20.0, 3.0, 14.0, side);
      SCOPED_TRACE(::testing::Message() << "kind " << static_cast<int>(kind) << " side " << side);
      EXPECT_GT(r.violated_steps, 0);
      EXPECT_LE(r.min_command, -5.0);
    }
  }
}

}  // namespace
}  // namespace ecodrive
