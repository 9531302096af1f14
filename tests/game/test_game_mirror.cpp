// Both sides (issue 9 item 3): a cut-in from the right is the mirror image of the same cut-in
// from the left, exactly: the game on the mirrored scene, its one-step predictions, the SIL agent
// and the closed loop of the proposed controller (game/mirror.hpp).
#include <gtest/gtest.h>

#include <string>

#include "ecodrive/controller.hpp"
#include "ecodrive/game/game.hpp"
#include "ecodrive/game/mirror.hpp"
#include "ecodrive_sil/scenario.hpp"
#include "ecodrive_sil/traffic.hpp"

namespace ecodrive::game {
namespace {

GameWorkspace& workspace() {
  static GameWorkspace ws;  // ~118 kB: static, as on the ECU
  return ws;
}

// A left-side scene: ego at (0, v0, 0), the cut-in at (s1, v1, l1), vehicle 2 ahead of the ego
// and vehicle 3 ahead of the cut-in in the left lane.
GameScene left_scene(double s1, double v1, double l1, double v0) {
  GameScene sc{};
  sc.ego = VehicleState{0.0, v0, 0.0};
  sc.cutin = VehicleState{s1, v1, l1};
  sc.traffic[0] = VehicleState{100.0, 16.0, 0.0};
  sc.traffic[1] = VehicleState{s1 + 30.0, 16.0, 4.0};
  sc.n_traffic = 2;
  return sc;
}

// The same scene with every lateral position reflected at the ego lane (l -> -l, l_target = 0).
GameScene right_scene(const GameScene& left) {
  GameScene sc = left;
  sc.ego.l = -left.ego.l;
  sc.cutin.l = -left.cutin.l;
  for (VehicleState& x : sc.traffic) { x.l = -x.l; }
  return sc;
}

void expect_same_solution(const GameSolution& a, const GameSolution& b, const char* what) {
  ASSERT_EQ(a.status, GameStatus::kOk) << what;
  ASSERT_EQ(b.status, GameStatus::kOk) << what;
  EXPECT_EQ(a.cutin_set, b.cutin_set) << what;
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(a.cutin_seq[r], b.cutin_seq[r]) << what << " role " << r;
    EXPECT_EQ(a.ego_seq[r], b.ego_seq[r]) << what << " role " << r;
    EXPECT_EQ(a.cutin_value[r], b.cutin_value[r]) << what << " role " << r;  // bit-equal
    EXPECT_EQ(a.ego_value[r], b.ego_value[r]) << what << " role " << r;
    EXPECT_EQ(a.follower_set_size[r], b.follower_set_size[r]) << what << " role " << r;
  }
  EXPECT_EQ(a.pair_evaluations, b.pair_evaluations) << what;
}

TEST(GameMirror, SideOfAndTheReflection) {
  const GameParams p{};
  EXPECT_EQ(side_of(p, 4.0), Side::kLeft);
  EXPECT_EQ(side_of(p, -4.0), Side::kRight);
  const VehicleState x{12.0, 17.0, -3.25};
  EXPECT_EQ(mirror_state(p, Side::kRight, x).l, 3.25);
  EXPECT_EQ(mirror_state(p, Side::kRight, x).s, x.s);
  EXPECT_EQ(mirror_state(p, Side::kRight, mirror_state(p, Side::kRight, x)).l, x.l);
  EXPECT_EQ(mirror_state(p, Side::kLeft, x).l, x.l);  // the left side is the game's own frame
}

TEST(GameMirror, RightSideSceneGivesTheMirrorImageOfTheLeftSideResult) {
  const GameParams p{};
  const Geometry g{};
  struct Case {
    double s1, v1, l1, v0;
    const char* what;
  };
  const Case cases[] = {
      {30.0, 16.0, 4.0, 20.0, "in front, t = 0"}, {0.0, 16.0, 4.0, 20.0, "from behind"},
      {15.0, 16.0, 4.0, 20.0, "15 m ahead"},      {0.0, 16.0, 3.0, 16.0, "between lanes alongside"},
      {20.0, 17.0, 2.0, 20.0, "one step to go"},  {15.0, 16.0, 1.5, 20.0, "1.5 m to go"},
      {-5.0, 22.0, 3.6, 18.0, "behind, faster"},
  };
  for (const Case& c : cases) {
    const GameScene left = left_scene(c.s1, c.v1, c.l1, c.v0);
    GameSolution sl{};
    GameSolution sr{};
    ASSERT_EQ(solve_game(p, g, left, workspace(), sl), GameStatus::kOk) << c.what;
    ASSERT_EQ(solve_game_sided(p, g, right_scene(left), Side::kRight, workspace(), sr), GameStatus::kOk) << c.what;
    expect_same_solution(sl, sr, c.what);
    // The one-step predictions of each role's held action are mirror images, bit for bit.
    for (Role r : {Role::kLeader, Role::kFollower}) {
      for (int k = 0; k < kHorizon; ++k) {
        const VehicleState xl = step_with_action(p, g, cutin_action(sl, r, k), left.cutin, 0.1);
        const VehicleState xr =
            step_with_action_sided(p, g, cutin_action(sr, r, k), right_scene(left).cutin, 0.1, Side::kRight);
        EXPECT_EQ(xr.s, xl.s) << c.what;
        EXPECT_EQ(xr.v, xl.v) << c.what;
        EXPECT_EQ(xr.l, -xl.l) << c.what;
        const VehicleInput ul = action_input(p, g, cutin_action(sl, r, k), left.cutin, 0.1);
        const VehicleInput ur =
            action_input_sided(p, g, cutin_action(sr, r, k), right_scene(left).cutin, 0.1, Side::kRight);
        EXPECT_EQ(ur.a, ul.a) << c.what;
        EXPECT_EQ(ur.v_l, -ul.v_l) << c.what;
      }
    }
  }
}

TEST(GameMirror, UnmirroredRightSideSceneIsNotTheMirrorImage) {
  // The check above can fail: the right-side scene given to the left-side game as it is (no
  // mirror) is a different game (the cut-in's origin lane is outside its lateral band).
  const GameParams p{};
  const Geometry g{};
  const GameScene left = left_scene(30.0, 16.0, 4.0, 20.0);
  GameSolution sl{};
  GameSolution sr{};
  ASSERT_EQ(solve_game(p, g, left, workspace(), sl), GameStatus::kOk);
  ASSERT_EQ(solve_game(p, g, right_scene(left), workspace(), sr), GameStatus::kOk);
  EXPECT_NE(sl.cutin_value[0], sr.cutin_value[0]);
}

// Closed loop: the proposed controller against the SIL agent (noise off) from the right is the
// mirror image of the run from the left: the same energy, commands and beliefs, the agent's l
// negated (the controller's candidate search, crossing step, Sigma and safety checks are
// symmetric; the game is mirrored at its boundary).
TEST(GameMirror, ClosedLoopFromTheRightMirrorsTheRunFromTheLeft) {
  for (int role = 0; role < 2; ++role) {
    for (double s1 : {30.0, 0.0}) {
      sil::Scenario left = sil::paper_cutin_scenario(paper_fit(), s1, role, 1U);
      left.cutin_noise = false;
      sil::Scenario right = left;
      right.cutin.x.l = -left.cutin.x.l;
      for (sil::VehicleInit& v : right.traffic) { v.x.l = -v.x.l; }
      ControllerConfig ctrl{};
      ctrl.kind = ControllerKind::kCutinAware;
      sil::RunResult rl;
      sil::RunResult rr;
      std::string err;
      ASSERT_TRUE(sil::run_closed_loop(left, ctrl, rl, err)) << err;
      ASSERT_TRUE(sil::run_closed_loop(right, ctrl, rr, err)) << err;
      ASSERT_EQ(rl.samples.size(), rr.samples.size());
      EXPECT_EQ(rl.energy, rr.energy) << "role " << role << " s1 " << s1;
      if (s1 > 0.0) { EXPECT_GT(rl.sigma_steps, 0); }  // in front: the cut-in solve runs
      EXPECT_EQ(rl.sigma_steps, rr.sigma_steps);
      EXPECT_EQ(rl.cross_time, rr.cross_time);
      for (std::size_t k = 0; k < rl.samples.size(); ++k) {
        EXPECT_EQ(rl.samples[k].accel_command, rr.samples[k].accel_command) << k;
        EXPECT_EQ(rl.samples[k].cutin_l, -rr.samples[k].cutin_l) << k;
        EXPECT_EQ(rl.samples[k].p_leader, rr.samples[k].p_leader) << k;
      }
    }
  }
}

}  // namespace
}  // namespace ecodrive::game
