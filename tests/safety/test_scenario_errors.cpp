// Scenario files with scripted traffic (docs/ecu_sil.md): a valid custom file becomes the
// scenario it describes; every bad input is rejected with its named error and line number.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "ecodrive_sil_can/scenario_file.hpp"

namespace ecodrive::silcan {
namespace {

// The text is rejected with `code`, and the message names the error and the line.
void expect_error(const std::string& text, ScenarioError code, int line) {
  ScenarioFile f;
  std::string error;
  ScenarioError why = ScenarioError::kNone;
  EXPECT_FALSE(parse_scenario_text(text, f, error, &why)) << text;
  EXPECT_EQ(why, code) << text << "\n -> " << error;
  EXPECT_NE(error.find(scenario_error_name(code)), std::string::npos) << error;
  if (line > 0) { EXPECT_NE(error.find("line " + std::to_string(line) + ":"), std::string::npos) << error; }
}

const std::string kCustom = "base = custom\nego = s:0 v:20 l:0\n";  // lines 1, 2

TEST(ScenarioFileCustom, ValidFileBecomesTheScenario) {
  ScenarioFile f;
  std::string error;
  ASSERT_TRUE(parse_scenario_text(kCustom +
                                      "vehicle = id:2 s:40 v:20 l:0\n"
                                      "vehicle = id:3 s:60 v:16 l:4\n"
                                      "vehicle = id:1 s:30 v:16 l:4 role:follower\n"
                                      "maneuver = id:3 t:1.0 lane_change v_l:-1.0 to_l:0\n"
                                      "maneuver = id:2 t:2.0 brake:6 to_v:0\n"
                                      "maneuver = id:3 t:1.5 abort\n"
                                      "cutin_noise = off\nplant_delay_s = 0.3\nfamily = demo\nnote = two cars\n",
                                  f, error))
      << error;
  const sil::Scenario& sc = f.sc;
  EXPECT_EQ(sc.name, "custom");
  EXPECT_DOUBLE_EQ(sc.ego0.v, 20.0);
  ASSERT_TRUE(sc.with_cutin);
  EXPECT_EQ(sc.cutin.id, 1);
  EXPECT_EQ(sc.cutin_role, 1);
  EXPECT_FALSE(sc.cutin_noise);
  ASSERT_EQ(sc.traffic.size(), 2U);
  EXPECT_EQ(sc.traffic[0].id, 2);
  EXPECT_DOUBLE_EQ(sc.traffic[1].x.l, 4.0);
  ASSERT_EQ(sc.maneuvers.size(), 3U);  // sorted by time
  EXPECT_EQ(sc.maneuvers[0].kind, sil::ManeuverKind::kLaneChange);
  EXPECT_EQ(sc.maneuvers[1].kind, sil::ManeuverKind::kAbort);
  EXPECT_DOUBLE_EQ(sc.maneuvers[1].rate, 1.0);  // the lane change's |v_l|
  EXPECT_EQ(sc.maneuvers[2].kind, sil::ManeuverKind::kBrake);
  EXPECT_DOUBLE_EQ(sc.params.powertrain.delay_s, 0.3);
  EXPECT_EQ(f.ctrl.mpc_delay_steps, 3);
  EXPECT_EQ(f.family, "demo");
  EXPECT_EQ(f.note, "two cars");
}

TEST(ScenarioFileCustom, ErrorNamesAreDistinct) {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(ScenarioError::kBadFaults); ++e) {
    EXPECT_TRUE(names.insert(scenario_error_name(static_cast<ScenarioError>(e))).second) << e;
  }
}

TEST(ScenarioFileErrors, Syntax) {
  expect_error("no equals sign\n", ScenarioError::kSyntax, 1);
  expect_error(kCustom + "vehicle = id:2 s: v:1\n", ScenarioError::kSyntax, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:1 lane_change:3 v_l:1 to_l:4\n",
               ScenarioError::kSyntax, 4);
}

TEST(ScenarioFileErrors, UnknownKey) {
  expect_error("colour = red\n", ScenarioError::kUnknownKey, 1);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20 width:3\n", ScenarioError::kUnknownKey, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:1 brake:3 to_v:0 to_l:1\n",
               ScenarioError::kUnknownKey, 4);
}

