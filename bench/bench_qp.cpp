// Google Benchmark of the dense dual active-set QP solver alone (setup excluded: H and A are
// factored once, as in the MPC).
//  * MPC-shaped QPs at the firmware capacity <51, 200>: n = 50, m = 200, one fixed PD H and A,
//    f and limits varying per instance with a few active constraints (planted optimum), cold
//    and warm (warm: a drifting sequence, each solve starts from the previous working set).
//  * A vertex case (n active) for the cost per iteration, which bounds the time at the cap.
//  * A few Maros-Meszaros problems at the host capacity 500 x 400 (cold).
// Counters: median_us / worst_us = median over instances / worst per-instance median of
// `kReps` timed repetitions; it_med / it_max = iterations.
//   bench_qp [--benchmark_filter=...]
#define EIGEN_STACK_ALLOCATION_LIMIT 0  // the 500 x 400 host instance is static, not on a stack
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../tools/qp_solve/qps_reader.hpp"
#include "ecodrive/qp/dense_qp.hpp"

namespace {

using ecodrive::qp::kInf;
using MpcProblem = ecodrive::qp::Problem<51, 200>;
using MpcWorkspace = ecodrive::qp::Workspace<51, 200>;

constexpr int kN = 50;
constexpr int kM = 200;
constexpr int kInstances = 200;
constexpr int kReps = 15;

MpcProblem g_mpc;
MpcWorkspace g_mpc_ws;

/// f and limits of one instance (H and A are shared).
struct Instance {
  Eigen::Matrix<double, 51, 1> f, lb, ub;
  Eigen::Matrix<double, 200, 1> bl, bu;
};
std::vector<Instance> g_cold;
std::vector<Instance> g_warm;
std::vector<Instance> g_vertex;

/// Fixed H (condensed-MPC-like: integrator chain cost, PD) and A (cumulative-sum rows like
/// speed/position limits plus random rows).
void make_fixed(std::mt19937& g) {
  std::normal_distribution<double> nd;
  g_mpc.n = kN;
  g_mpc.m = kM;
  g_mpc.H.setZero();
  g_mpc.A.setZero();
  // H = qa I + qg * T'T with T lower-triangular ones (speed from accelerations), scaled.
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const int k = std::max(i, j);
      g_mpc.H(i, j) = 0.01 * (kN - k) + (i == j ? 1.0 : 0.0);
    }
  for (int i = 0; i < kM; ++i) {
    const int k = i % kN;
    for (int j = 0; j <= k; ++j) g_mpc.A(i, j) = (i < kN) ? 0.1 : (i < 2 * kN ? 0.1 * (k - j + 0.5) * 0.1 : 0.0);
    if (i >= 2 * kN) {
      for (int j = 0; j < kN; ++j) g_mpc.A(i, j) = 0.1 * nd(g);
      g_mpc.A(i, k) += 1.0;
    }
  }
}

/// Instance with planted optimum x (active: ids with side), f = -Hx - A'lr - lb.
Instance plant(const Eigen::Matrix<double, 51, 1>& x, const std::vector<std::pair<int, int>>& active, std::mt19937& g) {
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  Instance in;
  Eigen::Matrix<double, 51, 1> lam_b = Eigen::Matrix<double, 51, 1>::Zero();
  Eigen::Matrix<double, 200, 1> lam_r = Eigen::Matrix<double, 200, 1>::Zero();
  for (int j = 0; j < kN; ++j) {
    in.lb(j) = x(j) - 1.0 - ud(g);
    in.ub(j) = x(j) + 1.0 + ud(g);
  }
  for (int i = 0; i < kM; ++i) {
    double ax = 0.0;
    for (int j = 0; j < kN; ++j) ax += g_mpc.A(i, j) * x(j);
    in.bl(i) = (i % 3 == 0) ? ax - 0.5 - ud(g) : -kInf;
    in.bu(i) = ax + 0.5 + ud(g);
  }
  for (const auto& [id, side] : active) {
    const double mag = 0.5 + ud(g);
    if (id < kN) {
      if (side > 0) { in.ub(id) = x(id); lam_b(id) = mag; } else { in.lb(id) = x(id); lam_b(id) = -mag; }
    } else {
      const int i = id - kN;
      double ax = 0.0;
      for (int j = 0; j < kN; ++j) ax += g_mpc.A(i, j) * x(j);
      if (side > 0) { in.bu(i) = ax; lam_r(i) = mag; } else { in.bl(i) = ax; lam_r(i) = -mag; }
    }
  }
  for (int j = 0; j < kN; ++j) {
    double s = 0.0;
    for (int k = 0; k < kN; ++k) s += g_mpc.H(j, k) * x(k);
    for (int i = 0; i < kM; ++i) s += g_mpc.A(i, j) * lam_r(i);
    in.f(j) = -s - lam_b(j);
  }
  return in;
}

