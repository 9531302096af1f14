// Table tab:energy_results_no_cut_in reproduced by the closed loop: each value within 3 % of
// the paper's, and every ordering the paper states.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "ecodrive_sil/paper_tables.hpp"

namespace {

using ecodrive::sil::TableEntry;

class NoCutinTable : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string error;
    ASSERT_TRUE(ecodrive::sil::no_cutin_table(ecodrive::paper_fit(), table_, error)) << error;
    for (const TableEntry& e : table_) { energy_[e.controller + "|" + e.case_name] = e.run.energy; }
  }
  static double energy(const std::string& controller, const std::string& case_name) {
    const auto it = energy_.find(controller + "|" + case_name);
    EXPECT_NE(it, energy_.end()) << controller << " " << case_name;
    return it == energy_.end() ? NAN : it->second;
  }
  static std::vector<TableEntry> table_;
  static std::map<std::string, double> energy_;
};
std::vector<TableEntry> NoCutinTable::table_;
std::map<std::string, double> NoCutinTable::energy_;

const char* kNoDelay = "no delay (iota = 0)";
const char* kDelay = "delay 0.6 s";
const char* kNotConsidered = "delay 0.6 s, not considered";

TEST_F(NoCutinTable, EveryValueWithinThreePercentOfThePaper) {
  ASSERT_EQ(table_.size(), 6U);
  for (const TableEntry& e : table_) {
    EXPECT_NEAR(e.run.energy, e.paper, 0.03 * e.paper) << e.controller << ", " << e.case_name;
  }
}

TEST_F(NoCutinTable, EcoDrivingBeatsOvmInEveryCase) {
  for (const char* c : {kNoDelay, kDelay, kNotConsidered}) {
    EXPECT_LT(energy("Eco-driving", c), energy("OVM", c)) << c;
  }
}

TEST_F(NoCutinTable, DelayIncreasesEnergyForBothControllers) {
  EXPECT_GT(energy("OVM", kDelay), energy("OVM", kNoDelay));
  EXPECT_GT(energy("Eco-driving", kDelay), energy("Eco-driving", kNoDelay));
}

TEST_F(NoCutinTable, OvmIgnoresWhetherDelayIsConsidered) {
  EXPECT_DOUBLE_EQ(energy("OVM", kDelay), energy("OVM", kNotConsidered));
}

TEST_F(NoCutinTable, IgnoringTheDelayCostsTheMpcEnergy) {
  EXPECT_GT(energy("Eco-driving", kNotConsidered), energy("Eco-driving", kDelay));
}

TEST_F(NoCutinTable, RunsAreSafeAndEveryQpIsSolved) {
  for (const TableEntry& e : table_) {
    EXPECT_EQ(e.run.overlap_samples, 0) << e.run.label;
    EXPECT_EQ(e.run.qp_failures, 0) << e.run.label;
    EXPECT_GT(e.run.min_headway, 0.0) << e.run.label;
  }
}

}  // namespace
