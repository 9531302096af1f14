// The paper's tables computed by our closed loop.
#include "ecodrive_sil/paper_tables.hpp"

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

}  // namespace ecodrive::sil
