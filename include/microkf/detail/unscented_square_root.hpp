// The matrix square root behind the sigma points: an upper Cholesky factor A = U^T U, computed
// in the operation order of LAPACK's recursive dpotrf2 (what scipy.linalg.cholesky runs for
// n < 64 on reference LAPACK 3.11).
//
// Why this order and not the textbook loop: the UKF's covariance comes out of weighted sums that
// are not bitwise symmetric, and a Cholesky that groups its subtractions differently (a - l0^2 -
// l1^2 instead of a - (l0^2 + l1^2)) moves sigma points by an ulp, which Wm_0 = -132 amplifies.
// Following dpotrf2 reproduces FilterPy's sigma points bit for bit on double; on other scalar
// types the order is as good as any other (same operation count as the textbook form).
//
// dpotrf2 (upper) on an n x n block: factor the leading n1 = n/2 block U11; solve
// U12 = U11^-T A12 (dtrsm L,U,T,N: sequential subtraction, then a division); form
// A22 -= U12^T U12 as one dot product per element subtracted once (dsyrk U,T); recurse on A22.
// A 1 x 1 block fails when its pivot is <= 0 or NaN, exactly LAPACK's test.
//
// Only the upper triangle of the input is read and written (the strictly lower part is ignored,
// like LAPACK's): FilterPy factors (n + lambda) P reading its upper triangle, and U's rows (the
// columns of L = U^T) are the sigma-point offsets.
#pragma once

#include <Eigen/Core>

#include <cmath>

namespace microkf {
namespace detail {

/// Factors the block [Off, Off + Size) of `a` in place (upper triangle). False if not positive
/// definite; `a` is then partly overwritten (callers work on a copy).
template <int Off, int Size, class T, int N>
bool cholesky_upper_lapack_order(Eigen::Matrix<T, N, N>& a) noexcept {
  static_assert(Size >= 1 && Off + Size <= N, "block outside the matrix");
  if constexpr (Size == 1) {
    const T d = a(Off, Off);
    if (!(d > T(0))) return false;  // also false for NaN
    using std::sqrt;
    a(Off, Off) = sqrt(d);
    return true;
  } else {
    constexpr int n1 = Size / 2;
    constexpr int n2 = Size - n1;
    if (!cholesky_upper_lapack_order<Off, n1>(a)) return false;
    // U12 = U11^-T A12 (forward substitution down each column of A12).
    for (int j = Off + n1; j < Off + Size; ++j) {
      for (int i = Off; i < Off + n1; ++i) {
        T t = a(i, j);
        for (int k = Off; k < i; ++k) t = t - a(k, i) * a(k, j);
        a(i, j) = t / a(i, i);
      }
    }
    // A22 -= U12^T U12, upper triangle, one accumulated dot product per element.
    for (int j = Off + n1; j < Off + Size; ++j) {
      for (int i = Off + n1; i <= j; ++i) {
        T t = a(Off, i) * a(Off, j);
        for (int l = Off + 1; l < Off + n1; ++l) t = t + a(l, i) * a(l, j);
        a(i, j) = a(i, j) - t;
      }
    }
    return cholesky_upper_lapack_order<Off + n1, n2>(a);
  }
}

/// Upper Cholesky factor of the symmetric matrix whose upper triangle is `a`'s: on success
/// `u` holds U (zeros below the diagonal) with A = U^T U. On failure `u` is unspecified.
template <class T, int N>
bool cholesky_upper_lapack_order(const Eigen::Matrix<T, N, N>& a,
                                 Eigen::Matrix<T, N, N>& u) noexcept {
  u = a;
  if (!cholesky_upper_lapack_order<0, N>(u)) return false;
  for (int j = 0; j < N; ++j)
    for (int i = j + 1; i < N; ++i) u(i, j) = T(0);
  return true;
}

} // namespace detail
} // namespace microkf
