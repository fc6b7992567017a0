// Cholesky factor of a positive semi-definite matrix, A = L L^T with L lower triangular.
//
// Process noise is often rank-deficient: a constant-velocity model driven by white acceleration
// has Q = G G^T q of rank 1 (Bar-Shalom, Li & Kirubarajan, sec. 6.3.2), whose second pivot is 0
// in exact arithmetic and +-round-off in any other. cholesky_lower (strict) rejects it; this
// variant accepts a pivot within a round-off tolerance of zero and sets its column to zero,
// which is the factor of the semi-definite matrix (Higham, "Accuracy and Stability of Numerical
// Algorithms", 2nd ed., sec. 10.3, complete pivoting omitted: the order is the caller's).
//
// Pivot p_j = A_jj - sum_{k<j} L_jk^2 against a tolerance tol_j:
// - floating point: A_jj * 16 n eps (the backward error of the Cholesky sum is n eps |A_jj| to
//   first order, Higham Thm. 10.3);
// - fixed point: what storing A in the format can move the pivot by. Each stored entry is off
//   by up to half an ulp u/2, which Q16.16 makes large for a small variance: the rank-1
//   Q = G G^T q of a constant-velocity model, stored, is often indefinite by tens of ulp.
//   To first order L_jk = A_jk / L_kk - ..., so with r_k = |L_jk| / L_kk,
//     |d L_jk^2| <= L_jk^2 (2 |dA_jk| / |A_jk| + |d L_kk^2| / L_kk^2) ~ u (r_k + r_k^2 / 2)
//   (|A_jk| ~ |L_jk| L_kk, d L_kk^2 ~ u/2), and the j products and A_jj round by u/2 each:
//     tol_j = u (j + 1 + sum_{k<j} (r_k + r_k^2 / 2)),
//   evaluated in double (it is a bound, not filter arithmetic; column 0 has tolerance u, so a
//   variance of a few ulp is kept, not mistaken for round-off). A truly indefinite input, e.g.
//   |A_10| > sqrt(A_00 A_11) by more than its quantisation, still fails.
//   p_j > tol_j:           L_jj = sqrt(p_j), L_ij = (A_ij - sum_k L_ik L_jk) / L_jj
//   -tol_j <= p_j <= tol_j: column j of L is zero
//   otherwise (or NaN):    Status::not_positive_definite (A is indefinite)
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/scalar/math.hpp"
#include "microkf/scalar/traits.hpp"
#include "microkf/status.hpp"

#include <Eigen/Core>

#include <cmath>

namespace microkf {
namespace detail {

/// Reads the lower triangle of the n x n matrix a; writes all of l (zeros above the diagonal).
/// l is partially written on failure. a and l may not alias.
template <class T, int N>
Status semidefinite_cholesky_lower(const Eigen::Matrix<T, N, N>& a,
                                   Eigen::Matrix<T, N, N>& l) noexcept {
  using std::sqrt;
  for (Eigen::Index j = 0; j < N; ++j) {
    T pivot = a.coeff(j, j);
    for (Eigen::Index k = 0; k < j; ++k) pivot = pivot - l.coeff(j, k) * l.coeff(j, k);
    T tol;
    if constexpr (is_fixed_point_v<T>) {
      double bound = static_cast<double>(j + 1);
      for (Eigen::Index k = 0; k < j; ++k) {
        const double lkk = to_double(l.coeff(k, k));
        if (lkk > 0.0) {
          const double r = std::fabs(to_double(l.coeff(j, k))) / lkk;
          bound += r + 0.5 * r * r;
        }
      }
      const bool raised = overflow_flag();  // a tolerance beyond the range saturates: harmless
      tol = T(bound * ScalarTraits<T>::resolution());
      set_overflow_flag(raised);
    } else {
      tol = a.coeff(j, j) * T(16.0 * N * ScalarTraits<T>::resolution());
    }
    for (Eigen::Index i = 0; i < j; ++i) l.coeffRef(i, j) = T(0);
    if (pivot > tol) {
      const T ljj = sqrt(pivot);
      const PivotDivider<T> div(ljj);
      l.coeffRef(j, j) = ljj;
      for (Eigen::Index i = j + 1; i < N; ++i) {
        T s = a.coeff(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s = s - l.coeff(i, k) * l.coeff(j, k);
        l.coeffRef(i, j) = div(s);
      }
    } else if (pivot >= -tol) {  // false for NaN
      for (Eigen::Index i = j; i < N; ++i) l.coeffRef(i, j) = T(0);
    } else {
      return Status::not_positive_definite;
    }
  }
  return Status::ok;
}

} // namespace detail
} // namespace microkf
