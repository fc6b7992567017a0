// Fixed-point multiply kernel: raw(a) * raw(b) / 2^F, rounded to nearest, ties away from zero,
// saturated to int32.
//
// Two implementations with identical results: the portable one forms the signed 64-bit product
// directly; the ARMv6-M one forms the magnitude from 16 x 16 partial products
// (detail/wide_multiply.hpp) so that no 64-bit library multiply is called. fixed_multiply_raw
// picks one per target; the tests run both everywhere.
#pragma once

#include <cstdint>

#include "microkf/detail/fixed_raw_result.hpp"
#include "microkf/detail/wide_multiply.hpp"

namespace microkf {
namespace detail {

/// Portable path: |a*b| <= 2^62, so the exact product always fits int64 and, after the rounding
/// increment (< 2^31), uint64.
template <int F>
constexpr RawResult fixed_multiply_raw_portable(std::int32_t a, std::int32_t b) noexcept {
  const std::int64_t product = static_cast<std::int64_t>(a) * b;
  const bool negative = product < 0;
  const std::uint64_t magnitude =
      negative ? 0u - static_cast<std::uint64_t>(product) : static_cast<std::uint64_t>(product);
  return saturate_signed_magnitude(round_shift_half_away<F>(magnitude), negative);
}

/// ARMv6-M path: sign and magnitudes separately, magnitude product from partial products.
template <int F>
constexpr RawResult fixed_multiply_raw_partial16(std::int32_t a, std::int32_t b) noexcept {
  const bool negative = (a < 0) != (b < 0);
  const std::uint64_t magnitude = umul32_wide_partial16(magnitude32(a), magnitude32(b));
  // A zero product is never negative: 0 * -x must give raw 0, which it does (-0 == 0 in
  // two's complement), and it cannot saturate.
  return saturate_signed_magnitude(round_shift_half_away<F>(magnitude), negative);
}

template <int F>
constexpr RawResult fixed_multiply_raw(std::int32_t a, std::int32_t b) noexcept {
#if MICROKF_FIXED_PARTIAL_PRODUCTS
  return fixed_multiply_raw_partial16<F>(a, b);
#else
  return fixed_multiply_raw_portable<F>(a, b);
#endif
}

} // namespace detail
} // namespace microkf
