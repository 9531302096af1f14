#pragma once
// Soft constraints for the dense QP: one slack variable shared by a range of rows, as used for
// the MPC's safety rows (eqn safety_ineq) so that a prediction error never makes the QP
// infeasible. Exact penalty: see docs/qp_solver.md ("Soft constraints").

#include <cmath>

#include "ecodrive/qp/dense_qp.hpp"

namespace ecodrive::qp {

/// Outcome of soften_rows: kOptimal when the slack was added (index in `slack`), else
/// kInvalidInput (no room for a variable, bad row range, bad weights, two-sided row).
struct SoftenResult {
  Status status = Status::kInvalidInput;
  int slack = -1;  ///< index of the added slack variable eps (the old n)
};

/// Soften rows first_row..last_row (inclusive, one-sided each) with one shared slack eps >= 0:
/// a lower side becomes a'x + eps >= bl, an upper side a'x - eps <= bu; the cost gains
/// linear_weight * eps + quadratic_weight * eps^2 (H(eps, eps) = 2 * quadratic_weight).
/// Exact penalty: if linear_weight exceeds the sum of |multipliers| of the softened rows of the
/// hard problem, a feasible hard problem gives eps = 0 and the hard optimum. Call before
/// qp_setup (it changes n, H and A). Rows with no finite side get a zero coefficient.
template <int NMax, int MMax>
SoftenResult soften_rows(Problem<NMax, MMax>& prob, int first_row, int last_row,
                         double linear_weight, double quadratic_weight) {
  SoftenResult out;
  const int n = prob.n;
  const int m = prob.m;
  if (n < 0 || n >= NMax || m > MMax || first_row < 0 || last_row < first_row || last_row >= m ||
      !std::isfinite(linear_weight) || linear_weight < 0.0 || !std::isfinite(quadratic_weight) ||
      !(quadratic_weight > 0.0)) {
    return out;
  }
  for (int r = first_row; r <= last_row; ++r) {
    const bool has_lo = prob.bl(r) > -kInf;
    const bool has_up = prob.bu(r) < kInf;
    if (has_lo && has_up) {
      return out;  // one slack column cannot relax both sides of a row
    }
  }
  const int e = n;
  prob.H.row(e).head(n + 1).setZero();
  prob.H.col(e).head(n + 1).setZero();
  prob.H(e, e) = 2.0 * quadratic_weight;
  prob.f(e) = linear_weight;
  prob.lb(e) = 0.0;
  prob.ub(e) = kInf;
  prob.A.col(e).head(m).setZero();
  for (int r = first_row; r <= last_row; ++r) {
    if (prob.bl(r) > -kInf) {
      prob.A(r, e) = 1.0;
    } else if (prob.bu(r) < kInf) {
      prob.A(r, e) = -1.0;
    }
  }
  prob.n = n + 1;
  out.status = Status::kOptimal;
  out.slack = e;
  return out;
}

}  // namespace ecodrive::qp
