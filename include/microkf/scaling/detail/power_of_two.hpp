// Integer kernels of the power-of-two units (scaling/): changes of unit on raw fixed-point
// words, and physical constants kept as normalised mantissas so that they can be re-expressed
// in any unit by one shift.
//
// Why a normalised mantissa. A model constant (an entry of F, B, Q, H, R) is converted from
// double once, at set-up, into m * 2^E with |m| in [2^30, 2^31) (31 significant bits). Its
// stored word in any unit is then round(m * 2^(E + F - unit)): one integer shift and one
// rounding, however often the unit changes, so a unit schedule never accumulates rounding in
// the model and never needs floating point on the target.
#pragma once

#include "microkf/detail/fixed_raw_result.hpp"

#include <cmath>
#include <cstdint>

namespace microkf {
namespace detail {

/// Number of significant bits of v (0 for 0): v < 2^bit_length(v). GCC and Clang count
/// leading zeros (one instruction on hosts; a short library routine on the Cortex-M0+, which
/// has no CLZ); elsewhere a binary search on the 64-bit word.
constexpr int bit_length(std::uint64_t v) noexcept {
#if defined(__GNUC__) || defined(__clang__)
  return v == 0 ? 0 : 64 - __builtin_clzll(v);
#else
  int n = 0;
  if (v >= (std::uint64_t{1} << 32)) { v >>= 32; n += 32; }
  if (v >= (std::uint64_t{1} << 16)) { v >>= 16; n += 16; }
  if (v >= (std::uint64_t{1} << 8)) { v >>= 8; n += 8; }
  if (v >= (std::uint64_t{1} << 4)) { v >>= 4; n += 4; }
  if (v >= (std::uint64_t{1} << 2)) { v >>= 2; n += 2; }
  if (v >= (std::uint64_t{1} << 1)) { v >>= 1; n += 1; }
  return n + static_cast<int>(v);
#endif
}

/// |v| as a 64-bit magnitude (exact for INT64_MIN + 1 and above; the callers stay far inside).
constexpr std::uint64_t magnitude64(std::int64_t v) noexcept {
  return v < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
}

/// magnitude * 2^shift for shift >= 0 (saturating to 2^63 when bits would be lost), or
/// round(magnitude / 2^-shift), ties away from zero, for shift < 0.
constexpr std::uint64_t shift_magnitude(std::uint64_t magnitude, int shift) noexcept {
  if (magnitude == 0) return 0;
  if (shift >= 0) {
    // bit_length(magnitude) + shift > 63, without counting the bits
    if (shift >= 63 || magnitude > (~std::uint64_t{0} >> 1 >> shift)) return std::uint64_t{1} << 63;
    return magnitude << shift;
  }
  const int right = -shift;
  if (right > 64) return 0;
  if (right == 64) return magnitude >= (std::uint64_t{1} << 63) ? 1 : 0;
  return (magnitude >> right) + ((magnitude >> (right - 1)) & 1u);
}

/// A raw word times 2^shift, rounded to nearest with ties away from zero when shift < 0 (the
/// rounding of Fixed's multiply, so it is odd-symmetric), saturated when it does not fit.
/// Refining a unit (shift > 0) is exact unless it saturates.
constexpr RawResult shift_raw(std::int32_t raw, int shift) noexcept {
  if (shift == 0) return {raw, false};
  return saturate_signed_magnitude(shift_magnitude(magnitude32(raw), shift), raw < 0);
}

/// The same on a 64-bit accumulator word (the noise accumulator's extended words); saturates
/// at +-(2^62) so that one more add cannot overflow.
constexpr std::int64_t shift_wide(std::int64_t v, int shift, bool& saturated) noexcept {
  if (shift == 0 || v == 0) return v;
  constexpr std::uint64_t top = std::uint64_t{1} << 62;
  std::uint64_t m = shift_magnitude(magnitude64(v), shift);
  if (m > top) {
    m = top;
    saturated = true;
  }
  const auto s = static_cast<std::int64_t>(m);
  return v < 0 ? -s : s;
}

/// A physical constant as m * 2^exponent, |m| in [2^30, 2^31) or m == 0 (the constant is
/// rounded once, to 31 significant bits, when it is made).
struct Normalised {
  std::int32_t mantissa = 0;
  int exponent = 0;

  /// Set-up only (uses frexp). NaN and infinities are not constants: they give `valid = false`.
  static Normalised from_double(double v, bool* valid = nullptr) noexcept {
    Normalised n;
    if (!std::isfinite(v)) {
      if (valid) *valid = false;
      return n;
    }
    if (valid) *valid = true;
    if (v == 0.0) return n;
    int e = 0;
    const double f = std::frexp(v, &e);  // v = f 2^e, |f| in [0.5, 1)
    double m = std::ldexp(f, 31);         // |m| in [2^30, 2^31)
    m = m >= 0 ? std::floor(m + 0.5) : -std::floor(-m + 0.5);
    if (m >= 2147483648.0 || m <= -2147483648.0) {  // rounded up to 2^31: renormalise
      m = m > 0 ? 1073741824.0 : -1073741824.0;
      ++e;
    }
    n.mantissa = static_cast<std::int32_t>(m);
    n.exponent = e - 31;
    return n;
  }

  bool is_zero() const noexcept { return mantissa == 0; }
  /// floor(log2 |value|) (the value lies in [2^l, 2^(l+1))); meaningless for zero.
  int log2_floor() const noexcept { return exponent + 30; }

  /// The raw word of value * 2^-unit in a format with FracBits fraction bits: one rounding.
  /// An exact result one ulp beyond the positive bound (1 in Q1.31, e.g. F's unit diagonal) is
  /// stored as the bound without counting as saturation: a relative error of 2^-31.
  template <int FracBits>
  RawResult to_raw(int unit) const noexcept {
    const int shift = exponent + FracBits - unit;
    const std::uint64_t m = shift_magnitude(magnitude32(mantissa), shift);
    if (mantissa > 0 && m == 0x80000000u) return {raw_max, false};
    return saturate_signed_magnitude(m, mantissa < 0);
  }

  /// value * 2^(FracBits + 32 - unit) as a 64-bit word (the noise accumulator's extended
  /// resolution: 32 bits below the format's ulp). Saturates at 2^62.
  template <int FracBits>
  std::int64_t to_wide(int unit, bool& saturated) const noexcept {
    return shift_wide(mantissa, exponent + FracBits + 32 - unit, saturated);
  }

  double to_double() const noexcept { return std::ldexp(static_cast<double>(mantissa), exponent); }
};

/// ceil(log2 |v|) of a positive constant: the smallest k with |v| <= 2^k.
inline int log2_ceil(const Normalised& n) noexcept {
  const std::uint32_t m = magnitude32(n.mantissa);
  return n.exponent + 31 - (m == 0x40000000u ? 1 : 0);
}

} // namespace detail
} // namespace microkf