void load(const Instance& in) {
  g_mpc.f = in.f;
  g_mpc.lb = in.lb;
  g_mpc.ub = in.ub;
  g_mpc.bl = in.bl;
  g_mpc.bu = in.bu;
}

void make_instances() {
  if (!g_cold.empty()) return;
  std::mt19937 g(2026);
  std::uniform_int_distribution<int> did(0, kN + kM - 1);
  std::normal_distribution<double> nd;
  make_fixed(g);
  if (ecodrive::qp::qp_setup(g_mpc_ws, g_mpc) != ecodrive::qp::Status::kOptimal) std::abort();
  auto random_active = [&](int count) {
    std::vector<std::pair<int, int>> a;
    while (static_cast<int>(a.size()) < count) {
      const int id = did(g);
      bool dup = false;
      for (const auto& p : a) dup = dup || p.first == id;
      if (!dup) a.push_back({id, (g() % 2 == 0) ? 1 : -1});
    }
    return a;
  };
  for (int t = 0; t < kInstances; ++t) {
    Eigen::Matrix<double, 51, 1> x;
    for (int j = 0; j < kN; ++j) x(j) = nd(g);
    g_cold.push_back(plant(x, random_active(t % 6), g));  // 0..5 active
    g_vertex.push_back(plant(x, random_active(kN), g));   // a vertex: n active
  }
  // Warm sequence: x drifts, the active set changes every 10 steps.
  Eigen::Matrix<double, 51, 1> x;
  for (int j = 0; j < kN; ++j) x(j) = nd(g);
  std::vector<std::pair<int, int>> act = random_active(3);
  for (int t = 0; t < kInstances; ++t) {
    for (int j = 0; j < kN; ++j) x(j) += 0.02 * nd(g);
    if (t % 10 == 0) act = random_active(1 + t % 5);
    g_warm.push_back(plant(x, act, g));
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Per-instance medians of kReps timed solves; `warm`: keep the working set of the previous
/// instance of the sequence (re-established before each repetition).
void per_instance(benchmark::State& state, const std::vector<Instance>& set, bool warm) {
  using clock = std::chrono::steady_clock;
  ecodrive::qp::Settings s;
  s.warm_start = warm;
  std::vector<double> med;
  std::vector<double> its;
  int failures = 0;
  for (std::size_t t = 0; t < set.size(); ++t) {
    std::vector<double> times;
    int it = 0;
    for (int r = 0; r < kReps; ++r) {
      if (warm) {  // previous instance's working set
        ecodrive::qp::qp_reset_working_set(g_mpc_ws);
        if (t > 0) {
          load(set[t - 1]);
          ecodrive::qp::Settings s0;
          s0.warm_start = false;
          ecodrive::qp::qp_solve(g_mpc_ws, g_mpc, s0);
        }
      }
      load(set[t]);
      const auto t0 = clock::now();
      const ecodrive::qp::Result res = ecodrive::qp::qp_solve(g_mpc_ws, g_mpc, s);
      const auto t1 = clock::now();
      benchmark::DoNotOptimize(g_mpc_ws.x.data());
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      it = res.iterations;
      if (r == 0 && res.status != ecodrive::qp::Status::kOptimal) ++failures;
    }
    med.push_back(median(times));
    its.push_back(it);
  }
  state.counters["median_us"] = median(med);
  state.counters["worst_us"] = *std::max_element(med.begin(), med.end());
  state.counters["it_med"] = median(its);
  state.counters["it_max"] = *std::max_element(its.begin(), its.end());
  state.counters["failures"] = failures;
  double us_per_it = 0.0;
  for (std::size_t t = 0; t < med.size(); ++t) us_per_it = std::max(us_per_it, med[t] / std::max(1.0, its[t]));
  state.counters["max_us_per_it"] = us_per_it;
}

void BM_MpcCold(benchmark::State& state) {
  make_instances();
  per_instance(state, g_cold, false);
  ecodrive::qp::Settings s;
  s.warm_start = false;
  std::size_t t = 0;
  for (auto _ : state) {
    load(g_cold[t]);
    benchmark::DoNotOptimize(ecodrive::qp::qp_solve(g_mpc_ws, g_mpc, s));
    t = (t + 1) % g_cold.size();
  }
}
BENCHMARK(BM_MpcCold)->Unit(benchmark::kMicrosecond);

void BM_MpcWarm(benchmark::State& state) {
  make_instances();
  per_instance(state, g_warm, true);
  ecodrive::qp::Settings s;
  std::size_t t = 0;
  for (auto _ : state) {  // the sequence in order, each warm from its predecessor
    load(g_warm[t]);
    benchmark::DoNotOptimize(ecodrive::qp::qp_solve(g_mpc_ws, g_mpc, s));
    t = (t + 1) % g_warm.size();
  }
}
BENCHMARK(BM_MpcWarm)->Unit(benchmark::kMicrosecond);

void BM_MpcVertexCold(benchmark::State& state) {
  make_instances();
  per_instance(state, g_vertex, false);
  ecodrive::qp::Settings s;
  s.warm_start = false;
  std::size_t t = 0;
  for (auto _ : state) {
    load(g_vertex[t]);
    benchmark::DoNotOptimize(ecodrive::qp::qp_solve(g_mpc_ws, g_mpc, s));
    t = (t + 1) % g_vertex.size();
  }
}
BENCHMARK(BM_MpcVertexCold)->Unit(benchmark::kMicrosecond);

void BM_MpcSetup(benchmark::State& state) {
  make_instances();
  for (auto _ : state) benchmark::DoNotOptimize(ecodrive::qp::qp_setup(g_mpc_ws, g_mpc));
}
BENCHMARK(BM_MpcSetup)->Unit(benchmark::kMicrosecond);

ecodrive::qp::Problem<ecodrive::qps::kQpsNMax, ecodrive::qps::kQpsMMax> g_big;
ecodrive::qp::Workspace<ecodrive::qps::kQpsNMax, ecodrive::qps::kQpsMMax> g_big_ws;

void BM_MarosMeszaros(benchmark::State& state, const char* name) {
  std::string dir = __FILE__;
  dir = dir.substr(0, dir.find_last_of('/')) + "/../data/maros-meszaros/";
  ecodrive::qps::QpsData d;
  ecodrive::qps::QpsError err;
  if (!ecodrive::qps::read_qps(dir + name + ".QPS", d, err) || !ecodrive::qps::to_problem(d, g_big) ||
      ecodrive::qp::qp_setup(g_big_ws, g_big) != ecodrive::qp::Status::kOptimal) {
    state.SkipWithError("cannot load problem");
    return;
  }
  ecodrive::qp::Settings s;
  s.max_iterations = 20000;
  s.warm_start = false;
  ecodrive::qp::Result r;
  for (auto _ : state) {
    r = ecodrive::qp::qp_solve(g_big_ws, g_big, s);
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = r.iterations;
  state.counters["optimal"] = r.status == ecodrive::qp::Status::kOptimal ? 1 : 0;
}
BENCHMARK_CAPTURE(BM_MarosMeszaros, HS118, "HS118")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MarosMeszaros, DUALC1, "DUALC1")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MarosMeszaros, DUAL1, "DUAL1")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MarosMeszaros, QPCBLEND, "QPCBLEND")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MarosMeszaros, QPCBOEI2, "QPCBOEI2")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
