// Benchmarks of the eco-driving MPC: one full MPC step (assembly of f and bounds + QP solve)
// and the QP alone, over every step of the paper's no-cut-in closed loop (iota = 0.6 s,
// delay considered). Reports median and worst per-step time and the iteration counts.
//
//   build/host-release/bench/bench_mpc --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "ecodrive/controller.hpp"
#include "ecodrive_sil/scenario.hpp"

namespace {

using ecodrive::ControllerInput;

// The controller inputs met along the closed-loop run.
std::vector<ControllerInput> record_inputs(int mpc_q) {
  ecodrive::sil::Scenario sc = ecodrive::sil::no_cutin_scenario(ecodrive::paper_fit(), 0.6);
  ecodrive::ControllerConfig cfg;
  cfg.params = sc.params;
  cfg.kind = ecodrive::ControllerKind::kEcoBaseline;
  cfg.mpc_delay_steps = mpc_q;
  ecodrive::sil::RunResult run;
  std::string err;
  ecodrive::sil::run_closed_loop(sc, cfg, run, err);
  return run.inputs;
}

void report(benchmark::State& state, std::vector<double>& us, int max_iter, int n, int m) {
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["worst_us"] = us.back();
  state.counters["max_iter"] = max_iter;
  state.counters["n"] = n;
  state.counters["m"] = m;
}

// One full controller step per iteration, cycling through the recorded run.
void BM_ControllerStep(benchmark::State& state) {
  const auto inputs = record_inputs(6);
  auto ctrl = std::make_unique<ecodrive::Controller>();
  ecodrive::ControllerConfig cfg;
  cfg.kind = ecodrive::ControllerKind::kEcoBaseline;
  cfg.mpc_delay_steps = 6;
  ecodrive::controller_init(*ctrl, cfg);
  std::vector<double> us;
  int max_iter = 0;
  std::size_t k = 0;
  ecodrive::ControllerOutput out;
  for (auto _ : state) {
    if (k == inputs.size()) {
      k = 0;
      ecodrive::controller_init(*ctrl, cfg);  // restart the run: same warm-start history
    }
    const auto t0 = std::chrono::steady_clock::now();
    ecodrive::controller_step(*ctrl, inputs[k++], out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.accel_command);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    max_iter = std::max(max_iter, out.qp_nocutin.iterations);
  }
  report(state, us, max_iter, ctrl->mpc.layout.n, ctrl->mpc.layout.m);
}
BENCHMARK(BM_ControllerStep);

// The QP alone: the problems of the run re-solved with the same warm start (or cold).
void BM_QpAlone(benchmark::State& state) {
  const bool warm = state.range(0) != 0;
  const auto inputs = record_inputs(6);
  auto ctrl = std::make_unique<ecodrive::Controller>();
  ecodrive::ControllerConfig cfg;
  cfg.kind = ecodrive::ControllerKind::kEcoBaseline;
  cfg.mpc_delay_steps = 6;
  ecodrive::controller_init(*ctrl, cfg);
  // Capture every QP (f and bounds) along the run.
  struct Snapshot { ecodrive::MpcQp qp; };
  std::vector<std::unique_ptr<Snapshot>> qps;
  ecodrive::ControllerOutput out;
  for (const auto& in : inputs) {
    ecodrive::controller_step(*ctrl, in, out);
    qps.push_back(std::make_unique<Snapshot>(Snapshot{ctrl->mpc.qp}));
  }
  auto ws = std::make_unique<ecodrive::MpcQpWorkspace>();
  ecodrive::qp::qp_setup(*ws, qps.front()->qp);
  ecodrive::qp::Settings s;
  s.warm_start = warm;
  std::vector<double> us;
  int max_iter = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == qps.size()) { k = 0; ecodrive::qp::qp_reset_working_set(*ws); }
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = ecodrive::qp::qp_solve(*ws, qps[k++]->qp, s);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.objective);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    max_iter = std::max(max_iter, r.iterations);
  }
  report(state, us, max_iter, qps.front()->qp.n, qps.front()->qp.m);
}
BENCHMARK(BM_QpAlone)->Arg(0)->Arg(1)->ArgNames({"warm"});

}  // namespace

BENCHMARK_MAIN();
