// Cut-ins that never begin (docs/cutin.md): the randomized campaign's scenario rnd_00141
// (tools/campaign/gen_random_scenarios.py --seed 1, index 141): a slow leader on the right that the
// game predicts to cut in "after the next step" at every 2 Hz solve, for 10 s, while it keeps its
// lane. The proposed controller may anticipate it for at most max_still_s after it last left its
// lane centre, not for the whole time it puts the cut-in off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>

#include "ecodrive/controller.hpp"
#include "ecodrive_sil/scenario.hpp"

namespace ecodrive {
namespace {

sil::Scenario rnd_00141(const ModelParams& params) {
  sil::Scenario sc{};
  sc.name = "rnd_00141";
  sc.params = params;
  sc.params.powertrain.delay_s = 0.6;
  sc.steps = 150;
  sc.seed = 1537834212U;
  sc.ego0 = VehicleState{0.0, 19.678, 0.0};
  sc.with_cutin = true;
  sc.cutin = sil::VehicleInit{1U, VehicleState{10.109, 13.965, -4.0}};
  sc.cutin_role = 0;  // leader
  sc.traffic.push_back(sil::VehicleInit{2U, VehicleState{56.923, 13.303, 0.0}});
  sc.traffic.push_back(sil::VehicleInit{3U, VehicleState{50.152, 11.815, -4.0}});
  return sc;
}

// Longest time [s] the controller predicted a cut-in (cutin_predicted) while the candidate had not
// moved laterally by 0.2 m over the last second (the campaign's phantom measure, docs/campaigns.md).
double longest_still_prediction(const ModelParams& params) {
  ControllerConfig ctrl{};
  ctrl.params = params;
  ctrl.kind = ControllerKind::kCutinAware;
  std::deque<double> l_hist;
  int run = 0;
  int longest = 0;
  const sil::StepObserver obs = [&](const Controller&, const ControllerInput& in, const ControllerOutput& out) {
    l_hist.push_back(in.objects[0].x.l);  // the agent takes object slot 0
    if (l_hist.size() > 11U) { l_hist.pop_front(); }
    const bool still = std::fabs(l_hist.back() - l_hist.front()) < 0.2;
    run = (out.cutin_predicted && still) ? run + 1 : 0;
    longest = std::max(longest, run);
  };
  sil::RunResult r;
  std::string err;
  EXPECT_TRUE(sil::run_closed_loop(rnd_00141(params), ctrl, r, err, obs)) << err;
  EXPECT_GT(r.cross_time, 9.0);  // it does cut in, 10 s later
  return 0.1 * longest;
}

TEST(PutOffCutin, AnticipationOfACutInThatKeepsBeingPutOffIsBounded) {
  ModelParams p = paper_fit();
  p.cutin.still_rule = true;  // off by default (docs/cutin.md); this test is about the rule itself
  EXPECT_LE(longest_still_prediction(p), 2.0);
}

TEST(PutOffCutin, WithoutTheBoundTheControllerWaitsForItForSeconds) {
  // The same run with the bound switched off: the check above fails on it. The graded response
  // (off by default, docs/mpc.md) is on as in the campaign run that found the case: with it off
  // the ego's harder braking makes the agent cut in at 4.6 s instead of putting it off.
  ModelParams p = paper_fit();
  p.cutin.still_rule = false;
  p.mpc.graded_response = true;
  EXPECT_GT(longest_still_prediction(p), 2.0);
}

}  // namespace
}  // namespace ecodrive
