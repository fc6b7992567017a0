// sin, cos and atan2 of Fixed<I, F> in integer arithmetic only (detail/binary_angle.hpp).
//
// Angle units: radians when the format holds pi (IntBits >= 3, e.g. q16_16); otherwise
// (IntBits < 3, e.g. q1_31) the angle divided by pi, so x in [-1, 1) means x * pi rad and
// atan2 returns angle / pi. ScalarTraits<Fixed>::angles_pi_scaled tells which.
//
// Accuracy (measured over the whole domain by tests/test_fixed_trig.cpp, see docs/fixed_point.md):
// the result is the exact value rounded to the format plus an internal error of a few 2^-32, so
// q16_16 stays within 0.51 ulp (7.8e-6, well inside 1e-4), q1_31 within 2 ulp.
// These functions never raise the overflow flag: the only values outside the range are
// cos(0) = 1 and atan2(0, -x) = 1 (pi) in pi-scaled formats, returned as max() = 1 - 2^-F,
// an error of 1 ulp that is part of the stated bound rather than a saturation.
#pragma once

#include <cstdint>

#include "microkf/detail/binary_angle.hpp"
#include "microkf/detail/fixed_raw_result.hpp"
#include "microkf/detail/wide_multiply.hpp"
#include "microkf/scalar/fixed.hpp"

namespace microkf {
namespace detail {

/// round(2^64 / (2 pi)): turns per radian, scaled so that turns-per-raw-unit keeps 64 - F bits.
inline constexpr std::uint64_t inv_two_pi_q64 = 2935890503282001226u;
/// round(2 pi * 2^28): radians per turn in Q3.28.
inline constexpr std::uint32_t two_pi_q28 = 1686629713u;

/// Binary angle (2^-32 turn) of a fixed-point angle.
template <int I, int F>
constexpr std::uint32_t fixed_binary_angle(Fixed<I, F> x) noexcept {
  const auto raw = static_cast<std::uint32_t>(x.raw());
  if constexpr (I < 3) {
    // x * pi rad = x / 2 turn = raw * 2^(31 - F) units; the word wraps exactly like the angle.
    return raw << (31 - F);
  } else {
    // raw * 2^-F rad = raw * C units with C = 2^(32-F) / (2 pi); keep C with 32 more bits
    // (C_fix = C * 2^32) and take bits 32..63 of the 64-bit product modulo 2^64, rounded.
    // Modulo 2^64, int64(raw) * C_fix = u * C_fix - [raw < 0] * 2^32 * C_fix, u = raw as uint32.
    constexpr std::uint64_t c_fix = (inv_two_pi_q64 + (std::uint64_t{1} << (F - 1))) >> F;
    constexpr auto c_low = static_cast<std::uint32_t>(c_fix);
    constexpr auto c_high = static_cast<std::uint32_t>(c_fix >> 32);
    const std::uint64_t low_product = umul32_wide(raw, c_low);
    std::uint32_t phase = static_cast<std::uint32_t>(low_product >> 32) + raw * c_high;
    if (x.raw() < 0) phase -= c_low;
    return phase + (static_cast<std::uint32_t>(low_product) >> 31);  // round to nearest
  }
}

/// A Q0.32 sign-magnitude value in [-1, 1] rounded to the format; +1 in a format without it
/// becomes max() (part of the accuracy bound, not a saturation).
template <int I, int F>
constexpr Fixed<I, F> fixed_from_unit(UnitValue v) noexcept {
  const std::uint64_t magnitude = round_shift_half_away<32 - F>(v.magnitude);
  const RawResult r = saturate_signed_magnitude(magnitude, v.negative);
  return Fixed<I, F>::from_raw(r.raw);
}

} // namespace detail

/// sin(x): x in radians, or x * pi rad in pi-scaled formats (q1_31).
template <int I, int F>
constexpr Fixed<I, F> sin(Fixed<I, F> x) noexcept {
  return detail::fixed_from_unit<I, F>(detail::sin_binary_angle(detail::fixed_binary_angle(x)));
}

/// cos(x): x in radians, or x * pi rad in pi-scaled formats (q1_31).
template <int I, int F>
constexpr Fixed<I, F> cos(Fixed<I, F> x) noexcept {
  return detail::fixed_from_unit<I, F>(detail::cos_binary_angle(detail::fixed_binary_angle(x)));
}

/// atan2(y, x) in [-pi, pi] (radians), or in [-1, 1] as angle / pi (pi-scaled formats, where
/// +pi is returned as max()). atan2(0, 0) = 0, like std::atan2(+0, +0).
template <int I, int F>
constexpr Fixed<I, F> atan2(Fixed<I, F> y, Fixed<I, F> x) noexcept {
  const std::int64_t turns = detail::atan2_turns_q62(y.raw(), x.raw());  // 2^-62 turn
  const bool negative = turns < 0;
  const std::uint64_t magnitude = negative ? 0u - static_cast<std::uint64_t>(turns)
                                           : static_cast<std::uint64_t>(turns);
  if constexpr (I < 3) {
    // angle / pi = turns * 2: raw = turns * 2 * 2^F / 2^62.
    const std::uint64_t raw = detail::round_shift_half_away<61 - F>(magnitude);
    return Fixed<I, F>::from_raw(detail::saturate_signed_magnitude(raw, negative).raw);
  } else {
    // radians = turns * 2 pi: first to 2^-31 turn (<= 2^30 for a half turn), then times
    // 2 pi in Q3.28: raw = turns31 * two_pi_q28 / 2^(59 - F), one 32 x 32 product.
    const auto turns31 = static_cast<std::uint32_t>(detail::round_shift_half_away<31>(magnitude));
    const std::uint64_t product = detail::umul32_wide(turns31, detail::two_pi_q28);
    const std::uint64_t raw = detail::round_shift_half_away<59 - F>(product);
    return Fixed<I, F>::make(detail::saturate_signed_magnitude(raw, negative));
  }
}

} // namespace microkf
