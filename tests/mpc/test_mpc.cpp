// The eco-driving MPC: every QP met along the paper's closed-loop runs satisfies its KKT
// conditions, warm start gives the cold-start optimum, the condensation matches a forward
// simulation, and the controller step allocates nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

#include "ecodrive/controller.hpp"
#include "ecodrive/qp/soft_constraints.hpp"
#include "ecodrive_sil/paper_tables.hpp"

// --- malloc counter (linked with -Wl,--wrap=malloc) ---
extern "C" void* __real_malloc(std::size_t size);
static long g_malloc_calls = 0;
extern "C" void* __wrap_malloc(std::size_t size) {
  ++g_malloc_calls;
  return __real_malloc(size);
}

// --- operator new counter: catches std containers, whose allocation goes through libstdc++ ---
void* operator new(std::size_t size) {
  ++g_malloc_calls;
  void* p = __real_malloc(size == 0 ? 1 : size);
  if (p == nullptr) { std::abort(); }
  return p;
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ecodrive {
namespace {

TEST(AllocationCounter, SeesBothMallocAndNew) {
  const long before = g_malloc_calls;
  auto v = std::make_unique<std::vector<int>>(100);
  void* volatile raw = std::malloc(64);  // volatile: the pair must not be elided
  std::free(raw);
  EXPECT_GE(g_malloc_calls - before, 3);  // the unique_ptr, the vector's buffer, the malloc
}

struct Kkt {
  double stationarity = 0.0;  // ||Hx + f + A'l_r + l_b||_inf / scale
  double primal = 0.0;        // largest bound/row violation
  double dual = 0.0;          // largest wrong-sign multiplier
  double complementarity = 0.0;  // largest |lambda| * distance to its active side
};

Kkt kkt(const MpcQp& p, const MpcQpWorkspace& ws) {
  Kkt k;
  const int n = p.n;
  const int m = p.m;
  double scale = 1.0;
  for (int i = 0; i < n; ++i) { scale = std::max(scale, std::fabs(p.f(i))); }
  for (int i = 0; i < n; ++i) {
    double g = p.f(i) + ws.lambda_bounds(i);
    for (int j = 0; j < n; ++j) { g += p.H(i, j) * ws.x(j); }
    for (int r = 0; r < m; ++r) { g += p.A(r, i) * ws.lambda_rows(r); }
    k.stationarity = std::max(k.stationarity, std::fabs(g) / scale);
  }
  auto side = [&](double val, double lo, double up, double lam) {
    k.primal = std::max({k.primal, lo - val, val - up});
    if (lam > 0.0) {
      k.complementarity = std::max(k.complementarity, lam * std::fabs(up - val) / scale);
      if (!std::isfinite(up)) { k.dual = std::max(k.dual, lam); }
    } else if (lam < 0.0) {
      k.complementarity = std::max(k.complementarity, -lam * std::fabs(val - lo) / scale);
      if (!std::isfinite(lo)) { k.dual = std::max(k.dual, -lam); }
    }
  };
  for (int i = 0; i < n; ++i) { side(ws.x(i), p.lb(i), p.ub(i), ws.lambda_bounds(i)); }
  for (int r = 0; r < m; ++r) {
    double ax = 0.0;
    for (int j = 0; j < n; ++j) { ax += p.A(r, j) * ws.x(j); }
    side(ax, p.bl(r), p.bu(r), ws.lambda_rows(r));
  }
  return k;
}

TEST(MpcClosedLoop, EveryQpOfThePaperRunsSatisfiesKktAndWarmEqualsCold) {
  auto cold = std::make_unique<MpcQpDenseWorkspace>();  // the same QP with its rows stored densely
  auto full = std::make_unique<MpcQp>();  // H and A written out (the controller keeps neither)
  int checked = 0;
  for (const sil::NoCutinCase& c : sil::kNoCutinCases) {
    const sil::Scenario sc = sil::no_cutin_scenario(paper_fit(), c.plant_delay_s);
    const ControllerConfig cfg = sil::paper_controller_config(sc, ControllerKind::kEcoBaseline, c.mpc_considers_delay);
    bool setup = false;
    sil::RunResult run;
    std::string err;
    ASSERT_TRUE(sil::run_closed_loop(sc, cfg, run, err, [&](const Controller& ctrl, const ControllerInput& in,
                                                            const ControllerOutput& out) {
      ASSERT_EQ(out.qp_nocutin.status, qp::Status::kOptimal) << "t = " << in.t_s;
      mpc_assemble_qp(ctrl.mpc, *full);
      const Kkt k = kkt(*full, ctrl.mpc.ws);
      EXPECT_LT(k.stationarity, 1e-8) << "t = " << in.t_s;
      EXPECT_LT(k.primal, 1e-8) << "t = " << in.t_s;
      EXPECT_LT(k.dual, 1e-12) << "t = " << in.t_s;
      EXPECT_LT(k.complementarity, 1e-8) << "t = " << in.t_s;
      EXPECT_NEAR(ctrl.mpc.ws.x(ctrl.mpc.layout.slack), 0.0, 1e-9) << "feasible: no slack, t = " << in.t_s;
      // The same QP from a cold start reaches the same optimum.
      if (!setup) {
        ASSERT_EQ(qp::qp_setup(*cold, *full), qp::Status::kOptimal);
        setup = true;
      }
      qp::qp_reset_working_set(*cold);
      const qp::Result r = qp::qp_solve(*cold, ctrl.mpc.qp, qp::Settings{});
      ASSERT_EQ(r.status, qp::Status::kOptimal);
      for (int i = 0; i < ctrl.mpc.qp.n; ++i) {
        EXPECT_NEAR(cold->x(i), ctrl.mpc.ws.x(i), 1e-9 * (1.0 + std::fabs(cold->x(i))));
      }
      ++checked;
    })) << err;
  }
  EXPECT_EQ(checked, 3 * 150);
}

// One predecessor at (s0, v0), constant speed, safety enforced.
MpcTargets one_predecessor(double s0, double v0) {
  MpcTargets t;
  t.count = 1;
  t.probability[0] = 1.0;
  t.enforce_safety[0] = true;
  predict_constant_speed(t.prediction[0], s0, v0, 0.1);
  return t;
}

TEST(MpcCondensation, PlanMatchesForwardSimulationOfItsAccelerations) {
  auto mpc = std::make_unique<MpcController>();
  const ModelParams p = paper_fit();
  ASSERT_TRUE(mpc_configure(*mpc, p.mpc, p.powertrain.saturation, p.geometry, 6));
  MpcEgo ego;
  ego.s = 0.0;
  ego.v = 20.0;
  for (int i = 0; i < 6; ++i) { ego.past_accel[i] = -0.1 * i; }
  const MpcTargets t = one_predecessor(40.0, 16.0);  // close: safety rows bind
  MpcOutput out;
  mpc_solve(*mpc, ego, t, out);
  ASSERT_EQ(out.qp.status, qp::Status::kOptimal);
  // The first q accelerations are the delay line; the command is a(q).
  for (int i = 0; i < 6; ++i) { EXPECT_DOUBLE_EQ(out.a[i], ego.past_accel[i]); }
  EXPECT_DOUBLE_EQ(out.accel_command, out.a[6]);
  // The QP's rows evaluated at its solution equal the simulated plan.
  const MpcLayout& L = mpc->layout;
  for (int j = 0; j < L.n_free; ++j) {
    const int k = L.q + j + 1;
    double v = 0.0, y = 0.0;
    for (int c = 0; c < L.n_free; ++c) {
      v += mpc_row_entry(*mpc, L.speed_row + j, c) * mpc->ws.x(c);
      y += mpc_row_entry(*mpc, L.safety_row + j, c) * mpc->ws.x(c);
    }
    EXPECT_NEAR(v - mpc->qp.bl(L.speed_row + j), out.v[k], 1e-9);
    // safety row: s + tau_min v; its bound is the prediction minus margins.
    const double bound = t.prediction[0].s[k] - p.geometry.length_m - p.mpc.d_min_m - p.mpc.margin_rate * 0.1 * k;
    EXPECT_NEAR(bound - mpc->qp.bu(L.safety_row + j) + y, out.s[k] + p.mpc.tau_min_s * out.v[k], 1e-8);
    EXPECT_LE(out.s[k] + p.mpc.tau_min_s * out.v[k], bound + 1e-7 + out.slack);
  }
}

// The closed-form H and A (never stored by the controller) are, bit for bit, the matrices of the
// explicit condensation: gv and gy written out, H = 2 q_g gy'gy + 2 q_a I, the rows of A, and the
// shared slack added by qp::soften_rows; and the setup from them equals qp_setup on that Problem.
TEST(MpcClosedForm, EqualsTheExplicitCondensationBitForBit) {
  const ModelParams prm = paper_fit();
  const MpcParams& P = prm.mpc;
  const SaturationParams& sat = prm.powertrain.saturation;
  for (const int q : {0, 1, 6, 49}) {
    auto mpc = std::make_unique<MpcController>();
    ASSERT_TRUE(mpc_configure(*mpc, P, sat, prm.geometry, q));
    const MpcLayout& L = mpc->layout;
    const double dt = P.dt_s;
    auto gv = std::make_unique<Eigen::Matrix<double, kMpcHorizon, kMpcHorizon>>();
    auto gy = std::make_unique<Eigen::Matrix<double, kMpcHorizon, kMpcHorizon>>();
    gv->setZero();
    gy->setZero();
    for (int k = 1; k <= kMpcHorizon; ++k) {
      for (int j = 0; j < L.n_free; ++j) {
        if (q + j < k) {
          (*gv)(k - 1, j) = dt;
          (*gy)(k - 1, j) = dt * dt * (static_cast<double>(k - q - j) - 0.5) + P.tau_s * dt;
        }
      }
    }
    auto ref = std::make_unique<MpcQp>();
    MpcQp& p = *ref;
    p.n = L.n_free;
    p.m = L.m;
    p.H.setZero();
    p.A.setZero();
    for (int r = 0; r < L.n_free; ++r) {
      for (int c = 0; c < L.n_free; ++c) {
        double acc = 0.0;
        for (int k = 0; k < kMpcHorizon; ++k) { acc += (*gy)(k, r) * (*gy)(k, c); }
        p.H(r, c) = 2.0 * P.q_g * acc;
      }
      p.H(r, r) += 2.0 * P.q_a;
    }
    for (int j = 0; j < L.n_free; ++j) {
      const int k = q + j + 1;
      for (int c = 0; c < L.n_free; ++c) {
        p.A(L.speed_row + j, c) = (*gv)(k - 1, c);
        p.A(L.safety_row + j, c) = (*gy)(k - 1, c) + (P.tau_min_s - P.tau_s) * (*gv)(k - 1, c);
        const double dv = (q + j >= 1) ? (*gv)(q + j - 1, c) : 0.0;
        p.A(L.power1_row + j, c) = -sat.m1 * dv;
        p.A(L.power2_row + j, c) = -sat.m2 * dv;
      }
      p.A(L.power1_row + j, j) += 1.0;
      p.A(L.power2_row + j, j) += 1.0;
    }
    for (int j = 0; j < L.n_free; ++j) {
      p.lb(j) = sat.u_min;
      p.ub(j) = sat.u_max;
    }
    p.f.setZero();
    p.bl.setConstant(-qp::kInf);
    p.bu.setConstant(qp::kInf);
    for (int j = 0; j < L.n_free; ++j) { p.bu(L.safety_row + j) = 0.0; }
    ASSERT_EQ(qp::soften_rows(p, L.safety_row, L.safety_row + L.n_free - 1, P.slack_linear, P.slack_quadratic).slack,
              L.slack);
    ASSERT_EQ(p.n, L.n);
    for (int c = 0; c < L.n; ++c) {
      for (int r = 0; r < L.n; ++r) {
        ASSERT_EQ(mpc_hessian_entry(*mpc, r, c), p.H(r, c)) << "q " << q << " H(" << r << ", " << c << ")";
      }
      for (int i = 0; i < L.m; ++i) {
        ASSERT_EQ(mpc_row_entry(*mpc, i, c), p.A(i, c)) << "q " << q << " A(" << i << ", " << c << ")";
      }
    }
    for (int j = 0; j < L.n; ++j) {
      ASSERT_EQ(mpc->qp.lb(j), p.lb(j));
      ASSERT_EQ(mpc->qp.ub(j), p.ub(j));
    }
    for (int i = 0; i < L.m; ++i) {
      ASSERT_EQ(mpc->qp.bl(i), p.bl(i));
      ASSERT_EQ(mpc->qp.bu(i), p.bu(i));
    }
    // The setup from the closed form factors H as the stored matrices do, to the last bit; the
    // solver's structured rows (qp::IntegratorRows) are the condensation's A up to rounding of
    // their coefficients (dt^2 (j - c + 1/2) + tau_min dt against gy + (tau_min - tau) gv).
    auto ws = std::make_unique<MpcQpDenseWorkspace>();
    ASSERT_EQ(qp::qp_setup(*ws, p), qp::Status::kOptimal);
    for (int c = 0; c < L.n; ++c) {
      for (int r = 0; r < L.n; ++r) { ASSERT_EQ(ws->Linv(r, c), mpc->ws.Linv(r, c)); }
    }
    Eigen::Matrix<double, kMpcMaxVars, 1> row;
    for (int i = 0; i < L.m; ++i) {
      qp::integrator_row_dense(mpc->ws.rows, i, row);
      for (int c = 0; c < L.n; ++c) {
        ASSERT_NEAR(row(c), p.A(i, c), 1e-15 * (1.0 + std::fabs(p.A(i, c))))
            << "q " << q << " A(" << i << ", " << c << ")";
      }
      ASSERT_NEAR(ws->row_norm2(i), mpc->ws.row_norm2(i), 1e-12 * ws->row_norm2(i)) << "q " << q << " row " << i;
    }
  }
}

TEST(MpcSoftSafety, InfeasibleHardSafetyStillGivesAFullBrakingCommand) {
  auto mpc = std::make_unique<MpcController>();
  const ModelParams p = paper_fit();
  ASSERT_TRUE(mpc_configure(*mpc, p.mpc, p.powertrain.saturation, p.geometry, 6));
  MpcEgo ego;
  ego.v = 20.0;
  const MpcTargets t = one_predecessor(8.0, 10.0);  // a vehicle 3 m ahead, 10 m/s slower
  MpcOutput out;
  mpc_solve(*mpc, ego, t, out);
  ASSERT_EQ(out.qp.status, qp::Status::kOptimal);
  EXPECT_GT(out.slack, 0.0);
  EXPECT_EQ(out.fallback, MpcFallback::kNone);
  EXPECT_NEAR(out.accel_command, p.powertrain.saturation.u_min, 1e-6);
}

TEST(MpcConfigure, RejectsInvalidDelayAndWeights) {
  auto mpc = std::make_unique<MpcController>();
  const ModelParams p = paper_fit();
  EXPECT_FALSE(mpc_configure(*mpc, p.mpc, p.powertrain.saturation, p.geometry, -1));
  EXPECT_FALSE(mpc_configure(*mpc, p.mpc, p.powertrain.saturation, p.geometry, kMpcHorizon));
  MpcParams bad = p.mpc;
  bad.q_a = 0.0;
  EXPECT_FALSE(mpc_configure(*mpc, bad, p.powertrain.saturation, p.geometry, 6));
  MpcOutput out;
  mpc_solve(*mpc, MpcEgo{}, MpcTargets{}, out);
  EXPECT_EQ(out.fallback, MpcFallback::kNotConfigured);
}

TEST(ControllerStep, AllocatesNothing) {
  for (const ControllerKind kind : {ControllerKind::kOvm, ControllerKind::kEcoBaseline, ControllerKind::kCutinAware}) {
    auto ctrl = std::make_unique<Controller>();
    ControllerConfig cfg;
    cfg.kind = kind;
    ASSERT_TRUE(controller_init(*ctrl, cfg));
    ControllerInput in{};
    in.ego = VehicleState{0.0, 20.0, 0.0};
    in.objects[0] = TrackedObject{VehicleState{100.0, 16.0, 0.0}, 2, true};
    in.objects[1] = TrackedObject{VehicleState{30.0, 16.0, 4.0}, 1, true};
    in.objects[2] = TrackedObject{VehicleState{60.0, 16.0, 4.0}, 3, true};
    in.n_objects = 3;
    ControllerOutput out;
    const long before = g_malloc_calls;
    Eigen::internal::set_is_malloc_allowed(false);
    for (int k = 0; k < 20; ++k) {
      in.t_s = 0.1 * k;
      controller_step(*ctrl, in, out);
      in.ego.s += 2.0;
      in.objects[0].x.s += 1.6;
      in.objects[1].x.s += 1.6;
      in.objects[2].x.s += 1.6;
    }
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(g_malloc_calls - before, 0) << "kind " << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace ecodrive
