// Cholesky factorisation A = L L^T (lower L) with a status instead of an assertion.
//
// Used for the UKF's sigma points (the columns of L are FilterPy's sigma offsets, see the
// reference conventions) and for any square root of a covariance. Reads only the lower
// triangle of A, writes all of L (zeros above the diagonal). No allocation, no exceptions.
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/status.hpp"

#include <Eigen/Core>

#include <cmath>

namespace microkf {
namespace detail {

/// Factorises the symmetric matrix A (lower triangle read) as A = L L^T with L lower
/// triangular (Golub & Van Loan, "Matrix Computations", 4th ed., Alg. 4.2.2, the
/// Cholesky-Crout order: column j needs only columns < j).
///
/// Returns Status::not_positive_definite when a pivot A_jj - sum_k L_jk^2 is not strictly
/// positive (or is NaN): the matrix is not positive definite, or not numerically so. L is then
/// partially written and must not be used. A and L may not alias.
template <class DerivedA, class DerivedL>
Status cholesky_lower(const Eigen::MatrixBase<DerivedA>& a,
                      Eigen::MatrixBase<DerivedL>& l) noexcept {
  using T = typename DerivedA::Scalar;
  using std::sqrt;
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    T pivot = a.coeff(j, j);
    for (Eigen::Index k = 0; k < j; ++k) pivot = pivot - l.coeff(j, k) * l.coeff(j, k);
    if (!is_positive_pivot(pivot)) return Status::not_positive_definite;
    const T ljj = sqrt(pivot);
    l.coeffRef(j, j) = ljj;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      T s = a.coeff(i, j);
      for (Eigen::Index k = 0; k < j; ++k) s = s - l.coeff(i, k) * l.coeff(j, k);
      l.coeffRef(i, j) = s / ljj;
    }
    for (Eigen::Index i = 0; i < j; ++i) l.coeffRef(i, j) = T(0);
  }
  return Status::ok;
}

/// Solves (L L^T) X = B in place (B becomes X), given the factor from cholesky_lower.
template <class DerivedL, class DerivedB>
void cholesky_solve_in_place(const Eigen::MatrixBase<DerivedL>& l,
                             Eigen::MatrixBase<DerivedB>& b) noexcept {
  using T = typename DerivedL::Scalar;
  const Eigen::Index n = l.rows();
  for (Eigen::Index c = 0; c < b.cols(); ++c) {
    for (Eigen::Index i = 0; i < n; ++i) {  // L w = b
      T s = b.coeff(i, c);
      for (Eigen::Index k = 0; k < i; ++k) s = s - l.coeff(i, k) * b.coeff(k, c);
      b.coeffRef(i, c) = s / l.coeff(i, i);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {  // L^T x = w
      T s = b.coeff(i, c);
      for (Eigen::Index k = i + 1; k < n; ++k) s = s - l.coeff(k, i) * b.coeff(k, c);
      b.coeffRef(i, c) = s / l.coeff(i, i);
    }
  }
}

/// ln det(A) = 2 sum ln L_ii for A = L L^T (floating types; the caller checks).
template <class DerivedL>
typename DerivedL::Scalar cholesky_log_determinant(const Eigen::MatrixBase<DerivedL>& l) noexcept {
  using T = typename DerivedL::Scalar;
  using std::log;
  T s = T(0);
  for (Eigen::Index i = 0; i < l.rows(); ++i) s = s + log(l.coeff(i, i));
  return T(2) * s;
}

} // namespace detail
} // namespace microkf
