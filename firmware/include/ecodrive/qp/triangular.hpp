#pragma once
// Dense kernels of the QP setup: unblocked Cholesky H = L L' (our own, so no heap code from
// Eigen's blocked LLT is linked) and the inverse of a lower-triangular matrix.

#include <cmath>

#include "ecodrive/eigen.hpp"

namespace ecodrive::qp {

/// In-place lower Cholesky of the leading n x n block of `a` (lower triangle read, strict upper
/// part zeroed). Returns false if a pivot is <= rel_tol * max diagonal (H not positive definite).
template <int NMax>
bool cholesky_lower(Eigen::Matrix<double, NMax, NMax>& a, int n, double rel_tol) {
  double max_diag = 0.0;
  for (int j = 0; j < n; ++j) {
    max_diag = a(j, j) > max_diag ? a(j, j) : max_diag;
  }
  if (!(max_diag > 0.0)) {
    return false;
  }
  const double floor = rel_tol * max_diag;
  for (int j = 0; j < n; ++j) {
    const int len = n - j;
    // Left-looking column update: a(j:n, j) -= L(j:n, k) * L(j, k) for k < j.
    for (int k = 0; k < j; ++k) {
      a.col(j).segment(j, len) -= a(j, k) * a.col(k).segment(j, len);
    }
    const double d = a(j, j);
    if (!(d > floor)) {
      return false;
    }
    const double r = std::sqrt(d);
    a.col(j).segment(j, len) /= r;
    for (int i = 0; i < j; ++i) {
      a(i, j) = 0.0;
    }
  }
  return true;
}

/// Inverse X = L^{-1} of the lower-triangular leading n x n block of `l` (column by column).
template <int NMax>
void invert_lower(const Eigen::Matrix<double, NMax, NMax>& l, int n,
                  Eigen::Matrix<double, NMax, NMax>& x) {
  x.setZero();
  for (int j = 0; j < n; ++j) {
    x(j, j) = 1.0;
    for (int k = j; k < n; ++k) {
      x(k, j) /= l(k, k);
      const int rest = n - k - 1;
      if (rest > 0) {
        x.col(j).segment(k + 1, rest) -= x(k, j) * l.col(k).segment(k + 1, rest);
      }
    }
  }
}

}  // namespace ecodrive::qp
