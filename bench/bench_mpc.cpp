// Benchmarks of the control step: one full MPC step (assembly of f and bounds + QP solve) and
// the QP alone over every step of the paper's no-cut-in closed loop (iota = 0.6 s, delay
// considered), and the whole cut-in-aware step (estimator, 2 Hz game, predictions, both MPC
// solves) over the cut-in-in-front runs. Reports median and worst per-step time, iteration
// counts and the game's pair evaluations.
//
//   build/host-release/bench/bench_mpc --benchmark_min_time=0.5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "ecodrive/controller.hpp"
#include "ecodrive_sil/scenario.hpp"

namespace {

using ecodrive::ControllerConfig;
using ecodrive::ControllerInput;

// A closed-loop run of `kind` on `sc`: its configuration and the inputs the controller saw.
struct Recorded {
  ControllerConfig cfg;
  std::vector<ControllerInput> inputs;
};

Recorded record(const ecodrive::sil::Scenario& sc, ecodrive::ControllerKind kind) {
  Recorded r;
  r.cfg.params = sc.params;
  r.cfg.kind = kind;
  r.cfg.mpc_delay_steps = static_cast<int>(ecodrive::delay_steps(sc.params.powertrain.delay_s, sc.dt_s));
  ecodrive::sil::RunResult run;
  std::string err;
  ecodrive::sil::run_closed_loop(sc, r.cfg, run, err);
  r.inputs = std::move(run.inputs);
  return r;
}

// Median, 99th percentile and worst of the per-step times [us]. On a shared machine the worst
// includes preemptions of the benchmark process; the 99th percentile is the robust figure.
void report_times(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[(us.size() * 99) / 100];
  state.counters["worst_us"] = us.back();
}

// Time every step of a recorded run, cycling through it (re-initialised at each restart, so
// the warm-start history is the run's own); `per_step` sees the controller after each step.
template <typename PerStep>
void time_steps(benchmark::State& state, const Recorded& rec, PerStep per_step) {
  auto ctrl = std::make_unique<ecodrive::Controller>();
  ecodrive::controller_init(*ctrl, rec.cfg);
  std::vector<double> us;
  int max_iter = 0;
  std::size_t k = 0;
  ecodrive::ControllerOutput out;
  for (auto _ : state) {
    if (k == rec.inputs.size()) {
      k = 0;
      ecodrive::controller_init(*ctrl, rec.cfg);
    }
    const auto t0 = std::chrono::steady_clock::now();
    ecodrive::controller_step(*ctrl, rec.inputs[k++], out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.accel_command);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    max_iter = std::max({max_iter, out.qp_nocutin.iterations, out.qp_cutin.iterations});
    per_step(*ctrl, out);
  }
  report_times(state, us);
  state.counters["max_iter"] = max_iter;
  state.counters["n"] = ctrl->mpc.layout.n;
  state.counters["m"] = ctrl->mpc.layout.m;
}

// One eco-driving (baseline) step per iteration along the no-cut-in run.
void BM_EcoMpcStep(benchmark::State& state) {
  const Recorded rec = record(ecodrive::sil::no_cutin_scenario(ecodrive::paper_fit(), 0.6),
                              ecodrive::ControllerKind::kEcoBaseline);
  time_steps(state, rec, [](const ecodrive::Controller&, const ecodrive::ControllerOutput&) {});
}
BENCHMARK(BM_EcoMpcStep);

// The QP alone: the problems of the no-cut-in run re-solved warm (arg 1) or cold (arg 0).
void BM_QpAlone(benchmark::State& state) {
  const bool warm = state.range(0) != 0;
  const Recorded rec = record(ecodrive::sil::no_cutin_scenario(ecodrive::paper_fit(), 0.6),
                              ecodrive::ControllerKind::kEcoBaseline);
  auto ctrl = std::make_unique<ecodrive::Controller>();
  ecodrive::controller_init(*ctrl, rec.cfg);
  std::vector<std::unique_ptr<ecodrive::MpcQpData>> qps;  // f and bounds of every step
  ecodrive::ControllerOutput out;
  for (const auto& in : rec.inputs) {
    ecodrive::controller_step(*ctrl, in, out);
    qps.push_back(std::make_unique<ecodrive::MpcQpData>(ctrl->mpc.qp));
  }
  auto ws = std::make_unique<ecodrive::MpcQpWorkspace>(ctrl->mpc.ws);  // the configured setup
  ecodrive::qp::qp_reset_working_set(*ws);
  ecodrive::qp::Settings s;
  s.warm_start = warm;
  std::vector<double> us;
  int max_iter = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == qps.size()) {
      k = 0;
      ecodrive::qp::qp_reset_working_set(*ws);
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = ecodrive::qp::qp_solve(*ws, *qps[k++], s);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.objective);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    max_iter = std::max(max_iter, r.iterations);
  }
  report_times(state, us);
  state.counters["max_iter"] = max_iter;
  state.counters["n"] = qps.front()->n;
  state.counters["m"] = qps.front()->m;
}
BENCHMARK(BM_QpAlone)->Arg(0)->Arg(1)->ArgNames({"warm"});

// The whole proposed-controller step along a cut-in-in-front run (arg: 0 leader, 1 follower).
void BM_CutinAwareStep(benchmark::State& state) {
  const int role = static_cast<int>(state.range(0));
  const Recorded rec = record(ecodrive::sil::paper_cutin_scenario(ecodrive::paper_fit(), 30.0, role, 1),
                              ecodrive::ControllerKind::kCutinAware);
  int max_pairs = 0;
  long steps = 0, second_solves = 0;
  time_steps(state, rec, [&](const ecodrive::Controller& c, const ecodrive::ControllerOutput& out) {
    max_pairs = std::max(max_pairs, c.cutin.game.pair_evaluations + c.cutin.game.leader_pass_evaluations);
    ++steps;
    second_solves += out.cutin_predicted ? 1 : 0;
  });
  state.counters["max_pair_evals"] = max_pairs;
  state.counters["second_solve_share"] = static_cast<double>(second_solves) / static_cast<double>(steps);
}
BENCHMARK(BM_CutinAwareStep)->Arg(0)->Arg(1)->ArgNames({"follower"});

}  // namespace

BENCHMARK_MAIN();
