// One leader-follower game solve (all four strategies) on the scenario's scenes: time per solve
// (median and worst over repetitions) and the pair evaluations actually performed.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "ecodrive/game/game.hpp"
#include "ecodrive_sil/traffic.hpp"

namespace {

using namespace ecodrive;

game::GameWorkspace& workspace() {
  static game::GameWorkspace ws;
  return ws;
}

game::GameScene scene_of(int which) {
  const Geometry g{};
  const GameParams p{};
  sil::CutinScenarioConfig c{};
  c.cutin_s0 = (which == 1) ? 0.0 : 30.0;
  game::GameScene s = sil::cutin_scenario(g, p, c);
  if (which == 2) { s.cutin.l = 3.0; }  // between lanes (re-solve at t = 0.5 s)
  if (which == 3) {                     // worst case: ego alongside in the cut-in's lane
    s.ego.l = s.cutin.l;
    s.ego.s = s.cutin.s;
    s.ego.v = s.cutin.v;
  }
  return s;
}

void BM_GameSolve(benchmark::State& st) {
  GameParams p{};
  p.collision_substeps = static_cast<int>(st.range(1));
  const Geometry g{};
  const game::GameScene s = scene_of(static_cast<int>(st.range(0)));
  game::GameSolution sol{};
  for (auto _ : st) {
    game::solve_game(p, g, s, workspace(), sol);
    benchmark::DoNotOptimize(sol);
  }
  st.counters["pair_evals"] = sol.pair_evaluations;
  st.counters["pairs_total"] = sol.pairs_total;
}

double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

// scene 0: in front t = 0, 1: from behind t = 0, 2: between lanes, 3: worst case (all pairs);
// sub: GameParams::collision_substeps (1 = the paper, 10 = r1 on the 0.1 s grid).
BENCHMARK(BM_GameSolve)
    ->ArgNames({"scene", "sub"})
    ->ArgsProduct({{0, 1, 2, 3}, {1, 10}})
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("max", max_of);

BENCHMARK_MAIN();
