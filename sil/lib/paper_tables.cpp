// The paper's tables computed by our closed loop.
#include "ecodrive_sil/paper_tables.hpp"

#include <cmath>

namespace ecodrive::sil {

bool no_cutin_table(const ModelParams& params, std::vector<TableEntry>& out, std::string& error) {
  struct Case {
    const char* name;
    double plant_delay_s;
    bool mpc_considers_delay;
    double paper_ovm;
    double paper_eco;
  };
  // Paper values of table tab:energy_results_no_cut_in, for the side-by-side print only.
  const Case cases[] = {
      {"no delay (iota = 0)", 0.0, true, 86.98, 80.79},
      {"delay 0.6 s", 0.6, true, 93.72, 82.17},
      {"delay 0.6 s, not considered", 0.6, false, 93.72, 82.46},
  };
  out.clear();
  for (const ControllerKind kind : {ControllerKind::kOvm, ControllerKind::kEcoBaseline}) {
    for (const Case& c : cases) {
      TableEntry e;
      e.controller = (kind == ControllerKind::kOvm) ? "OVM" : "Eco-driving";
      e.case_name = c.name;
      e.paper = (kind == ControllerKind::kOvm) ? c.paper_ovm : c.paper_eco;
      const Scenario sc = no_cutin_scenario(params, c.plant_delay_s);
      ControllerConfig cfg;
      cfg.params = sc.params;
      cfg.kind = kind;
      cfg.mpc_delay_steps = c.mpc_considers_delay
                                ? static_cast<int>(delay_steps(c.plant_delay_s, sc.dt_s))
                                : 0;
      if (!run_closed_loop(sc, cfg, e.run, error)) { return false; }
      e.run.label = e.controller + ", " + c.name;
      out.push_back(std::move(e));
    }
  }
  return true;
}

const char* controller_label(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kOvm: return "OVM";
    case ControllerKind::kEcoBaseline: return "Eco-driving";
    case ControllerKind::kCutinAware: return "Proposed";
  }
  return "?";
}

namespace {

// Runs of every controller and role on one cut-in geometry; paper values for the front case.
bool cutin_runs(const ModelParams& params, double s0, int seeds, bool with_paper, std::vector<CutinTableEntry>& out,
                std::string& error) {
  // Paper values of table tab:energy_results_with_cut_in (mean, std) per controller and role.
  const double paper[3][2][2] = {{{189.06, 21.68}, {118.34, 2.79}},
                                 {{66.73, 1.32}, {41.79, 0.53}},
                                 {{59.70, 0.78}, {28.32, 0.65}}};
  out.clear();
  for (int ci = 0; ci < 3; ++ci) {
    for (int role = 0; role < 2; ++role) {
      CutinTableEntry e;
      e.controller = controller_label(kTableControllers[ci]);
      e.role = role;
      if (with_paper) {
        e.paper_mean = paper[ci][role][0];
        e.paper_std = paper[ci][role][1];
      }
      double sum = 0.0;
      for (int seed = 1; seed <= seeds; ++seed) {
        const Scenario sc = paper_cutin_scenario(params, s0, role, static_cast<std::uint64_t>(seed));
        ControllerConfig cfg;
        cfg.params = sc.params;
        cfg.kind = kTableControllers[ci];
        cfg.mpc_delay_steps = static_cast<int>(delay_steps(sc.params.powertrain.delay_s, sc.dt_s));
        RunResult run;
        if (!run_closed_loop(sc, cfg, run, error)) { return false; }
        run.label = e.controller + (role == 0 ? ", leader" : ", follower") + ", seed " + std::to_string(seed);
        sum += run.energy;
        if (run.min_headway < e.min_headway) { e.min_headway = run.min_headway; }
        if (run.overlap_samples > 0) { ++e.overlap_runs; }
        e.runs.push_back(std::move(run));
      }
      e.mean = sum / seeds;
      double var = 0.0;
      for (const RunResult& r : e.runs) { var += (r.energy - e.mean) * (r.energy - e.mean); }
      e.stddev = (seeds > 1) ? std::sqrt(var / (seeds - 1)) : 0.0;
      out.push_back(std::move(e));
    }
  }
  return true;
}

}  // namespace

bool cutin_table(const ModelParams& params, int seeds, std::vector<CutinTableEntry>& out, std::string& error) {
  if (seeds < 1) {
    error = "cutin_table: need at least one seed";
    return false;
  }
  return cutin_runs(params, 30.0, seeds, true, out, error);
}

bool cutin_behind_runs(const ModelParams& params, std::vector<CutinTableEntry>& out, std::string& error) {
  return cutin_runs(params, 0.0, 1, false, out, error);
}

}  // namespace ecodrive::sil
