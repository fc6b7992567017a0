// Exact operation counts of the SquareRootKalmanFilter's steps, as closed-form polynomials.
//
// n = states, m = measurement rows, p = inputs. What the code executes on a floating type
// (float, double, Counted<double>), counted by microkf::Counted and checked equal in
// tests/test_square_root_kalman_filter.cpp over a sweep of (n, m). Generic data is assumed: a
// rotation whose two entries are both zero is skipped (r = 0), which only lowers the counts.
// Fixed point executes a different rotation (no squares; two divisions for c and s, one for the
// ratio t; see detail/givens_rotation.hpp) and is not modelled here. Subtractions count as
// additions; comparisons and sign changes are not counted.
//
// constexpr, no Eigen, no heap: usable in firmware (static_assert a budget).
#pragma once

#include <cstdint>

namespace microkf {
namespace square_root_complexity {

using count_t = std::int64_t;

struct Ops {
  count_t adds = 0;
  count_t muls = 0;
  count_t divs = 0;
  count_t sqrts = 0;
  constexpr count_t total() const noexcept { return adds + muls + divs + sqrts; }
};

constexpr Ops operator+(Ops a, const Ops& b) noexcept {
  a.adds += b.adds;
  a.muls += b.muls;
  a.divs += b.divs;
  a.sqrts += b.sqrts;
  return a;
}

/// One Givens rotation's c, s and r on a floating type: r = sqrt(a^2 + b^2) (2 multiplies,
/// 1 addition, 1 root), one reciprocal of r and two multiplies by it.
constexpr Ops rotation_make() noexcept { return Ops{1, 4, 1, 1}; }
/// A rotation applied to one (x, y) pair: x' = c x + s y, y' = c y - s x.
constexpr Ops rotation_apply() noexcept { return Ops{2, 4, 0, 0}; }

/// Rotations of the n x 2n predict pre-array: row i annihilates 2n - 1 - i entries.
constexpr count_t predict_rotations(count_t n) noexcept { return n * (3 * n - 1) / 2; }
/// (row, column-pair) applications: sum_{i<n} (2n - 1 - i)(n - 1 - i)
///   = n * n (n - 1) / 2 + (n - 1) n (2n - 1) / 6.
constexpr count_t predict_rotation_rows(count_t n) noexcept {
  return n * n * (n - 1) / 2 + (n - 1) * n * (2 * n - 1) / 6;
}

/// predict_with_sqrt_Q(F, [B, u,] W): x = F x (+ B u): n^2 + n p multiplies, n (n - 1) + n p
/// additions; F S with S lower triangular: n * n (n + 1) / 2 multiplies, n * n (n - 1) / 2
/// additions; then the rotations.
constexpr Ops predict_with_sqrt_Q(count_t n, count_t p = 0) noexcept {
  Ops o;
  o.muls = n * n + n * p + n * n * (n + 1) / 2;
  o.adds = n * (n - 1) + n * p + n * n * (n - 1) / 2;
  const Ops mk = rotation_make(), ap = rotation_apply();
  const count_t r = predict_rotations(n), rr = predict_rotation_rows(n);
  o.muls += r * mk.muls + rr * ap.muls;
  o.adds += r * mk.adds + rr * ap.adds;
  o.divs += r * mk.divs;
  o.sqrts += r * mk.sqrts;
  return o;
}

/// The semi-definite Cholesky factor of an n x n Q (positive definite, generic): column j
/// costs j multiplies and additions for its pivot, 1 multiply for its tolerance, 1 root,
/// 1 reciprocal, and per row below it j multiplies and additions and 1 multiply.
constexpr Ops cholesky(count_t n) noexcept {
  Ops o;
  for (count_t j = 0; j < n; ++j) {
    o.muls += j + 1 + (n - 1 - j) * (j + 1);
    o.adds += j + (n - 1 - j) * j;
  }
  o.divs = n;
  o.sqrts = n;
  return o;
}

/// predict(F, [B, u,] Q): the factorisation of Q, then predict_with_sqrt_Q.
constexpr Ops predict(count_t n, count_t p = 0) noexcept { return cholesky(n) + predict_with_sqrt_Q(n, p); }

/// update(H, R, z) with an m-row measurement and a diagonal R (default options):
///   sqrt of each R_ii                                   m roots
///   y = z - H x                                         m n multiplies, m n additions
///   H S (S lower)                                       m n (n+1)/2 mul, m n (n-1)/2 add
///   reported S = (H S)(H S)^T + R, lower triangle       m (m+1)/2 n of each
///   rows 1..m-1: h S on the updated factor, and
///                e = y_i - h_i dx                        n (n+1)/2 + n mul, n (n-1)/2 + n add
///   every row: n rotations (make), applied to n (n+1)/2 pairs; K = g / sigma with one
///              reciprocal (n multiplies); dx += K e (n mul, n add); NIS += (e/sigma)^2
///              (2 mul, 1 add)
///   x + dx                                              n additions
constexpr Ops update(count_t n, count_t m) noexcept {
  const Ops mk = rotation_make(), ap = rotation_apply();
  const count_t pairs = n * (n + 1) / 2;
  Ops o;
  o.sqrts = m + m * n * mk.sqrts;
  o.divs = m * (n * mk.divs + 1);
  o.muls = m * n + m * n * (n + 1) / 2 + m * (m + 1) / 2 * n + (m - 1) * (n * (n + 1) / 2 + n) +
           m * (n * mk.muls + pairs * ap.muls + 2 * n + 2);
  o.adds = m * n + m * n * (n - 1) / 2 + m * (m + 1) / 2 * n + (m - 1) * (n * (n - 1) / 2 + n) +
           m * (n * mk.adds + pairs * ap.adds + n + 1) + n;
  return o;
}

} // namespace square_root_complexity
} // namespace microkf
