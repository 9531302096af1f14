#pragma once
// Dense active-set QP solver of ecodrive (API; implementation below this block).
//
//   minimise    1/2 x' H x + f' x
//   subject to  lb <= x <= ub            (simple bounds, +-kInf where absent)
//               bl <= A x <= bu          (general rows; bl == bu is an equality)
//
// Templated on compile-time maximum dimensions NMax (variables) and MMax (general rows) with
// runtime sizes n <= NMax, m <= MMax. No heap: the caller owns Problem and Workspace (static
// storage for large capacities). H and A are factored/transformed once in qp_setup(); every
// qp_solve() then only reads f and the bounds, warm-starting from the last working set.

#include <cstdint>
#include <limits>

#include "ecodrive/eigen.hpp"

namespace ecodrive::qp {

/// Infinite bound marker.
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Outcome of a solve.
enum class Status : std::uint8_t {
  kOptimal = 0,         ///< KKT conditions hold to tolerance
  kIterationLimit = 1,  ///< iteration cap reached; x is the last iterate (dual feasible)
  kInfeasible = 2,      ///< the constraints admit no point (certificate found)
  kNotConvex = 3,       ///< H is not positive definite (setup)
  kInvalidInput = 4,    ///< bad dimensions, NaN, or bl > bu / lb > ub
  kNotSetUp = 5,        ///< qp_solve before a successful qp_setup
};

/// Short name of a status, for logs.
const char* status_name(Status s);

/// Solver settings.
struct Settings {
  int max_iterations = 200;         ///< hard cap on active-set changes per solve
  double primal_tol = 1e-9;         ///< constraint violation accepted as feasible (scaled)
  double dual_tol = 1e-12;          ///< multipliers below this count as zero
  double pivot_tol = 1e-12;         ///< linear-dependence threshold of the factor update
  bool warm_start = true;           ///< start from the previous working set
};

/// Summary of one solve.
struct Result {
  Status status = Status::kNotSetUp;
  int iterations = 0;        ///< working-set changes performed
  int active = 0;            ///< size of the final working set
  double objective = 0.0;    ///< 1/2 x'Hx + f'x at x
};

/// Problem data with compile-time capacity; the caller fills the top-left n x n / m x n parts.
template <int NMax, int MMax>
struct Problem {
  Eigen::Matrix<double, NMax, NMax> H;
  Eigen::Matrix<double, NMax, 1> f;
  Eigen::Matrix<double, MMax, NMax> A;
  Eigen::Matrix<double, MMax, 1> bl;
  Eigen::Matrix<double, MMax, 1> bu;
  Eigen::Matrix<double, NMax, 1> lb;
  Eigen::Matrix<double, NMax, 1> ub;
  int n = 0;
  int m = 0;
};

template <int NMax, int MMax>
struct Workspace;  // solver state: factorisations, working set, primal and dual solution

/// Factor H and transform A (call when H, A, n or m change). Clears the working set.
template <int NMax, int MMax>
Status qp_setup(Workspace<NMax, MMax>& ws, const Problem<NMax, MMax>& prob);

/// Solve for the current f and bounds; solution in ws.x, multipliers in ws.lambda_bounds /
/// ws.lambda_rows (positive: upper side active, negative: lower side active).
template <int NMax, int MMax>
Result qp_solve(Workspace<NMax, MMax>& ws, const Problem<NMax, MMax>& prob, const Settings& s);

/// Forget the working set so that the next qp_solve starts cold.
template <int NMax, int MMax>
void qp_reset_working_set(Workspace<NMax, MMax>& ws);

}  // namespace ecodrive::qp
