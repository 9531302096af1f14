// The shipped scenario files parse into the paper's scenarios; bad files give clear errors.
#include <gtest/gtest.h>

#include "ecodrive_sil_can/can_loop.hpp"

namespace ecodrive::silcan {
namespace {

std::string path(const char* name) { return std::string(ECODRIVE_SCENARIO_DIR) + "/" + name; }

TEST(ScenarioFiles, ShippedFilesAreThePaperScenarios) {
  ScenarioFile f;
  std::string error;
  ASSERT_TRUE(load_scenario_file(path("no_cutin_delay06_ignored.scn"), f, error)) << error;
  EXPECT_FALSE(f.sc.with_cutin);
  EXPECT_DOUBLE_EQ(f.sc.params.powertrain.delay_s, 0.6);
  EXPECT_EQ(f.ctrl.mpc_delay_steps, 0);
  ASSERT_TRUE(load_scenario_file(path("no_cutin_delay06.scn"), f, error)) << error;
  EXPECT_EQ(f.ctrl.mpc_delay_steps, 6);
  ASSERT_TRUE(load_scenario_file(path("no_cutin_delay0.scn"), f, error)) << error;
  EXPECT_DOUBLE_EQ(f.sc.params.powertrain.delay_s, 0.0);
  for (const char* n : {"cutin_front_leader.scn", "cutin_front_follower.scn", "cutin_behind_leader.scn",
                        "cutin_behind_follower.scn"}) {
    ASSERT_TRUE(load_scenario_file(path(n), f, error)) << error;
    EXPECT_TRUE(f.sc.with_cutin) << n;
    EXPECT_EQ(f.ctrl.kind, ControllerKind::kCutinAware) << n;
    const sil::Scenario ref = sil::paper_cutin_scenario(paper_fit(), std::string(n).find("front") != std::string::npos ? 30.0 : 0.0,
                                                        std::string(n).find("leader") != std::string::npos ? 0 : 1, 1);
    EXPECT_DOUBLE_EQ(f.sc.cutin.x.s, ref.cutin.x.s) << n;
    EXPECT_EQ(f.sc.cutin_role, ref.cutin_role) << n;
    EXPECT_EQ(f.sc.traffic.size(), ref.traffic.size()) << n;
  }
}

TEST(ScenarioFiles, BadInputIsReportedWithTheLine) {
  ScenarioFile f;
  std::string error;
  EXPECT_FALSE(parse_scenario_text("base = cutin\nrole = sideways\n", f, error));
  EXPECT_NE(error.find("line 2"), std::string::npos) << error;
  EXPECT_FALSE(parse_scenario_text("no equals sign\n", f, error));
  EXPECT_FALSE(parse_scenario_text("plant_delay_s = nan\n", f, error));
  EXPECT_FALSE(parse_scenario_text("colour = red\n", f, error));
  EXPECT_FALSE(parse_scenario_text("faults = drop_rate=7\n", f, error));
  EXPECT_FALSE(load_scenario_file("/nonexistent/x.scn", f, error));
  EXPECT_TRUE(parse_scenario_text("# comment only\n\ncontroller = ovm # trailing\nsteps = 20\n", f, error)) << error;
  EXPECT_EQ(f.ctrl.kind, ControllerKind::kOvm);
  EXPECT_EQ(f.sc.steps, 20);
}

}  // namespace
}  // namespace ecodrive::silcan
