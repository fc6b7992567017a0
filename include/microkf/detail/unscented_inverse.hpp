// The inverse of the innovation covariance S, as FilterPy's UKF forms it (numpy.linalg.inv),
// and the positive-definiteness test that guards it.
//
// numpy.linalg.inv(S) solves S X = I with LAPACK dgesv: dgetrf (recursive dgetrf2 for small
// sizes) then dgetrs. dgetrf2's recursion performs, element for element, the same operations as
// right-looking Gaussian elimination with partial pivoting:
//   pivot = first row of maximal |a_ik| (idamax), rows swapped whole;
//   multipliers l_ik = a_ik * (1 / a_kk) (dscal by the reciprocal, when |a_kk| >= the smallest
//   normal number; a division otherwise);
//   a_ij -= l_ik u_kj for k = 0, 1, ... in order (dtrsm and dgemm both subtract one product at a time).
// dgetrs then permutes the identity and runs forward (unit L) and back (U, dividing by u_kk)
// substitution, skipping zero right-hand entries exactly as dtrsm does. Doing the same here makes
// K = Pxz S^-1 bit-identical to FilterPy's on double.
//
// On fixed point the multiplier is a true division (a reciprocal of a large pivot keeps too few
// fraction bits), which changes nothing for double.
#pragma once

#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <type_traits>

