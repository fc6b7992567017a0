// Fixed-point divide kernel: raw(a) * 2^F / raw(b), correctly rounded (ties away from zero),
// saturated to int32; division by zero saturates towards the sign of the dividend.
//
// The portable path divides a 64-bit dividend; on ARMv6-M, which has no divide instruction,
// that is a call to __aeabi_ldivmod (~590 cycles measured on the M0+), so the shift-subtract path
// computes the same quotient and remainder one bit per step in 32-bit words. Both paths produce
// the exact quotient and remainder before rounding, hence identical results; the tests run both.
#pragma once

#include <cstdint>

#include "microkf/detail/fixed_raw_result.hpp"

// MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE: 1 on cores without a hardware divider (ARMv6-M).
#ifndef MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE
#if defined(__ARM_ARCH_6M__)
#define MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE 1
#else
#define MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE 0
#endif
#endif

namespace microkf {
namespace detail {

/// What dividing by zero returns: the bound on the dividend's side; 0 / 0 gives 0.
/// Always reported as saturated.
constexpr RawResult fixed_divide_by_zero(bool dividend_negative, bool dividend_zero) noexcept {
  if (dividend_zero) return {0, true};
  return {dividend_negative ? raw_min : raw_max, true};
}

/// Rounds quotient q with remainder r (0 <= r < d) to nearest, ties away from zero:
/// the fraction r/d is >= 1/2 exactly when r >= d - r.
constexpr std::uint64_t round_quotient(std::uint64_t q, std::uint64_t r, std::uint64_t d) noexcept {
  return q + (r >= d - r ? 1u : 0u);
}

/// Portable path: numerator magnitude (a 64-bit word, < 2^63) divided by a 32-bit divisor.
constexpr RawResult fixed_divide_magnitude_portable(std::uint64_t numerator, std::uint32_t divisor,
                                                    bool negative) noexcept {
  const std::uint64_t q = numerator / divisor;
  const std::uint64_t r = numerator % divisor;
  return saturate_signed_magnitude(round_quotient(q, r, divisor), negative);
}

/// Shift-subtract path: restoring long division in 32-bit words. Requires divisor <= 2^31
/// (true for the magnitude of any int32), so the running remainder, < divisor, shifted left by
/// one still fits 32 bits.
constexpr RawResult fixed_divide_magnitude_shift_subtract(std::uint32_t numerator_high,
                                                          std::uint32_t numerator_low,
                                                          std::uint32_t divisor,
                                                          bool negative) noexcept {
  // A quotient of 2^32 or more saturates whatever the rounding; it is exactly the case where
  // the high word alone is not smaller than the divisor.
  if (numerator_high >= divisor) return {negative ? raw_min : raw_max, true};
  std::uint32_t remainder = numerator_high;
  std::uint32_t quotient = 0;
  std::uint32_t low = numerator_low;
  for (int bit = 0; bit < 32; ++bit) {
    remainder = (remainder << 1) | (low >> 31);
    low <<= 1;
    quotient <<= 1;
    if (remainder >= divisor) {
      remainder -= divisor;
      quotient |= 1u;
    }
  }
  return saturate_signed_magnitude(round_quotient(quotient, remainder, divisor), negative);
}

template <int F>
constexpr RawResult fixed_divide_raw_portable(std::int32_t a, std::int32_t b) noexcept {
  const bool negative = (a < 0) != (b < 0);
  if (b == 0) return fixed_divide_by_zero(a < 0, a == 0);
  const std::uint64_t numerator = static_cast<std::uint64_t>(magnitude32(a)) << F;
  return fixed_divide_magnitude_portable(numerator, magnitude32(b), negative);
}

template <int F>
constexpr RawResult fixed_divide_raw_shift_subtract(std::int32_t a, std::int32_t b) noexcept {
  static_assert(F >= 1 && F <= 31, "fraction bits out of range");
  const bool negative = (a < 0) != (b < 0);
  if (b == 0) return fixed_divide_by_zero(a < 0, a == 0);
  const std::uint32_t m = magnitude32(a);
  // |a| * 2^F as two words, without a 64-bit shift.
  const std::uint32_t high = m >> (32 - F);
  const std::uint32_t low = m << F;
  return fixed_divide_magnitude_shift_subtract(high, low, magnitude32(b), negative);
}

template <int F>
constexpr RawResult fixed_divide_raw(std::int32_t a, std::int32_t b) noexcept {
#if MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE
  return fixed_divide_raw_shift_subtract<F>(a, b);
#else
  return fixed_divide_raw_portable<F>(a, b);
#endif
}

/// 1 / x: 2^(2F) / raw(b), rounded and saturated like a divide (1 itself need not be
/// representable: in Q1.31 the reciprocal of -1 is exactly -1 and every other one saturates).
template <int F>
constexpr RawResult fixed_reciprocal_raw_portable(std::int32_t b) noexcept {
  if (b == 0) return fixed_divide_by_zero(false, false);
  return fixed_divide_magnitude_portable(std::uint64_t{1} << (2 * F), magnitude32(b), b < 0);
}

template <int F>
constexpr RawResult fixed_reciprocal_raw_shift_subtract(std::int32_t b) noexcept {
  static_assert(F >= 1 && F <= 31, "fraction bits out of range");
  if (b == 0) return fixed_divide_by_zero(false, false);
  if constexpr (2 * F >= 32) {
    return fixed_divide_magnitude_shift_subtract(1u << (2 * F - 32), 0u, magnitude32(b), b < 0);
  } else {
    return fixed_divide_magnitude_shift_subtract(0u, 1u << (2 * F), magnitude32(b), b < 0);
  }
}

template <int F>
constexpr RawResult fixed_reciprocal_raw(std::int32_t b) noexcept {
#if MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE
  return fixed_reciprocal_raw_shift_subtract<F>(b);
#else
  return fixed_reciprocal_raw_portable<F>(b);
#endif
}

} // namespace detail
} // namespace microkf
