#pragma once
// Test helpers for the dense QP solver: random strictly convex QPs with a planted optimum
// (x*, active set, multipliers chosen first; f and limits derived so that x* is optimal).

#include <algorithm>
#include <random>
#include <vector>

#include "ecodrive/qp/dense_qp.hpp"

namespace ecodrive::qp::test {

/// The planted primal-dual optimum of a generated problem.
template <int N, int M>
struct Planted {
  Eigen::Matrix<double, N, 1> x;
  Eigen::Matrix<double, N, 1> lam_b;
  Eigen::Matrix<double, M, 1> lam_r;
};

/// Options of plant_qp.
struct PlantOptions {
  int n = 5;
  int m = 5;
  int active = 2;            ///< constraints active at x* (<= n, linearly independent)
  double eq_fraction = 0.0;  ///< fraction of active constraints that are equalities
  double zero_mult = 0.0;    ///< fraction of active constraints with multiplier 0 (weakly active)
  double cond = 1.0;         ///< scale of the random part of H (larger: worse conditioned)
};

/// Fill P with a random QP whose unique optimum is `out`.
template <int N, int M>
void plant_qp(Problem<N, M>& P, const PlantOptions& o, std::mt19937& g, Planted<N, M>& out) {
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_real_distribution<double> ud(0.0, 1.0);
  const int n = o.n;
  const int m = o.m;
  P.n = n;
  P.m = m;
  P.H.setZero();
  P.A.setZero();
  Eigen::Matrix<double, N, N> B;
  B.setZero();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = nd(g);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int k = 0; k < n; ++k) s += B(k, i) * B(k, j);
      P.H(i, j) = o.cond * s / n + (i == j ? 0.5 : 0.0);
    }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) P.A(i, j) = nd(g);
  out.x.setZero();
  out.lam_b.setZero();
  out.lam_r.setZero();
  for (int j = 0; j < n; ++j) out.x(j) = 2.0 * ud(g) - 1.0;
  // Choose the active set among all n + m constraints.
  std::vector<int> ids(static_cast<std::size_t>(n + m));
  for (int i = 0; i < n + m; ++i) ids[static_cast<std::size_t>(i)] = i;
  std::shuffle(ids.begin(), ids.end(), g);
  std::vector<int> kind(static_cast<std::size_t>(n + m), 0);  // 0 inactive, 1 up, -1 lo, 2 eq
  const int na = std::min(o.active, std::min(n, n + m));
  for (int k = 0; k < na; ++k) {
    const double r = ud(g);
    kind[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])] =
        r < o.eq_fraction ? 2 : (ud(g) < 0.5 ? 1 : -1);
  }
  for (int id = 0; id < n + m; ++id) {
    double val = 0.0;
    if (id < n) {
      val = out.x(id);
    } else {
      for (int j = 0; j < n; ++j) val += P.A(id - n, j) * out.x(j);
    }
    const int kd = kind[static_cast<std::size_t>(id)];
    double lo = val - (0.1 + 2.0 * ud(g));
    double up = val + (0.1 + 2.0 * ud(g));
    if (ud(g) < 0.4) lo = -kInf;
    if (ud(g) < 0.4) up = kInf;
    double lam = 0.0;
    const double mag = ud(g) < o.zero_mult ? 0.0 : 0.1 + 2.0 * ud(g);
    if (kd == 1) {
      up = val;
      lam = mag;
    } else if (kd == -1) {
      lo = val;
      lam = -mag;
    } else if (kd == 2) {
      lo = val;
      up = val;
      lam = ud(g) < 0.5 ? mag : -mag;
    }
    if (id < n) {
      P.lb(id) = lo;
      P.ub(id) = up;
      out.lam_b(id) = lam;
    } else {
      P.bl(id - n) = lo;
      P.bu(id - n) = up;
      out.lam_r(id - n) = lam;
    }
  }
  for (int j = 0; j < n; ++j) {
    double s = 0.0;
    for (int k = 0; k < n; ++k) s += P.H(j, k) * out.x(k);
    for (int i = 0; i < m; ++i) s += P.A(i, j) * out.lam_r(i);
    P.f(j) = -s - out.lam_b(j);
  }
}

}  // namespace ecodrive::qp::test
