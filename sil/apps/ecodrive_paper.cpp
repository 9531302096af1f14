// Main job: the paper's closed-loop scenarios, in-process and deterministic. Prints our energy
// tables beside the paper's and writes one CSV time series per run (plots: tools/plot_runs.py).
//
//   ecodrive_paper [--out DIR] [--preset paper_fit|paper_literal]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ecodrive_sil/paper_tables.hpp"

namespace {

std::string slug(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    if ((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9')) {
      out += ch;
    } else if (ch >= 'A' && ch <= 'Z') {
      out += static_cast<char>(ch - 'A' + 'a');
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && out.back() == '_') { out.pop_back(); }
  return out;
}

int usage() {
  std::fprintf(stderr, "usage: ecodrive_paper [--out DIR] [--preset paper_fit|paper_literal]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir = "out";
  std::string preset = "paper_fit";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--preset") == 0 && i + 1 < argc) {
      preset = argv[++i];
    } else {
      return usage();
    }
  }
  ecodrive::ModelParams params;
  if (preset == "paper_fit") {
    params = ecodrive::paper_fit();
  } else if (preset == "paper_literal") {
    params = ecodrive::paper_literal();
  } else {
    std::fprintf(stderr, "ecodrive_paper: unknown preset '%s'\n", preset.c_str());
    return usage();
  }

  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::path(out_dir) / "no_cutin";
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "ecodrive_paper: cannot create %s: %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }

  std::vector<ecodrive::sil::TableEntry> table;
  std::string error;
  if (!ecodrive::sil::no_cutin_table(params, table, error)) {
    std::fprintf(stderr, "ecodrive_paper: %s\n", error.c_str());
    return 1;
  }

  std::printf("Energy consumption without cut-in vehicle [J/kg] (table tab:energy_results_no_cut_in), preset %s\n",
              preset.c_str());
  std::printf("%-12s %-30s %9s %9s %8s %10s %9s\n", "controller", "case", "paper", "ours", "diff", "min h [m]",
              "QP iters");
  FILE* summary = std::fopen((dir / "table.csv").c_str(), "w");
  if (summary != nullptr) { std::fprintf(summary, "controller,case,paper,ours,rel_diff,min_headway,csv\n"); }
  for (const auto& e : table) {
    const double rel = (e.run.energy - e.paper) / e.paper;
    const std::string csv = slug(e.controller + "_" + e.case_name) + ".csv";
    std::printf("%-12s %-30s %9.2f %9.2f %+7.2f%% %10.2f %9d\n", e.controller.c_str(), e.case_name.c_str(), e.paper,
                e.run.energy, 100.0 * rel, e.run.min_headway, e.run.max_qp_iterations);
    if (!ecodrive::sil::write_csv(e.run, (dir / csv).string())) {
      std::fprintf(stderr, "ecodrive_paper: cannot write %s\n", (dir / csv).c_str());
      return 1;
    }
    if (summary != nullptr) {
      std::fprintf(summary, "\"%s\",\"%s\",%.4f,%.4f,%.6f,%.4f,%s\n", e.controller.c_str(), e.case_name.c_str(), e.paper,
                   e.run.energy, rel, e.run.min_headway, csv.c_str());
    }
    if (e.run.overlap_samples > 0 || e.run.qp_failures > 0) {
      std::printf("  WARNING: %d overlapping samples, %d QP failures\n", e.run.overlap_samples, e.run.qp_failures);
    }
  }
  if (summary != nullptr) { std::fclose(summary); }
  std::printf("CSV time series in %s\n", dir.c_str());
  return 0;
}
