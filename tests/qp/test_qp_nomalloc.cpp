// Heap-free solver: Eigen's runtime malloc guard (EIGEN_RUNTIME_NO_MALLOC, an eigen_assert) is
// switched off around qp_setup / qp_solve at the MPC capacity <51, 200>; any Eigen allocation
// would abort. NDEBUG is dropped for this file so that the guard is live in Release builds.
#undef NDEBUG
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ecodrive/qp/dense_qp.hpp"
#include "ecodrive/qp/soft_constraints.hpp"
#include "qp_test_util.hpp"

namespace ecodrive::qp {
namespace {

Problem<51, 200> g_prob;
Workspace<51, 200> g_ws;

TEST(QpNoMalloc, GuardIsLive) {
  // The guard must be able to fail, else the next test proves nothing.
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::VectorXd v(64);
        v.setZero();
      },
      "heap allocation is forbidden");
}

TEST(QpNoMalloc, SetupAndSolveAllocateNothing) {
  std::mt19937 g(11);
  test::Planted<51, 200> pl;
  for (int t = 0; t < 20; ++t) {
    test::PlantOptions o;
    o.n = 50;
    o.m = 200;
    o.active = t % 2 == 0 ? 3 : 50;
    test::plant_qp(g_prob, o, g, pl);
    // Make rows 190..199 one-sided (keeping the side that carries the planted multiplier).
    for (int i = 190; i < 200; ++i) {
      if (pl.lam_r(i) > 0.0 || (pl.lam_r(i) == 0.0 && std::isfinite(g_prob.bu(i)))) g_prob.bl(i) = -kInf;
      else g_prob.bu(i) = kInf;
    }
    ASSERT_EQ(soften_rows(g_prob, 190, 199, 1e6, 500.0).status, Status::kOptimal);
    Eigen::internal::set_is_malloc_allowed(false);
    const Status st = qp_setup(g_ws, g_prob);
    const Result cold = qp_solve(g_ws, g_prob, Settings{});
    const Result warm = qp_solve(g_ws, g_prob, Settings{});
    Eigen::internal::set_is_malloc_allowed(true);
    ASSERT_EQ(st, Status::kOptimal);
    EXPECT_EQ(cold.status, Status::kOptimal);
    EXPECT_EQ(warm.status, Status::kOptimal);
    for (int j = 0; j < 50; ++j) EXPECT_NEAR(g_ws.x(j), pl.x(j), 1e-6);
  }
}

}  // namespace
}  // namespace ecodrive::qp
