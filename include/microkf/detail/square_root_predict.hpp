// Time update of a square-root covariance: P = S S^T -> P' = F P F^T + Q = S' S'^T.
//
// Array form (Grewal & Andrews, "Kalman Filtering", 4th ed., sec. 6.5.3; Simon, "Optimal State
// Estimation", sec. 6.3.4): with Q = W W^T,
//   [F S | W] [F S | W]^T = F S S^T F^T + W W^T = P',
// so any orthogonal G with [F S | W] G = [S' | 0], S' lower triangular, gives the new factor.
// G is a sequence of Givens rotations (detail/givens_rotation.hpp): row i = 0 .. n-1 of the
// n x 2n pre-array has its entries j = i+1 .. 2n-1 annihilated against its diagonal, each
// rotation applied to rows i+1 .. n-1 (rows above i are zero in both columns by then).
//
// Why Givens and not Householder or modified Gram-Schmidt: a Householder reflection (Bierman
// 1977, ch. VI, eq. VI.2.1) needs the norm of a whole row, i.e. a sum of squares of n entries,
// and the vector's entries divided by it; a rotation needs the norm of two entries only, which
// fixed point forms without squaring (r = 2 m sqrt(1/4 + t^2), see givens_rotation.hpp). The
// square of a standard deviation is where Q16.16 loses its resolution, so the kernel is chosen
// for that. Cost on floating types (exact counts: square_root_complexity.hpp): n (3n - 1) / 2
// rotations, each 1 sqrt, 1 division and 4 multiplies, plus 4 multiplies and 2 additions per
// row it is applied to (sum_i (2n - 1 - i)(n - 1 - i) rows), and n^2 (n + 1) / 2 multiplies for
// F S: about 23/6 n^3 multiplies and n (3n - 1) / 2 square roots, against about 3/2 n^3
// multiplies and no root for the KF's symmetric F P F^T + Q.
#pragma once

#include "microkf/detail/givens_rotation.hpp"
#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

namespace microkf {
namespace detail {

/// out (lower triangular, zeros above) with out out^T = (F S)(F S)^T + W W^T. S is lower
/// triangular (its upper triangle is not read); W is any n x n factor of Q (all of it is read).
template <class T, int N>
void square_root_propagate(const Eigen::Matrix<T, N, N>& F, const Eigen::Matrix<T, N, N>& S,
                           const Eigen::Matrix<T, N, N>& W, Eigen::Matrix<T, N, N>& out) noexcept {
  Eigen::Matrix<T, N, 2 * N> A;
  // F S with S lower triangular: (F S)_ij = sum_{k >= j} F_ik S_kj.
  for (Eigen::Index j = 0; j < N; ++j) {
    for (Eigen::Index i = 0; i < N; ++i) {
      T acc = F.coeff(i, j) * S.coeff(j, j);
      for (Eigen::Index k = j + 1; k < N; ++k) acc = acc + F.coeff(i, k) * S.coeff(k, j);
      A.coeffRef(i, j) = acc;
    }
  }
  A.template rightCols<N>() = W;
  for (Eigen::Index i = 0; i < N; ++i) {
    for (Eigen::Index j = i + 1; j < 2 * N; ++j) {
      const GivensRotation<T> g = GivensRotation<T>::make(A.coeff(i, i), A.coeff(i, j));
      if (g.identity) continue;
      A.coeffRef(i, i) = g.r;
      A.coeffRef(i, j) = T(0);
      for (Eigen::Index k = i + 1; k < N; ++k) g.apply(A.coeffRef(k, i), A.coeffRef(k, j));
    }
  }
  out = A.template leftCols<N>();
  make_diagonal_non_negative<T, N>(out);
}

/// x' = F x (+ B u), as coefficient loops (the operation counts are exact: n^2 multiplies and
/// n (n - 1) additions, plus n p of each with an input).
template <class T, int N, int Nu>
Eigen::Matrix<T, N, 1> square_root_predict_state(const Eigen::Matrix<T, N, N>& F,
                                                 const Eigen::Matrix<T, N, 1>& x,
                                                 const Eigen::Matrix<T, N, Nu>* B,
                                                 const Eigen::Matrix<T, Nu, 1>* u) noexcept {
  Eigen::Matrix<T, N, 1> out;
  for (Eigen::Index i = 0; i < N; ++i) {
    T acc = F.coeff(i, 0) * x.coeff(0);
    for (Eigen::Index k = 1; k < N; ++k) acc = acc + F.coeff(i, k) * x.coeff(k);
    if constexpr (Nu > 0) {
      if (B != nullptr) {
        for (Eigen::Index k = 0; k < Nu; ++k) acc = acc + B->coeff(i, k) * u->coeff(k);
      }
    } else {
      (void)B;
      (void)u;
    }
    out.coeffRef(i) = acc;
  }
  return out;
}

} // namespace detail
} // namespace microkf
