// qp_solve: solve a QPS file (Maros-Meszaros format) with ecodrive's dense dual active-set QP
// solver at the host capacity kQpsNMax x kQpsMMax and print status, objective (incl. c0),
// iterations, setup/solve time, KKT residuals and x.
//   qp_solve FILE.QPS [--csv|--json] [--max-iter K]
// Exit status: 0 optimal, 1 solver status other than optimal, 2 usage or file error.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "kkt_residuals.hpp"
#include "qps_reader.hpp"

namespace {

using BigProblem = ecodrive::qp::Problem<ecodrive::qps::kQpsNMax, ecodrive::qps::kQpsMMax>;
using BigWorkspace = ecodrive::qp::Workspace<ecodrive::qps::kQpsNMax, ecodrive::qps::kQpsMMax>;
BigProblem g_prob;  // megabytes: static storage
BigWorkspace g_ws;

int usage() {
  std::fprintf(stderr, "usage: qp_solve FILE.QPS [--csv|--json] [--max-iter K]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  std::string format = "text";
  int max_iter = 100000;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--csv") format = "csv";
    else if (arg == "--json") format = "json";
    else if (arg == "--max-iter") {
      if (a + 1 >= argc) return usage();
      char* end = nullptr;
      const long k = std::strtol(argv[++a], &end, 10);
      if (end == nullptr || *end != '\0' || k < 0 || k > 100000000) {
        std::fprintf(stderr, "qp_solve: --max-iter needs a non-negative integer\n");
        return 2;
      }
      max_iter = static_cast<int>(k);
    } else if (!arg.empty() && arg[0] == '-') return usage();
    else if (file.empty()) file = arg;
    else return usage();
  }
  if (file.empty()) return usage();
  ecodrive::qps::QpsData d;
  ecodrive::qps::QpsError err;
  if (!ecodrive::qps::read_qps(file, d, err)) {
    if (err.line > 0) std::fprintf(stderr, "%s:%d: error: %s\n", file.c_str(), err.line, err.message.c_str());
    else std::fprintf(stderr, "%s: error: %s\n", file.c_str(), err.message.c_str());
    return 2;
  }
  if (!ecodrive::qps::to_problem(d, g_prob)) {
    std::fprintf(stderr, "%s: error: problem too large (n=%d, m=%d; capacity %d x %d)\n", file.c_str(), d.n,
                 d.m, ecodrive::qps::kQpsNMax, ecodrive::qps::kQpsMMax);
    return 2;
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const ecodrive::qp::Status st = ecodrive::qp::qp_setup(g_ws, g_prob);
  const auto t1 = clock::now();
  ecodrive::qp::Result r;
  r.status = st;
  if (st == ecodrive::qp::Status::kOptimal) {
    ecodrive::qp::Settings s;
    s.max_iterations = max_iter;
    r = ecodrive::qp::qp_solve(g_ws, g_prob, s);
  }
  const auto t2 = clock::now();
  const double setup_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  const double solve_us = std::chrono::duration<double, std::micro>(t2 - t1).count();
  const bool have_x = st == ecodrive::qp::Status::kOptimal;
  ecodrive::qp::KktResiduals k;
  if (have_x) k = ecodrive::qp::kkt_residuals(g_prob, g_ws.x, g_ws.lambda_bounds, g_ws.lambda_rows);
  const double obj = r.objective + d.c0;
  const char* sname = ecodrive::qp::status_name(r.status);
  if (format == "csv") {
    std::printf("name,n,m,status,objective,iterations,active,setup_us,solve_us,stationarity,primal,dual,complementarity\n");
    std::printf("%s,%d,%d,%s,%.17g,%d,%d,%.1f,%.1f,%.3g,%.3g,%.3g,%.3g\n", d.name.c_str(), d.n, d.m, sname, obj,
                r.iterations, r.active, setup_us, solve_us, k.stationarity, k.primal, k.dual, k.complementarity);
    std::printf("\nindex,column,x\n");
    for (int j = 0; have_x && j < d.n; ++j)
      std::printf("%d,%s,%.17g\n", j, d.col_names[static_cast<std::size_t>(j)].c_str(), g_ws.x(j));
  } else if (format == "json") {
    std::printf("{\"name\": \"%s\", \"n\": %d, \"m\": %d, \"status\": \"%s\", \"objective\": %.17g, "
                "\"iterations\": %d, \"active\": %d, \"setup_us\": %.1f, \"solve_us\": %.1f, "
                "\"kkt\": {\"stationarity\": %.3g, \"primal\": %.3g, \"dual\": %.3g, \"complementarity\": %.3g}, \"x\": [",
                d.name.c_str(), d.n, d.m, sname, obj, r.iterations, r.active, setup_us, solve_us, k.stationarity,
                k.primal, k.dual, k.complementarity);
    for (int j = 0; have_x && j < d.n; ++j) std::printf("%s%.17g", j == 0 ? "" : ", ", g_ws.x(j));
    std::printf("]}\n");
  } else {
    std::printf("problem     %s (n = %d, m = %d)\n", d.name.c_str(), d.n, d.m);
    std::printf("status      %s\n", sname);
    std::printf("objective   %.17g\n", obj);
    std::printf("iterations  %d (active %d)\n", r.iterations, r.active);
    std::printf("setup       %.1f us\nsolve       %.1f us\n", setup_us, solve_us);
    std::printf("kkt         stationarity %.3g, primal %.3g, dual %.3g, complementarity %.3g\n", k.stationarity,
                k.primal, k.dual, k.complementarity);
    for (int j = 0; have_x && j < d.n; ++j)
      std::printf("x[%d] %s = %.17g\n", j, d.col_names[static_cast<std::size_t>(j)].c_str(), g_ws.x(j));
  }
  return r.status == ecodrive::qp::Status::kOptimal ? 0 : 1;
}
