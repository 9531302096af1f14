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

/// One cell of the cut-in table: mean / std over the seeded runs of one controller and role.
struct CutinTableEntry {
  std::string controller;     ///< "OVM", "Eco-driving", "Proposed"
  int role = 0;               ///< 0 leader, 1 follower
  double paper_mean = 0.0;    ///< paper's mean [J/kg] (comparison only)
  double paper_std = 0.0;     ///< paper's std
  double mean = 0.0;          ///< ours
  double stddev = 0.0;        ///< ours (sample std, n - 1)
  double min_headway = 1e9;   ///< smallest headway over all runs [m]
  int overlap_runs = 0;       ///< runs with any box overlap
  std::vector<RunResult> runs;  ///< the runs, seeds 1..n
};

/// The three controllers of the cut-in tables, in the paper's row order.
inline constexpr ControllerKind kTableControllers[3] = {ControllerKind::kOvm, ControllerKind::kEcoBaseline,
                                                        ControllerKind::kCutinAware};

/// Row name of a controller in the paper's tables.
const char* controller_label(ControllerKind kind);

/// Table tab:energy_results_with_cut_in: cut-in in front (s1(0) = 30 m), iota = 0.6 s considered,
/// `seeds` runs (seeds 1..n) per controller and role.
bool cutin_table(const ModelParams& params, int seeds, std::vector<CutinTableEntry>& out, std::string& error);

/// The cut-in-from-behind runs (s1(0) = 0): one run per controller and role with seed 1.
bool cutin_behind_runs(const ModelParams& params, std::vector<CutinTableEntry>& out, std::string& error);

}  // namespace ecodrive::sil
