#pragma once
// The paper's result tables as runs of our controllers: each entry pairs the paper's printed
// value (for comparison only) with the value our closed loop computes.

#include <string>
#include <vector>

#include "ecodrive_sil/scenario.hpp"

namespace ecodrive::sil {

/// One cell of a table: which controller and case, the paper's figure, ours, and the run.
struct TableEntry {
  std::string controller;  ///< "OVM", "Eco-driving", ...
  std::string case_name;   ///< column of the paper's table
  double paper = 0.0;      ///< value printed in the paper [J/kg]
  RunResult run;           ///< our closed-loop run (run.energy is our value)
};

/// Table tab:energy_results_no_cut_in: OVM and eco-MPC for iota = 0, 0.6 considered, 0.6 not
/// considered. Returns false with `error` set if a run could not be configured.
bool no_cutin_table(const ModelParams& params, std::vector<TableEntry>& out, std::string& error);

}  // namespace ecodrive::sil
