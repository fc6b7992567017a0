// Square-root-free factorisation A = L D L^T (unit lower L, diagonal D) with a status.
//
// The filters factor the innovation covariance S with it: no square root (costly on a core
// without FPU) and one division per pivot. On floating types that division is a reciprocal,
// kept with the factor, so the solves and the quadratic form that follow divide no more. The
// D_i are also the variances of the decorrelated innovations, which gives y^T S^-1 y and
// ln det S = sum ln D_i for free.
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/status.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace microkf {
namespace detail {

/// Factor of an M x M symmetric positive definite matrix. L's unit diagonal is implicit and
/// its upper triangle is not used.
template <class T, int M>
struct Ldlt {
  Eigen::Matrix<T, M, M> L;
  Eigen::Matrix<T, M, 1> d;
  PivotDivider<T> div[M];  ///< divides by D_i (floating: multiplies by 1/D_i, computed once)

  /// Factorises A (lower triangle read). Golub & Van Loan Alg. 4.1.2 (LDL^T, column order).
  /// Status::not_positive_definite when a pivot D_j is not strictly positive (or NaN).
  ///
  /// On float and double a bad pivot does not leave the loop: the factorisation runs to the end
  /// (IEEE arithmetic on a zero or negative pivot is defined, and the factor is discarded) and
  /// the verdict is returned after it. A loop without an early exit is one the compiler unrolls
  /// completely; with it, an m = 2 update took 40 % longer on a host (docs/host_speed.md).
  /// Fixed point returns at the bad pivot (its division by zero would raise the overflow flag).
  template <class Derived>
  Status compute(const Eigen::MatrixBase<Derived>& a) noexcept {
    const Eigen::Index m = a.rows();
    bool positive = true;
    for (Eigen::Index j = 0; j < m; ++j) {
      // c_k = L_jk D_k, kept in the upper triangle of L as scratch (never read as L).
      T dj = a.coeff(j, j);
      for (Eigen::Index k = 0; k < j; ++k) {
        L.coeffRef(k, j) = L.coeff(j, k) * d.coeff(k);
        dj = dj - L.coeff(j, k) * L.coeff(k, j);
      }
      positive &= is_positive_pivot(dj);
      if constexpr (!std::is_floating_point_v<T>) {
        if (!positive) return Status::not_positive_definite;
      }
      d.coeffRef(j) = dj;
      div[j] = PivotDivider<T>(dj);
      for (Eigen::Index i = j + 1; i < m; ++i) {
        T s = a.coeff(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s = s - L.coeff(i, k) * L.coeff(k, j);
        L.coeffRef(i, j) = div[j](s);
      }
    }
    return positive ? Status::ok : Status::not_positive_definite;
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
      for (Eigen::Index c = 0; c < b.cols(); ++c) b.coeffRef(i, c) = div[i](b.coeff(i, c));
    }
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
      for (Eigen::Index i = m - 2; i >= 0; --i) {
        T s = b.coeff(i, c);
        for (Eigen::Index k = i + 1; k < m; ++k) s = s - L.coeff(k, i) * b.coeff(k, c);
        b.coeffRef(i, c) = s;
      }
    }
  }

  /// Solves X (L D L^T) = B in place (B is n x M), column by column of B: the same products,
  /// in the same order, as solve_in_place on B^T, so the same bits; but every step is an
  /// operation on a whole column of B, which is contiguous (and vectorised on IEEE types).
  ///   X L D L^T = B:  C L^T = B with C = X L D, forward over columns: C_j = B_j - sum_i<j L_ji C_i;
  ///                   then E_j = C_j / D_j (E = X L), backward: X_j = E_j - sum_i>j L_ij X_i.
  template <class Derived>
  void solve_right_in_place(Eigen::MatrixBase<Derived>& b) const noexcept {
    const Eigen::Index m = d.rows();
    for (Eigen::Index j = 1; j < m; ++j) {
      for (Eigen::Index i = 0; i < j; ++i) b.col(j) -= L.coeff(j, i) * b.col(i);
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index r = 0; r < b.rows(); ++r) b.coeffRef(r, j) = div[j](b.coeff(r, j));
    }
    for (Eigen::Index j = m - 2; j >= 0; --j) {
      for (Eigen::Index i = j + 1; i < m; ++i) b.col(j) -= L.coeff(i, j) * b.col(i);
    }
  }

  /// y^T A^-1 y = sum_i w_i^2 / D_i with w = L^-1 y (the normalised innovation squared).
  template <class Derived>
  T quadratic_form(const Eigen::MatrixBase<Derived>& y) const noexcept {
    Eigen::Matrix<T, M, 1> w = y;
    forward_in_place(w);
    T s = T(0);
    for (Eigen::Index i = 0; i < d.rows(); ++i) {
      s = s + nis_term(w.coeff(i), d.coeff(i), div[i]);
    }
    return s;
  }
};

} // namespace detail
} // namespace microkf
