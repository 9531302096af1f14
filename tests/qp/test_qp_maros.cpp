// Maros-Meszaros dense positive definite subset (18 problems, data/maros-meszaros): the dense QP
// solver at the host capacity must reach the reference objective (1e-6 relative; HS268/S268
// 1e-6 absolute, optimum 0) with primal and dual residuals below 1e-6, on at least 16 of 18
// (aim: all). Also the QPS reader's errors on malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "kkt_residuals.hpp"
#include "qps_reader.hpp"

namespace ecodrive::qps {
namespace {

using BigProblem = qp::Problem<kQpsNMax, kQpsMMax>;
using BigWorkspace = qp::Workspace<kQpsNMax, kQpsMMax>;
BigProblem g_prob;
BigWorkspace g_ws;

const std::string kDir = std::string(ECODRIVE_TEST_DATA_DIR) + "/maros-meszaros/";

std::map<std::string, double> reference() {
  std::map<std::string, double> ref;
  std::ifstream f(kDir + "reference.csv");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string name, n, m, obj;
    std::getline(ss, name, ',');
    std::getline(ss, n, ',');
    std::getline(ss, m, ',');
    std::getline(ss, obj, ',');
    ref[name] = std::stod(obj);
  }
  return ref;
}

TEST(MarosMeszaros, SubsetSolvedToReference) {
  const auto ref = reference();
  ASSERT_EQ(ref.size(), 18u);
  int passed = 0;
  std::string failures;
  for (const auto& [name, ref_obj] : ref) {
    QpsData d;
    QpsError err;
    ASSERT_TRUE(read_qps(kDir + name + ".QPS", d, err)) << name << ":" << err.line << ": " << err.message;
    ASSERT_TRUE(to_problem(d, g_prob)) << name;
    ASSERT_EQ(qp::qp_setup(g_ws, g_prob), qp::Status::kOptimal) << name;
    qp::Settings s;
    s.max_iterations = 20000;
    const qp::Result r = qp::qp_solve(g_ws, g_prob, s);
    const qp::KktResiduals k = qp::kkt_residuals(g_prob, g_ws.x, g_ws.lambda_bounds, g_ws.lambda_rows);
    const double obj = r.objective + d.c0;
    const bool zero_opt = name == "HS268" || name == "S268";
    const double obj_err = zero_opt ? std::fabs(obj - ref_obj) : std::fabs(obj - ref_obj) / std::fabs(ref_obj);
    const bool ok = r.status == qp::Status::kOptimal && obj_err <= 1e-6 && k.primal <= 1e-6 &&
                    k.stationarity <= 1e-6 && k.dual <= 1e-6;
    std::printf("%-9s n=%3d m=%3d %-16s obj=%.12g ref=%.12g err=%.1e it=%d kkt(st %.1e pr %.1e du %.1e co %.1e) %s\n",
                name.c_str(), d.n, d.m, qp::status_name(r.status), obj, ref_obj, obj_err, r.iterations,
                k.stationarity, k.primal, k.dual, k.complementarity, ok ? "ok" : "FAIL");
    if (ok) ++passed;
    else failures += name + " ";
  }
  RecordProperty("passed", passed);
  EXPECT_GE(passed, 16) << "failed: " << failures;
  EXPECT_EQ(passed, 18) << "failed (reported, target is all 18): " << failures;
}

TEST(MarosMeszaros, WarmStartReproducesColdOptimum) {
  // Perturb f of QPCBLEND and solve warm from the previous working set vs. cold.
  QpsData d;
  QpsError err;
  ASSERT_TRUE(read_qps(kDir + "QPCBLEND.QPS", d, err));
  ASSERT_TRUE(to_problem(d, g_prob));
  ASSERT_EQ(qp::qp_setup(g_ws, g_prob), qp::Status::kOptimal);
  qp::Settings s;
  s.max_iterations = 20000;
  ASSERT_EQ(qp::qp_solve(g_ws, g_prob, s).status, qp::Status::kOptimal);
  for (int j = 0; j < g_prob.n; ++j) g_prob.f(j) *= 1.01;
  const qp::Result warm = qp::qp_solve(g_ws, g_prob, s);
  Eigen::Matrix<double, kQpsNMax, 1> xw = g_ws.x;
  qp::qp_reset_working_set(g_ws);
  const qp::Result cold = qp::qp_solve(g_ws, g_prob, s);
  ASSERT_EQ(warm.status, qp::Status::kOptimal);
  ASSERT_EQ(cold.status, qp::Status::kOptimal);
  EXPECT_LT(warm.iterations, cold.iterations);
  for (int j = 0; j < g_prob.n; ++j) EXPECT_NEAR(xw(j), g_ws.x(j), 1e-7);
  EXPECT_NEAR(warm.objective, cold.objective, 1e-9 * std::fabs(cold.objective));
}

/// Parse text; expect failure at line `line` with a message containing `what`.
void expect_error(const std::string& text, int line, const std::string& what) {
  std::istringstream in(text);
  QpsData d;
  QpsError err;
  EXPECT_FALSE(parse_qps(in, d, err)) << text;
  EXPECT_EQ(err.line, line) << err.message;
  EXPECT_NE(err.message.find(what), std::string::npos) << err.message;
}

const char* kGood =
    "NAME          T\n"
    "ROWS\n"
    " N  OBJ\n"
    " L  R1\n"
    " E  R2\n"
    "COLUMNS\n"
    "    X1        OBJ       1.0   R1  1.0\n"
    "    X1        R2        1.0\n"
    "    X2        R1        1.0   R2  -1.0\n"
    "RHS\n"
    "    RHS       OBJ       -3.0\n"
    "    RHS       R1        4.0   R2  0.5\n"
    "RANGES\n"
    "    RNG       R1        2.0\n"
    "BOUNDS\n"
    " UP BND       X1        5.0\n"
    " FR BND       X2\n"
    "QUADOBJ\n"
    "    X1        X1        2.0\n"
    "    X2        X1        0.5\n"
    "    X2        X2        1.0\n"
    "ENDATA\n";

TEST(QpsReader, ReadsAllSections) {
  std::istringstream in(kGood);
  QpsData d;
  QpsError err;
  ASSERT_TRUE(parse_qps(in, d, err)) << err.line << ": " << err.message;
  EXPECT_EQ(d.name, "T");
  ASSERT_EQ(d.n, 2);
  ASSERT_EQ(d.m, 2);
  EXPECT_DOUBLE_EQ(d.c0, 3.0);
  EXPECT_DOUBLE_EQ(d.c[0], 1.0);
  EXPECT_DOUBLE_EQ(d.Q[1], 0.5);
  EXPECT_DOUBLE_EQ(d.Q[2], 0.5);  // mirrored
  EXPECT_DOUBLE_EQ(d.rl[0], 2.0);  // L row with range 2: [4 - 2, 4]
  EXPECT_DOUBLE_EQ(d.ru[0], 4.0);
  EXPECT_DOUBLE_EQ(d.rl[1], 0.5);
  EXPECT_DOUBLE_EQ(d.ru[1], 0.5);
  EXPECT_DOUBLE_EQ(d.A[1 * 2 + 1], -1.0);
  EXPECT_DOUBLE_EQ(d.lb[0], 0.0);
  EXPECT_DOUBLE_EQ(d.ub[0], 5.0);
  EXPECT_TRUE(std::isinf(d.lb[1]) && d.lb[1] < 0);
  EXPECT_TRUE(std::isinf(d.ub[1]));
}

TEST(QpsReader, MalformedFilesGiveNamedErrorsWithLineNumbers) {
  std::string s = kGood;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = s;
    const auto pos = t.find(from);
    EXPECT_NE(pos, std::string::npos);
    return t.replace(pos, from.size(), to);
  };
  expect_error(with("R1  1.0\n", "R9  1.0\n"), 7, "unknown row 'R9'");
  expect_error(with("R2        1.0\n", "R2        1.x0\n"), 8, "bad number");
  expect_error(with(" UP BND       X1", " UP BND       X7"), 16, "unknown column 'X7'");
  expect_error(with(" UP BND", " BV BND"), 16, "integer bound type");
  expect_error(with(" UP BND", " XX BND"), 16, "unknown bound type");
  expect_error(with("QUADOBJ\n", "QUADOBJX\n"), 18, "unknown section");
  expect_error(with(" L  R1\n", " Q  R1\n"), 4, "unknown row type");
  expect_error(with(" E  R2\n", " E  R1\n"), 5, "duplicate row");
  expect_error(with("    X2        X2        1.0\n", "    X2        X2\n"), 21, "QUADOBJ line");
  expect_error(with("ENDATA\n", ""), 22, "missing ENDATA");
  expect_error(with("R2        1.0\n", "R2        inf\n"), 8, "bad number");
  expect_error(with(" UP BND       X1        5.0\n", " UP BND       X1        -5.0\n LO BND       X1        1.0\n"), 0,
               "lower bound > upper bound");
  QpsData d;
  QpsError err;
  EXPECT_FALSE(read_qps(kDir + "NO_SUCH_FILE.QPS", d, err));
  EXPECT_NE(err.message.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace ecodrive::qps
