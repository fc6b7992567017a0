// Givens rotations that keep a square-root covariance in the square-root's range.
//
// A rotation of the column pair (a, b) of one row, [a b] G = [r 0], r = sqrt(a^2 + b^2)
// (Golub & Van Loan, "Matrix Computations", 4th ed., sec. 5.1.8), applied to the same two
// columns of the other rows:  x' = c x + s y,  y' = c y - s x,  c = a / r,  s = b / r.
// Orthogonal, so it leaves A A^T unchanged; this is all the square-root filter needs
// (Bierman 1977, ch. VI; Grewal & Andrews, "Kalman Filtering", 4th ed., sec. 6.5).
//
// Floating point evaluates these formulas as written (r with one sqrt of a^2 + b^2, c and s
// with one reciprocal: PivotDivider).
//
// Fixed point never squares an entry: a^2 + b^2 lives in the covariance's range, and the point
// of the square-root form is not to go there (a standard deviation of 2^-8 has a variance of
// 2^-16, one Q16.16 ulp). With m = max(|a|, |b|) and t = min(|a|, |b|) / (2 m) in [0, 1/2]:
//   r = 2 m sqrt(1/4 + t^2)         (the root's argument is in [1/4, 1/2])
// and the rotation is applied in halves, ch = (a/2) / r and sh = (b/2) / r in [-1/2, 1/2]:
//   x' = 2 (ch x + sh y),  y' = 2 (ch y - sh x)
// because Q1.31 holds neither 1 (c = 1 for b = 0) nor t = 1 (|a| = |b|); the doubling is an
// addition, exact unless the result itself does not fit (then it saturates and raises the
// flag, as any fixed-point result that does not fit).
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/scalar/math.hpp"
#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

namespace microkf {
namespace detail {

template <class T>
struct GivensRotation {
  T c = T(0);  ///< floating: a / r; fixed point: a / (2 r)
  T s = T(0);  ///< floating: b / r; fixed point: b / (2 r)
  T r = T(0);  ///< sqrt(a^2 + b^2) >= 0
  /// Nothing to rotate: a = b = 0 (r = 0), and on fixed point also b = 0 (the rotation would
  /// be c = sign(a), which costs roundings in the halved form and changes nothing but signs).
  bool identity = true;
  bool swap = false;  ///< fixed point, a = 0: the rotation is a signed swap, applied exactly

  /// The rotation that maps [a b] to [r 0].
  static GivensRotation make(const T& a, const T& b) noexcept {
    using std::sqrt;
    GivensRotation g;
    if constexpr (is_fixed_point_v<T>) {
      const T aa = a < T(0) ? -a : a;
      const T ab = b < T(0) ? -b : b;
      const T m = aa < ab ? ab : aa;
      const T n = aa < ab ? aa : ab;
      if (b == T(0)) return g;  // nothing to annihilate (a keeps its sign: see make_diagonal_non_negative)
      if (a == T(0)) {          // a swap, exact: (x, y) -> (+-y, -+x)
        g.r = ab;
        g.s = b < T(0) ? T(-0.5) : T(0.5);
        g.swap = true;
        g.identity = false;
        return g;
      }
      const T t = (n * T(0.5)) / m;
      const T h = m * sqrt(T(0.25) + t * t);
      g.r = h + h;
      g.c = (a * T(0.5)) / g.r;
      g.s = (b * T(0.5)) / g.r;
    } else {
      g.r = sqrt(a * a + b * b);
      if (!(g.r > T(0))) {
        // a = b = 0 (identity), or NaN (propagated so the step's finiteness check sees it).
        if (g.r == T(0)) return g;
      }
      const PivotDivider<T> div(g.r);
      g.c = div(a);
      g.s = div(b);
    }
    g.identity = false;
    return g;
  }

  /// (x, y) = (c x + s y, c y - s x) in place.
  void apply(T& x, T& y) const noexcept {
    if constexpr (is_fixed_point_v<T>) {
      if (swap) {
        const T nx = s < T(0) ? -y : y;
        y = s < T(0) ? x : -x;
        x = nx;
        return;
      }
      const T hx = c * x + s * y;
      const T hy = c * y - s * x;
      x = hx + hx;
      y = hy + hy;
    } else {
      const T nx = c * x + s * y;
      y = c * y - s * x;
      x = nx;
    }
  }
};

/// Fixed point leaves a row whose b were all zero unrotated, so its diagonal a may be negative:
/// negate such columns of the lower-triangular n x n factor (exact; A A^T is unchanged). A no-op
/// on floating types, whose r >= 0 always lands on the diagonal.
template <class T, int N>
void make_diagonal_non_negative(Eigen::Matrix<T, N, N>& l) noexcept {
  if constexpr (is_fixed_point_v<T>) {
    for (Eigen::Index j = 0; j < N; ++j) {
      if (l.coeff(j, j) < T(0)) {
        for (Eigen::Index i = j; i < N; ++i) l.coeffRef(i, j) = -l.coeff(i, j);
      }
    }
  } else {
    (void)l;
  }
}

} // namespace detail
} // namespace microkf