TEST(ScenarioFileErrors, DuplicateKey) {
  expect_error("steps = 10\nsteps = 20\n", ScenarioError::kDuplicateKey, 2);
  expect_error(kCustom + "ego = v:10\n", ScenarioError::kDuplicateKey, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 s:50 v:20\n", ScenarioError::kDuplicateKey, 3);
}

TEST(ScenarioFileErrors, BadNumber) {
  expect_error("steps = 1.5\n", ScenarioError::kBadNumber, 1);
  expect_error("plant_delay_s = nan\n", ScenarioError::kBadNumber, 1);
  expect_error("mpc_delay_steps = 6x\n", ScenarioError::kBadNumber, 1);
  expect_error(kCustom + "vehicle = id:2 s:4O v:20\n", ScenarioError::kBadNumber, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 v:-1\n", ScenarioError::kBadNumber, 3);
  expect_error(kCustom + "vehicle = id:256 s:40 v:1\n", ScenarioError::kBadNumber, 3);
}

TEST(ScenarioFileErrors, BadValue) {
  expect_error("controller = pid\n", ScenarioError::kBadValue, 1);
  expect_error("base = cutin\nrole = sideways\n", ScenarioError::kBadValue, 2);
  expect_error(kCustom + "vehicle = id:1 s:30 v:16 l:4 role:boss\n", ScenarioError::kBadValue, 3);
  expect_error(kCustom + "vehicle = id:1 s:30 v:16 l:-3 role:leader\n", ScenarioError::kBadValue, 3);
}

TEST(ScenarioFileErrors, MissingField) {
  expect_error(kCustom + "vehicle = id:2 v:20\n", ScenarioError::kMissingField, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:1 brake:3\n", ScenarioError::kMissingField, 4);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:1 to_v:3\n", ScenarioError::kMissingField, 4);
}

TEST(ScenarioFileErrors, WrongBase) {
  expect_error("base = custom\ncutin_s0 = 10\n", ScenarioError::kWrongBase, 2);
  expect_error("vehicle = id:2 s:40 v:20\n", ScenarioError::kWrongBase, 1);
  expect_error("base = cutin\nplant_delay_s = 0.3\n", ScenarioError::kWrongBase, 2);
}

TEST(ScenarioFileErrors, ReservedId) {
  expect_error(kCustom + "vehicle = id:0 s:40 v:20\n", ScenarioError::kReservedId, 3);
}

TEST(ScenarioFileErrors, DuplicateVehicle) {
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nvehicle = id:2 s:80 v:20\n", ScenarioError::kDuplicateVehicle, 4);
}

TEST(ScenarioFileErrors, MoreVehiclesThanObjectSlots) {
  std::string text = kCustom;
  for (int i = 0; i < 9; ++i) { text += "vehicle = id:" + std::to_string(i + 2) + " s:" + std::to_string(20 * (i + 1)) + " v:20\n"; }
  expect_error(text, ScenarioError::kTooManyVehicles, 11);
}

TEST(ScenarioFileErrors, TwoAgents) {
  expect_error(kCustom + "vehicle = id:1 s:30 v:16 l:4 role:leader\nvehicle = id:4 s:60 v:16 l:4 role:leader\n",
               ScenarioError::kTwoAgents, 4);
}

TEST(ScenarioFileErrors, OverlapAtStart) {
  expect_error(kCustom + "vehicle = id:2 s:4 v:20 l:1\n", ScenarioError::kOverlapAtStart, 3);
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nvehicle = id:3 s:43 v:20 l:2\n", ScenarioError::kOverlapAtStart, 4);
}

TEST(ScenarioFileErrors, UnknownVehicle) {
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:7 t:1 brake:3 to_v:0\n", ScenarioError::kUnknownVehicle, 4);
  expect_error("base = no_cutin\nmaneuver = id:3 t:1 brake:3 to_v:0\n", ScenarioError::kUnknownVehicle, 2);
}

TEST(ScenarioFileErrors, AgentManeuver) {
  expect_error("base = cutin\nmaneuver = id:1 t:1 brake:3 to_v:0\n", ScenarioError::kAgentManeuver, 2);
}

TEST(ScenarioFileErrors, ManeuverBeforeStart) {
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:-0.5 brake:3 to_v:0\n",
               ScenarioError::kManeuverBeforeStart, 4);
}

TEST(ScenarioFileErrors, ManeuverAfterEnd) {
  expect_error(kCustom + "steps = 100\nvehicle = id:2 s:40 v:20\nmaneuver = id:2 t:10 brake:3 to_v:0\n",
               ScenarioError::kManeuverAfterEnd, 5);
}

TEST(ScenarioFileErrors, ManeuverOffGrid) {
  expect_error(kCustom + "vehicle = id:2 s:40 v:20\nmaneuver = id:2 t:1.05 brake:3 to_v:0\n",
               ScenarioError::kManeuverOffGrid, 4);
}

TEST(ScenarioFileErrors, ImpossibleManeuver) {
  const std::string car = kCustom + "vehicle = id:2 s:40 v:20 l:4\n";  // line 3
  expect_error(car + "maneuver = id:2 t:1 brake:-3 to_v:0\n", ScenarioError::kImpossibleManeuver, 4);
  expect_error(car + "maneuver = id:2 t:1 brake:3 to_v:25\n", ScenarioError::kImpossibleManeuver, 4);
  expect_error(car + "maneuver = id:2 t:1 accelerate:1 to_v:20\n", ScenarioError::kImpossibleManeuver, 4);
  expect_error(car + "maneuver = id:2 t:1 lane_change v_l:1 to_l:0\n", ScenarioError::kImpossibleManeuver, 4);
  expect_error(car + "maneuver = id:2 t:1 lane_change v_l:0 to_l:0\n", ScenarioError::kImpossibleManeuver, 4);
  expect_error(car + "maneuver = id:2 t:1 abort\n", ScenarioError::kImpossibleManeuver, 4);
  // After a brake to 10 m/s at t = 1 (reached at 2.0 s), braking to 12 m/s at t = 3 is impossible.
  expect_error(car + "maneuver = id:2 t:1 brake:10 to_v:10\nmaneuver = id:2 t:3 brake:2 to_v:12\n",
               ScenarioError::kImpossibleManeuver, 5);
  // A lane change that has already ended cannot be aborted.
  expect_error(car + "maneuver = id:2 t:1 lane_change v_l:-2 to_l:0\nmaneuver = id:2 t:4 abort\n",
               ScenarioError::kImpossibleManeuver, 5);
}

TEST(ScenarioFileErrors, BadFaults) {
  expect_error("faults = drop_rate=7\n", ScenarioError::kBadFaults, 1);
  expect_error("faults = drop_from=2.5\n", ScenarioError::kBadFaults, 1);
}

TEST(ScenarioFileErrors, CannotRead) {
  ScenarioFile f;
  std::string error;
  ScenarioError why = ScenarioError::kNone;
  EXPECT_FALSE(load_scenario_file("/nonexistent/x.scn", f, error, &why));
  EXPECT_EQ(why, ScenarioError::kCannotRead);
}

}  // namespace
}  // namespace ecodrive::silcan
