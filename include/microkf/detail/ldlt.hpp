// Square-root-free factorisation A = L D L^T (unit lower L, diagonal D) with a status.
//
// The filters factor the innovation covariance S with it: no square root (costly on a core
// without FPU) and one division per pivot. The D_i are also the variances of the decorrelated
// innovations, which gives y^T S^-1 y and ln det S = sum ln D_i for free.
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/status.hpp"

#include <Eigen/Core>

namespace microkf {
namespace detail {

/// Factor of an M x M symmetric positive definite matrix. L's unit diagonal is implicit and
/// its upper triangle is not used.
template <class T, int M>
struct Ldlt {
  Eigen::Matrix<T, M, M> L;
  Eigen::Matrix<T, M, 1> d;

  /// Factorises A (lower triangle read). Golub & Van Loan Alg. 4.1.2 (LDL^T, column order).
  /// Status::not_positive_definite when a pivot D_j is not strictly positive (or NaN).
  template <class Derived>
  Status compute(const Eigen::MatrixBase<Derived>& a) noexcept {
    const Eigen::Index m = a.rows();
    for (Eigen::Index j = 0; j < m; ++j) {
      // c_k = L_jk D_k, kept in the upper triangle of L as scratch (never read as L).
      T dj = a.coeff(j, j);
      for (Eigen::Index k = 0; k < j; ++k) {
        L.coeffRef(k, j) = L.coeff(j, k) * d.coeff(k);
        dj = dj - L.coeff(j, k) * L.coeff(k, j);
      }
      if (!is_positive_pivot(dj)) return Status::not_positive_definite;
      d.coeffRef(j) = dj;
      const PivotDivider<T> div(dj);
      for (Eigen::Index i = j + 1; i < m; ++i) {
        T s = a.coeff(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s = s - L.coeff(i, k) * L.coeff(k, j);
        L.coeffRef(i, j) = div(s);
      }
    }
    return Status::ok;
  }

  /// w = L^-1 b in place (forward substitution on each column).
  template <class Derived>
  void forward_in_place(Eigen::MatrixBase<Derived>& b) const noexcept {
    const Eigen::Index m = d.rows();
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
      for (Eigen::Index i = 1; i < m; ++i) {
        T s = b.coeff(i, c);
        for (Eigen::Index k = 0; k < i; ++k) s = s - L.coeff(i, k) * b.coeff(k, c);
        b.coeffRef(i, c) = s;
      }
    }
  }

  /// Solves (L D L^T) X = B in place.
  template <class Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& b) const noexcept {
    const Eigen::Index m = d.rows();
    forward_in_place(b);
    for (Eigen::Index i = 0; i < m; ++i) {
      const PivotDivider<T> div(d.coeff(i));
      for (Eigen::Index c = 0; c < b.cols(); ++c) b.coeffRef(i, c) = div(b.coeff(i, c));
    }
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
      for (Eigen::Index i = m - 2; i >= 0; --i) {
        T s = b.coeff(i, c);
        for (Eigen::Index k = i + 1; k < m; ++k) s = s - L.coeff(k, i) * b.coeff(k, c);
        b.coeffRef(i, c) = s;
      }
    }
  }

  /// y^T A^-1 y = sum_i w_i^2 / D_i with w = L^-1 y (the normalised innovation squared).
  template <class Derived>
  T quadratic_form(const Eigen::MatrixBase<Derived>& y) const noexcept {
    Eigen::Matrix<T, M, 1> w = y;
    forward_in_place(w);
    T s = T(0);
    for (Eigen::Index i = 0; i < d.rows(); ++i) {
      s = s + nis_term(w.coeff(i), d.coeff(i), PivotDivider<T>(d.coeff(i)));
    }
    return s;
  }
};

} // namespace detail
} // namespace microkf
