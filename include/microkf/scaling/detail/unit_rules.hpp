// The rules that choose power-of-two units from stored raw words (docs/fixed_point.md, "How
// the units are chosen"). Pure integer functions of bit lengths, so they cost a few compares
// per state on the target and can be tested on their own.
//
// Notation: a state i is stored as x~_i = x_i 2^-e_i, the covariance as
// P~_ij = P_ij 2^(c - e_i - e_j) (one covariance exponent c for the whole matrix: the Kalman
// gain is invariant to P, Q, R -> 2^c P, 2^c Q, 2^c R). A word has 31 value bits; a raw word r
// of a format with F fraction bits is the value r 2^-F.
#pragma once

#include "microkf/scaling/detail/power_of_two.hpp"

namespace microkf {
namespace detail {

/// ceil(a / 2) for any sign.
constexpr int ceil_half(int a) noexcept { return a >= 0 ? (a + 1) / 2 : -((-a) / 2); }
constexpr int floor_half(int a) noexcept { return a >= 0 ? a / 2 : -((-a + 1) / 2); }
constexpr int floor_quarter(int a) noexcept { return a >= 0 ? a / 4 : -((-a + 3) / 4); }

/// Bounds, in raw bits of a 32-bit word (2^31 is the format's range).
struct UnitBounds {
  /// |x~| + 4 sigma~ (a state's extent) at most 2^value_bits raw: a quarter of the range, the
  /// room that F x + B u, the innovation and K y need.
  static constexpr int value_bits = 29;
  /// |K~_ij| below 2^gain_bits raw (Q1.31: 1) for a state i whose unit does not set row j's
  /// (refined only while it stays below half that).
  static constexpr int gain_bits = 31;
  /// Off-diagonal |F~_ij| at most 2^coefficient_bits raw (Q1.31: 1, stored as 1 - 2^-31 like
  /// the unit diagonal).
  static constexpr int coefficient_bits = 31;
  /// Diagonal of P~ (and of R~, Q~) at most 2^covariance_bits(N) raw: H P H^T + R sums up to
  /// N^2 such terms with |H~| <= 1, which must stay below a quarter of the range.
  static constexpr int covariance_bits(int n) noexcept {
    int log2n = 0;
    while ((1 << log2n) < n) ++log2n;
    return 29 - 2 * log2n;
  }
  /// Every state's standard deviation is kept near 2^sigma_bits raw in its own unit (within a
  /// factor 2 either way), unless its value needs a coarser unit: all variances then sit near
  /// the top of the covariance range with one covariance exponent, whatever their physical
  /// sizes, and the state words resolve their sigma to 2^-16.
  static constexpr int sigma_bits = 16;
  /// The covariance exponent that puts a sigma of 2^sigma_bits raw at 2^(covariance_bits - 2)
  /// raw: P~ raw = sigma_raw^2 2^(c - F).
  static constexpr int covariance_exponent(int n, int frac_bits) noexcept {
    return covariance_bits(n) - 2 - 2 * sigma_bits + frac_bits;
  }
};

/// The smallest exponent e' at which the standard deviation of a state (variance p_raw at
/// exponent e, covariance exponent c) is at most 2^sigma_bits... as squared bits:
/// sigma_raw^2 = p_raw 2^(F - c) < 2^(L_p + F - c), and 4^(e - e') times that at e'.
/// Returns `none` for a zero variance.
constexpr int sigma_exponent(int e, std::int32_t p_raw, int c, int frac_bits, int sigma_limit_bits,
                             int none) noexcept {
  if (p_raw <= 0) return none;
  const int lp = bit_length(static_cast<std::uint32_t>(p_raw));
  return e + ceil_half(lp + frac_bits - c - 2 * sigma_limit_bits);
}

/// The smallest exponent e' at which a state with stored value x_raw and variance p_raw (at
/// exponent e, covariance exponent c, F fraction bits) has an extent of at most 2^limit_bits
/// raw: |x~| <= 2^(limit-1) and 4 sigma~ <= 2^(limit-1). Returns `none` when both are zero.
///   x:      |x_raw| 2^(e - e') < 2^(L_x + e - e') <= 2^(limit - 1)
///   sigma:  sigma_raw^2 = p_raw 2^(F - c) (P~ = sigma~^2 2^c as values), and at e' it is
///           4^(e - e') times that; 16 sigma_raw^2 <= 2^(2 limit - 2).
constexpr int extent_exponent(int e, std::int32_t x_raw, std::int32_t p_raw, int c, int frac_bits,
                              int limit_bits, int none) noexcept {
  const int lx = bit_length(magnitude32(x_raw));
  const int lp = p_raw > 0 ? bit_length(static_cast<std::uint32_t>(p_raw)) : 0;
  if (lx == 0 && lp == 0) return none;
  int need = none;
  if (lx > 0) need = e + lx - (limit_bits - 1);
  if (lp > 0) {
    const int from_sigma = e + ceil_half(lp + frac_bits - c + 4 - (2 * limit_bits - 2));
    if (from_sigma > need) need = from_sigma;
  }
  return need;
}

} // namespace detail
} // namespace microkf
