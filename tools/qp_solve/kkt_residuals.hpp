#pragma once
// Host-side KKT residuals of a QP solution (independent of the solver's internals): used by the
// qp_solve tool and by tests/qp to certify results. Relative measures, see each field.

#include <algorithm>
#include <cmath>

#include "ecodrive/qp/dense_qp.hpp"

namespace ecodrive::qp {

/// Relative KKT residuals of (x, lambda_bounds, lambda_rows) for min 1/2x'Hx+f'x, lb<=x<=ub,
/// bl<=Ax<=bu (multipliers: + upper side active, - lower side active).
struct KktResiduals {
  double stationarity = 0.0;  ///< |Hx+f+A'lr+lb|_inf / (1 + max(|Hx|,|f|,|A'lr|,|lb|)_inf)
  double primal = 0.0;        ///< max violation / (1 + |limit|)
  double dual = 0.0;          ///< max wrong-sign multiplier (or multiplier on an infinite side)
  double complementarity = 0.0;  ///< max |lambda| * gap / (1 + |lambda| * (1 + |limit|))
  double objective = 0.0;        ///< 1/2 x'Hx + f'x
  /// Largest of the four residuals.
  double max() const { return std::max(std::max(stationarity, primal), std::max(dual, complementarity)); }
};

namespace kkt_detail {
/// Residual contribution of one constraint with value val, limits lo/up and multiplier y.
inline void one(double val, double lo, double up, double y, double lam_scale, KktResiduals& r) {
  const double vu = val - up;
  const double vl = lo - val;
  if (std::isfinite(up) && vu > 0.0) r.primal = std::max(r.primal, vu / (1.0 + std::fabs(up)));
  if (std::isfinite(lo) && vl > 0.0) r.primal = std::max(r.primal, vl / (1.0 + std::fabs(lo)));
  const double ys = std::fabs(y) / (1.0 + lam_scale);
  if (y > 0.0) {
    if (!std::isfinite(up)) {
      r.dual = std::max(r.dual, ys);
    } else {
      r.complementarity = std::max(r.complementarity, y * std::fabs(vu) / (1.0 + y * (1.0 + std::fabs(up))));
    }
  } else if (y < 0.0) {
    if (!std::isfinite(lo)) {
      r.dual = std::max(r.dual, ys);
    } else {
      r.complementarity = std::max(r.complementarity, -y * std::fabs(vl) / (1.0 - y * (1.0 + std::fabs(lo))));
    }
  }
}
}  // namespace kkt_detail

/// KKT residuals of the given primal/dual point for prob (n and m from prob).
template <int NMax, int MMax>
KktResiduals kkt_residuals(const Problem<NMax, MMax>& prob, const Eigen::Matrix<double, NMax, 1>& x,
                           const Eigen::Matrix<double, NMax, 1>& lam_b,
                           const Eigen::Matrix<double, MMax, 1>& lam_r) {
  KktResiduals r;
  const int n = prob.n;
  const int m = prob.m;
  double scale = 0.0;
  double lam_scale = 0.0;
  double obj = 0.0;
  double worst = 0.0;
  for (int j = 0; j < n; ++j) {
    double hx = 0.0;
    double atl = 0.0;
    double amax = 0.0;
    for (int k = 0; k < n; ++k) hx += prob.H(j, k) * x(k);
    for (int i = 0; i < m; ++i) {
      atl += prob.A(i, j) * lam_r(i);
      amax = std::max(amax, std::fabs(prob.A(i, j) * lam_r(i)));
    }
    obj += x(j) * (0.5 * hx + prob.f(j));
    const double res = hx + prob.f(j) + atl + lam_b(j);
    worst = std::max(worst, std::fabs(res));
    scale = std::max({scale, std::fabs(hx), std::fabs(prob.f(j)), amax, std::fabs(lam_b(j))});
    lam_scale = std::max(lam_scale, std::fabs(lam_b(j)));
  }
  for (int i = 0; i < m; ++i) lam_scale = std::max(lam_scale, std::fabs(lam_r(i)));
  r.stationarity = worst / (1.0 + scale);
  r.objective = obj;
  for (int j = 0; j < n; ++j) kkt_detail::one(x(j), prob.lb(j), prob.ub(j), lam_b(j), lam_scale, r);
  for (int i = 0; i < m; ++i) {
    double ax = 0.0;
    for (int k = 0; k < n; ++k) ax += prob.A(i, k) * x(k);
    kkt_detail::one(ax, prob.bl(i), prob.bu(i), lam_r(i), lam_scale, r);
  }
  return r;
}

}  // namespace ecodrive::qp
