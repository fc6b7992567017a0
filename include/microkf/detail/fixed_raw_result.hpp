// A raw fixed-point result and whether producing it saturated.
//
// The arithmetic kernels in detail/ are pure functions of raw int32 words: they return the
// saturated word together with the fact that it saturated, and leave raising the sticky flag
// to the Fixed class. That keeps them usable in constant expressions and testable in isolation.
#pragma once

#include <cstdint>

namespace microkf {
namespace detail {

struct RawResult {
  std::int32_t raw;
  bool saturated;
};

inline constexpr std::int32_t raw_max = INT32_MAX;
inline constexpr std::int32_t raw_min = INT32_MIN;

/// Clamps an exact 64-bit value to int32.
constexpr RawResult saturate_int64(std::int64_t v) noexcept {
  if (v > raw_max) return {raw_max, true};
  if (v < raw_min) return {raw_min, true};
  return {static_cast<std::int32_t>(v), false};
}

/// Applies a sign to a magnitude and clamps: a negative result may reach 2^31 in magnitude
/// (INT32_MIN), a positive one only 2^31 - 1.
constexpr RawResult saturate_signed_magnitude(std::uint64_t magnitude, bool negative) noexcept {
  if (negative) {
    if (magnitude > 0x80000000u) return {raw_min, true};
    // -(magnitude) computed in unsigned arithmetic, then reinterpreted: exact for 2^31 too.
    return {static_cast<std::int32_t>(static_cast<std::uint32_t>(0u - static_cast<std::uint32_t>(magnitude))),
            false};
  }
  if (magnitude > 0x7FFFFFFFu) return {raw_max, true};
  return {static_cast<std::int32_t>(magnitude), false};
}

/// |v| as an unsigned word; exact for INT32_MIN (2^31).
constexpr std::uint32_t magnitude32(std::int32_t v) noexcept {
  return v < 0 ? 0u - static_cast<std::uint32_t>(v) : static_cast<std::uint32_t>(v);
}

/// round(magnitude / 2^Shift), ties away from zero (the caller applies the sign afterwards,
/// which makes the rounding symmetric: (-a) * b == -(a * b) bit for bit).
template <int Shift>
constexpr std::uint64_t round_shift_half_away(std::uint64_t magnitude) noexcept {
  static_assert(Shift >= 1 && Shift <= 63, "shift out of range");
  return (magnitude + (std::uint64_t{1} << (Shift - 1))) >> Shift;
}

} // namespace detail
} // namespace microkf