namespace microkf {
namespace detail {

template <class T>
T magnitude(const T& v) noexcept {
  return v < T(0) ? -v : v;
}

/// inv(a) in LAPACK dgesv order. False when a pivot is exactly zero (LAPACK's INFO > 0, numpy's
/// "Singular matrix"); `inv` is then unspecified.
template <class T, int M>
bool inverse_lapack_order(const Eigen::Matrix<T, M, M>& a, Eigen::Matrix<T, M, M>& inv) noexcept {
  Eigen::Matrix<T, M, M> lu = a;
  int pivot[M];
  for (int k = 0; k < M; ++k) {
    int p = k;
    T largest = magnitude(lu(k, k));
    for (int i = k + 1; i < M; ++i) {
      const T v = magnitude(lu(i, k));
      if (v > largest) {
        largest = v;
        p = i;
      }
    }
    pivot[k] = p;
    if (lu(p, k) == T(0)) return false;
    if (p != k)
      for (int j = 0; j < M; ++j) {
        const T t = lu(k, j);
        lu(k, j) = lu(p, j);
        lu(p, j) = t;
      }
    if (k + 1 < M) {
      if constexpr (is_floating_point_v<T>) {
        using U = typename ScalarTraits<T>::underlying;
        if (largest >= T((std::numeric_limits<U>::min)())) {
          const T r = T(1) / lu(k, k);
          for (int i = k + 1; i < M; ++i) lu(i, k) = lu(i, k) * r;
        } else {
          for (int i = k + 1; i < M; ++i) lu(i, k) = lu(i, k) / lu(k, k);
        }
      } else {
        for (int i = k + 1; i < M; ++i) lu(i, k) = lu(i, k) / lu(k, k);
      }
      for (int j = k + 1; j < M; ++j)
        for (int i = k + 1; i < M; ++i) lu(i, j) = lu(i, j) - lu(i, k) * lu(k, j);
    }
  }
  // dgetrs on B = P I.
  inv.setIdentity();
  for (int k = 0; k < M; ++k)
    if (pivot[k] != k)
      for (int j = 0; j < M; ++j) {
        const T t = inv(k, j);
        inv(k, j) = inv(pivot[k], j);
        inv(pivot[k], j) = t;
      }
  for (int j = 0; j < M; ++j) {
    for (int k = 0; k < M; ++k) {
      if (inv(k, j) == T(0)) continue;
      for (int i = k + 1; i < M; ++i) inv(i, j) = inv(i, j) - inv(k, j) * lu(i, k);
    }
    for (int k = M - 1; k >= 0; --k) {
      if (inv(k, j) == T(0)) continue;
      inv(k, j) = inv(k, j) / lu(k, k);
      for (int i = 0; i < k; ++i) inv(i, j) = inv(i, j) - inv(k, j) * lu(i, k);
    }
  }
  return true;
}

/// Positive-definiteness of the symmetric matrix read from the lower triangle of `s`, by
/// symmetric elimination without square roots (the pivots d_k of S = L D L^T); for M <= 2 on
/// floating types by the leading minors directly (no division). S must be
/// positive definite for the NIS and the likelihood to mean anything, and an LU inverse alone
/// does not check it. On success, `log_det` receives sum ln d_k = ln det S when `want_log_det`
/// (floating types only).
template <class T, int M>
bool positive_definite_ldlt(const Eigen::Matrix<T, M, M>& s, bool want_log_det,
                            double& log_det) noexcept {
  if constexpr (M <= 2 && is_floating_point_v<T>) {
    // Sylvester's criterion on the leading minors, division-free: s00 > 0, det > 0.
    log_det = 0.0;
    const T d0 = s(0, 0);
    if (!(d0 > T(0))) return false;
    T det = d0;
    if constexpr (M == 2) {
      det = d0 * s(1, 1) - s(1, 0) * s(1, 0);
      if (!(det > T(0))) return false;
    }
    if (want_log_det) log_det = std::log(to_double(det));
    return true;
  }
  Eigen::Matrix<T, M, M> w = s;
  log_det = 0.0;
  for (int k = 0; k < M; ++k) {
    const T d = w(k, k);
    if (!(d > T(0))) return false;  // also false for NaN
    if constexpr (is_floating_point_v<T>) {
      if (want_log_det) log_det += std::log(to_double(d));
    } else {
      (void)want_log_det;
    }
    for (int i = k + 1; i < M; ++i) {
      const T l = w(i, k) / d;
      for (int j = k + 1; j <= i; ++j) w(i, j) = w(i, j) - l * w(j, k);
    }
  }
  return true;
}

/// The default (symmetric) path on floating types: S = L D L^T from S's lower triangle, with
/// the M pivot reciprocals formed once, then NIS = sum_k w_k^2 / d_k (w = L^-1 y) and the gain
/// from S K^T = Pxz^T by substitution, all by multiplies: M divisions in all (the LAPACK-order
/// inverse takes up to M + M^2). For M = 2 on float and double the closed-form inverse instead
/// (one division). False if S is not positive definite.
template <class T, int N, int M>
bool symmetric_gain(const Eigen::Matrix<T, M, M>& s, const Eigen::Matrix<T, M, 1>& y,
                    const Eigen::Matrix<T, N, M>& pxz, bool want_log_det, double& log_det,
                    T& nis, Eigen::Matrix<T, N, M>& gain) noexcept {
  if constexpr (M == 2 && std::is_floating_point_v<T>) {
    // 2 x 2 on float and double: S^-1 = adj(S) / det S from one division, instead of L D L^T's
    // two pivot reciprocals, of which the second waits for the first. Positive definite iff
    // s00 > 0 and det S > 0 (Sylvester); det S must also be finite, or 1 / det S would be 0.
    // bench_ukf 0.3, tilt case (n = 2, m = 2): 138 -> 129 ns per step on double, 123 -> 115 ns
    // on float.
    const T s00 = s(0, 0), s10 = s(1, 0), s11 = s(1, 1);
    const T det = s00 * s11 - s10 * s10;
    const bool positive = (s00 > T(0)) & (det > T(0)) & (det <= (std::numeric_limits<T>::max)());
    if (!positive) return false;  // also false for NaN
    log_det = want_log_det ? std::log(to_double(det)) : 0.0;
    const T rdet = T(1) / det;
    const T i00 = s11 * rdet, i10 = -(s10 * rdet), i11 = s00 * rdet;
    const T v0 = i00 * y(0) + i10 * y(1), v1 = i10 * y(0) + i11 * y(1);
    nis = y(0) * v0 + y(1) * v1;
    gain.col(0) = pxz.col(0) * i00 + pxz.col(1) * i10;
    gain.col(1) = pxz.col(0) * i10 + pxz.col(1) * i11;
    return true;
  }
  Eigen::Matrix<T, M, M> l;  // unit lower L (strict lower part used)
  Eigen::Matrix<T, M, 1> d, r;
  log_det = 0.0;
  for (int j = 0; j < M; ++j) {
    T dj = s(j, j);
    for (int k = 0; k < j; ++k) dj = dj - l(j, k) * l(j, k) * d(k);
    if (!(dj > T(0))) return false;  // also false for NaN
    d(j) = dj;
    r(j) = T(1) / dj;
    if (want_log_det) log_det += std::log(to_double(dj));
    for (int i = j + 1; i < M; ++i) {
      T sij = s(i, j);
      for (int k = 0; k < j; ++k) sij = sij - l(i, k) * l(j, k) * d(k);
      l(i, j) = sij * r(j);
    }
  }
  Eigen::Matrix<T, M, 1> w = y;
  for (int i = 1; i < M; ++i)
    for (int k = 0; k < i; ++k) w(i) = w(i) - l(i, k) * w(k);
  nis = w(0) * w(0) * r(0);
  for (int k = 1; k < M; ++k) nis = nis + w(k) * w(k) * r(k);
  // Row n of K solves S k = Pxz(n, :)^T; all N rows side by side.
  Eigen::Matrix<T, N, M> b = pxz;
  for (int i = 1; i < M; ++i)
    for (int k = 0; k < i; ++k)
      for (int n = 0; n < N; ++n) b(n, i) = b(n, i) - l(i, k) * b(n, k);
  for (int i = 0; i < M; ++i)
    for (int n = 0; n < N; ++n) b(n, i) = b(n, i) * r(i);
  for (int i = M - 2; i >= 0; --i)
    for (int k = i + 1; k < M; ++k)
      for (int n = 0; n < N; ++n) b(n, i) = b(n, i) - l(k, i) * b(n, k);
  gain = b;
  return true;
}

} // namespace detail
} // namespace microkf
