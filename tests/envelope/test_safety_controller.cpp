// The controllers with the safety envelope in closed loop on the simulated plant (sil::EgoPlant):
// hard-braking leads, lane changes into the ego lane from either side, standstill behind a stopped
// car, lost ego-state frames while stopped, the envelope's override of an unsafe command, and the
// step budget that never lets the game weaken the first solve's command.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "ecodrive/controller.hpp"
#include "ecodrive/step_budget.hpp"
#include "ecodrive_sil/plant.hpp"
#include "ecodrive_sil/traffic.hpp"

namespace ecodrive {
namespace {

constexpr ControllerKind kKinds[3] = {ControllerKind::kOvm, ControllerKind::kEcoBaseline, ControllerKind::kCutinAware};

// One other vehicle: initial state, a longitudinal acceleration from t_accel on (until v_to), and a
// lateral speed toward the ego lane centre (l = 0) that stops there.
struct Other {
  VehicleState x0{};
  double t_accel = 1e9;
  double accel = 0.0;
  double v_to = 0.0;
  double lat_speed = 0.0;
};

struct Outcome {
  double min_gap = 1e9;  // bumper gap while laterally overlapping
  int overrides = 0;
  int fallbacks = 0;
  int fallbacks_after_first = 0;
  double final_v = 0.0;
  std::string log;
};

// Closed loop of `steps` 0.1 s steps; the steps in [lost_from, lost_to) are ECU fallback steps
// (no controller_step: -2 m/s^2 through controller_fallback_step, as after lost EgoState frames).
Outcome run(ControllerKind kind, double v0, const Other& other, int steps = 200, int lost_from = -1, int lost_to = -1) {
  const ModelParams p = paper_fit();
  auto c = std::make_unique<Controller>();
  ControllerConfig cfg;
  cfg.params = p;
  cfg.kind = kind;
  cfg.mpc_delay_steps = 6;
  EXPECT_TRUE(controller_init(*c, cfg));
  sil::EgoPlant plant;
  EXPECT_TRUE(sil::plant_reset(plant, p.powertrain, VehicleState{0.0, v0, 0.0}, 0.1));
  VehicleState o = other.x0;
  Outcome r;
  for (int k = 0; k < steps; ++k) {
    const double t = 0.1 * k;
    ControllerInput in{};
    in.t_s = t;
    in.ego = plant.x;
    in.n_objects = 1;
    in.objects[0] = TrackedObject{o, 2U, true};
    ControllerOutput out{};
    if (k >= lost_from && k < lost_to) {
      controller_fallback_step(*c, in, true, p.mpc.fallback_accel, out);
    } else {
      controller_step(*c, in, out);
    }
    r.overrides += (out.mode == ControlMode::kSafetyOverride) ? 1 : 0;
    const bool fb = out.mode == ControlMode::kFallback;
    r.fallbacks += fb ? 1 : 0;
    r.fallbacks_after_first += (fb && k > 0) ? 1 : 0;
    sil::plant_step(plant, p.powertrain, out.powertrain_command, 0.1);
    // The other vehicle.
    double a = (t >= other.t_accel) ? other.accel : 0.0;
    if ((a < 0.0 && o.v <= other.v_to) || (a > 0.0 && o.v >= other.v_to)) { a = 0.0; }
    VehicleState n = kinematics_step(o, VehicleInput{a, 0.0}, 0.1);
    if (n.v < 0.0) { n.v = 0.0; }
    if (other.lat_speed != 0.0) {
      const double dl = other.lat_speed * 0.1;
      n.l = (std::fabs(o.l) <= dl) ? 0.0 : o.l - std::copysign(dl, o.l);
    }
    o = n;
    if (std::fabs(o.l - plant.x.l) < p.geometry.width_m) {
      r.min_gap = std::min(r.min_gap, o.s - plant.x.s - p.geometry.length_m);
    }
  }
  r.final_v = plant.x.v;
  return r;
}

TEST(SafetyController, HardBrakingLeadIsAvoidedByEveryController) {
  // The cases: 20 m/s behind a 20 m/s lead that brakes to a stop at t = 2 s.
  const double cases[3][2] = {{30.0, 6.0}, {20.0, 6.0}, {30.0, 8.0}};
  for (const ControllerKind kind : kKinds) {
    for (const auto& cs : cases) {
      Other lead{VehicleState{cs[0] + 5.0, 20.0, 0.0}, 2.0, -cs[1], 0.0, 0.0};
      const Outcome r = run(kind, 20.0, lead);
      EXPECT_GT(r.min_gap, 0.0) << "kind " << static_cast<int>(kind) << " gap " << cs[0] << " decel " << cs[1];
      EXPECT_EQ(r.fallbacks_after_first, 0);
    }
  }
}

TEST(SafetyController, LaneChangeIntoTheEgoLaneFromEitherSideIsAvoided) {
  // A car 3 m ahead at 18 m/s (ego 20) changes into the ego lane with free road ahead of it.
  for (const ControllerKind kind : kKinds) {
    for (const double side : {1.0, -1.0}) {
      for (const double lat : {1.0, 2.0}) {
        Other car{VehicleState{3.0 + 5.0, 18.0, 4.0 * side}, 1e9, 0.0, 0.0, lat};
        const Outcome r = run(kind, 20.0, car);
        EXPECT_GT(r.min_gap, 0.0) << "kind " << static_cast<int>(kind) << " side " << side << " v_l " << lat;
      }
    }
  }
}

TEST(SafetyController, StandstillBehindAStoppedCarHoldsAndDrivesOff) {
  for (const ControllerKind kind : kKinds) {
    for (const double gap : {10.0, 12.0, 13.0}) {
      // Stopped car ahead; it drives off at 1 m/s^2 at t = 5 s.
      Other car{VehicleState{gap + 5.0, 0.0, 0.0}, 5.0, 1.0, 15.0, 0.0};
      const Outcome r = run(kind, 0.0, car);
      EXPECT_GT(r.min_gap, 0.5) << "kind " << static_cast<int>(kind) << " gap " << gap;
      // A cold start at standstill may exceed the QP cap once (docs/safety.md); never later.
      EXPECT_EQ(r.fallbacks_after_first, 0) << "kind " << static_cast<int>(kind) << " gap " << gap;
      EXPECT_GT(r.final_v, 2.0) << "the ego drives off when the way is free";
    }
  }
}

TEST(SafetyController, LostEgoStateWhileStoppedEndsWithTheFault) {
  // Stopped 13 m behind a stopped car; two ECU fallback steps (-2 m/s^2) at t = 5.0, 5.1 s; the
  // car ahead drives off at t = 8 s. The fallback lasts exactly the fault and the ego drives off.
  for (const ControllerKind kind : {ControllerKind::kEcoBaseline, ControllerKind::kCutinAware}) {
    Other car{VehicleState{13.0 + 5.0, 0.0, 0.0}, 8.0, 1.0, 15.0, 0.0};
    const Outcome r = run(kind, 0.0, car, 200, 50, 52);
    EXPECT_EQ(r.fallbacks_after_first, 2) << static_cast<int>(kind);
    EXPECT_GT(r.final_v, 2.0);
    EXPECT_GT(r.min_gap, 0.5);
  }
}

TEST(SafetyController, EnvelopeOverridesAnUnsafeCommandAndCountsIt) {
  const ModelParams p = paper_fit();
  auto c = std::make_unique<Controller>();
  ControllerConfig cfg;
  cfg.kind = ControllerKind::kOvm;
  ASSERT_TRUE(controller_init(*c, cfg));
  ControllerInput in{};
  in.ego = VehicleState{0.0, 20.0, 0.0};
  in.n_objects = 1;
  // A slow car 8 m ahead, 2.7 m to the side: not OVM's predecessor (|dl| > W_veh), so OVM
  // accelerates; but it overlaps the ego lane within the safety margin.
  in.objects[0] = TrackedObject{VehicleState{5.0 + 8.0, 10.0, 2.7}, 2U, true};
  ControllerOutput out{};
  controller_step(*c, in, out);
  EXPECT_EQ(out.mode, ControlMode::kSafetyOverride);
  EXPECT_TRUE(out.envelope.violated);
  EXPECT_LT(out.accel_command, out.controller_accel);
  EXPECT_LE(out.accel_command, out.envelope.max_accel);
  EXPECT_EQ(c->safety_overrides, 1U);
  EXPECT_DOUBLE_EQ(out.powertrain_command, resistance(p.powertrain.resistance, 20.0) + out.accel_command);
}

TEST(SafetyController, FallbackStepBrakesHarderWhenTheEnvelopeRequiresIt) {
  const ModelParams p = paper_fit();
  auto c = std::make_unique<Controller>();
  ControllerConfig cfg;
  ASSERT_TRUE(controller_init(*c, cfg));
  ControllerInput in{};
  in.ego = VehicleState{0.0, 20.0, 0.0};
  in.n_objects = 1;
  in.objects[0] = TrackedObject{VehicleState{5.0 + 30.0, 0.0, 0.0}, 2U, true};
  ControllerOutput out{};
  controller_fallback_step(*c, in, true, p.mpc.fallback_accel, out);
  EXPECT_EQ(out.mode, ControlMode::kSafetyOverride);
  EXPECT_LT(out.accel_command, p.mpc.fallback_accel);
  // Without an ego state there is nothing to check: the fallback command stands.
  controller_fallback_step(*c, in, false, p.mpc.fallback_accel, out);
  EXPECT_EQ(out.mode, ControlMode::kFallback);
  EXPECT_DOUBLE_EQ(out.accel_command, p.mpc.fallback_accel);
}

TEST(SafetyController, FirstSolveNeverYieldsToTheGame) {
  // Randomised cut-in scenes at t = 0 (a game instant, cold QP): the proposed controller's command
  // is never a fallback; when its cut-in solve does not finish, it is the first solve's command.
  const ModelParams p = paper_fit();
  int scenes = 0, deferred = 0;
  for (double s1 = 0.0; s1 <= 40.0; s1 += 5.0) {
    for (double v0 = 15.0; v0 <= 25.0; v0 += 2.5) {
      for (double h0 = 40.0; h0 <= 120.0; h0 += 40.0) {
        sil::CutinScenarioConfig sc;
        sc.cutin_s0 = s1;
        sc.ego_v0 = v0;
        sc.ego_headway0 = h0;
        const game::GameScene scene = sil::cutin_scenario(p.geometry, p.game, sc);
        ControllerInput in{};
        in.ego = scene.ego;
        in.objects[in.n_objects++] = TrackedObject{scene.cutin, 1U, true};
        in.objects[in.n_objects++] = TrackedObject{scene.traffic[0], 2U, true};
        in.objects[in.n_objects++] = TrackedObject{scene.traffic[1], 3U, true};
        auto base = std::make_unique<Controller>();
        auto prop = std::make_unique<Controller>();
        ControllerConfig cfg;
        cfg.kind = ControllerKind::kEcoBaseline;
        ASSERT_TRUE(controller_init(*base, cfg));
        cfg.kind = ControllerKind::kCutinAware;
        ASSERT_TRUE(controller_init(*prop, cfg));
        ControllerOutput ob{}, op{};
        controller_step(*base, in, ob);
        controller_step(*prop, in, op);
        ++scenes;
        deferred += op.game_deferred ? 1 : 0;
        EXPECT_NE(op.mode, ControlMode::kFallback) << s1 << " " << v0 << " " << h0;
        EXPECT_EQ(op.qp_nocutin.status, ob.qp_nocutin.status);
        if (op.mode == ControlMode::kEcoNoCutin) { EXPECT_DOUBLE_EQ(op.accel_command, ob.accel_command); }
      }
    }
  }
  EXPECT_EQ(scenes, 135);
  RecordProperty("game_deferred", deferred);
}

TEST(SafetyController, GameSlicesKeepTheirBoundAndTheSolutionSaysHowOldItIs) {
  // The proposed controller on cut-in scenes moving at constant speed (open loop, 40 steps): every
  // step runs at most one game slice within its bound (kGameSliceUnits; before the candidate's
  // first solution what the step leaves after the first solve), the solution in use reports its
  // age, a release waits for a running solve, and the age never exceeds two game periods.
  const ModelParams p = paper_fit();
  const int period = game::replan_steps(p.game, p.mpc.dt_s);
  int multi_slice_solves = 0;
  int slices = 0;
  for (double s1 = 0.0; s1 <= 40.0; s1 += 10.0) {
    for (double v0 = 15.0; v0 <= 25.0; v0 += 5.0) {
      sil::CutinScenarioConfig sc;
      sc.cutin_s0 = s1;
      sc.ego_v0 = v0;
      const game::GameScene scene = sil::cutin_scenario(p.geometry, p.game, sc);
      auto c = std::make_unique<Controller>();
      ControllerConfig cfg;
      cfg.kind = ControllerKind::kCutinAware;
      ASSERT_TRUE(controller_init(*c, cfg));
      int last_age = -1;
      for (int k = 0; k < 40; ++k) {
        const double t = 0.1 * k;
        ControllerInput in{};
        in.t_s = t;
        in.ego = VehicleState{scene.ego.s + scene.ego.v * t, scene.ego.v, scene.ego.l};
        const VehicleState xs[3] = {scene.cutin, scene.traffic[0], scene.traffic[1]};
        for (int i = 0; i < 3; ++i) {
          in.objects[in.n_objects++] = TrackedObject{VehicleState{xs[i].s + xs[i].v * t, xs[i].v, xs[i].l},
                                                     static_cast<std::uint8_t>(i + 1), true};
        }
        ControllerOutput out{};
        const bool had_solution = last_age >= 0;
        controller_step(*c, in, out);
        const std::string what = std::to_string(s1) + " " + std::to_string(v0) + " step " + std::to_string(k);
        const int bound = had_solution ? kGameSliceUnits : game_units_before_first_solution(out.qp_nocutin.iterations);
        EXPECT_LE(out.game_slice_units, bound) << what;
        EXPECT_LE(game_slice_bound(out.game_slice_units),
                  had_solution ? kGameSliceInstructions : kStepInstructionCeiling)
            << what;
        slices += (out.game_slice_units > 0) ? 1 : 0;
        if (out.cutin_id < 0) { break; }  // the scene has moved on: no candidate any more
        if (out.game_age_steps >= 0) {
          EXPECT_LE(out.game_age_steps, 2 * period) << what;
          // The age grows by one per step, or a newer solution arrives (never younger than 0).
          if (last_age >= 0 && out.game_age_steps != last_age + 1) {
            EXPECT_LT(out.game_age_steps, last_age + 1) << what;
            multi_slice_solves += (out.game_age_steps > 0) ? 1 : 0;  // finished after its release step
          }
        } else {
          EXPECT_LT(last_age, 0) << what << ": a solution was lost";
        }
        last_age = out.game_age_steps;
      }
      EXPECT_GE(last_age, 0) << s1 << " " << v0 << ": no solution while the candidate lasted";
    }
  }
  EXPECT_GT(slices, 0);
  RecordProperty("solves_finished_after_their_release_step", multi_slice_solves);
  EXPECT_GT(multi_slice_solves, 0);  // some solves do span slices, so the age is exercised
}

}  // namespace
}  // namespace ecodrive
