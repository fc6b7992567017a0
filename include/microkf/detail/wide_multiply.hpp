// The unsigned 32 x 32 -> 64-bit product under every fixed-point multiply.
//
// ARMv6-M (Cortex-M0/M0+) has MULS, which returns only the low 32 bits of a product; there is
// no UMULL. A C++ `uint64_t(a) * b` therefore becomes a call to the run-time library's 64 x 64
// multiply (__aeabi_lmul, about 75 cycles on the M0+), while four 16 x 16 partial products
// written out here cost about 27. Both algorithms are plain C++: the host test suite runs the
// partial-product version too and compares it bit for bit with the native one.
#pragma once

#include <cstdint>

// MICROKF_FIXED_PARTIAL_PRODUCTS selects the partial-product multiply. Defaults to 1 on
// ARMv6-M, 0 elsewhere (where a 32 x 32 -> 64 multiply is one instruction). May be predefined.
#ifndef MICROKF_FIXED_PARTIAL_PRODUCTS
#if defined(__ARM_ARCH_6M__)
#define MICROKF_FIXED_PARTIAL_PRODUCTS 1
#else
#define MICROKF_FIXED_PARTIAL_PRODUCTS 0
#endif
#endif

namespace microkf {
namespace detail {

/// a * b through the compiler's 64-bit multiply (one instruction on most 32/64-bit cores).
constexpr std::uint64_t umul32_wide_native(std::uint32_t a, std::uint32_t b) noexcept {
  return static_cast<std::uint64_t>(a) * b;
}

/// a * b from four 16 x 16 -> 32 products, each of which fits one MULS:
///   a * b = ah*bh * 2^32 + (ah*bl + al*bh) * 2^16 + al*bl,   a = ah*2^16 + al, b = bh*2^16 + bl.
/// The two middle products are added in 32 bits with their carry kept explicitly, so no step
/// needs a 64-bit multiply; assembling the result from two 32-bit words costs no multiply either.
constexpr std::uint64_t umul32_wide_partial16(std::uint32_t a, std::uint32_t b) noexcept {
  const std::uint32_t al = a & 0xFFFFu, ah = a >> 16;
  const std::uint32_t bl = b & 0xFFFFu, bh = b >> 16;
  const std::uint32_t low = al * bl;
  const std::uint32_t cross1 = ah * bl;
  const std::uint32_t cross2 = al * bh;
  std::uint32_t high = ah * bh;
  const std::uint32_t cross = cross1 + cross2;          // may wrap: the carry is worth 2^48
  if (cross < cross1) high += 0x10000u;
  const std::uint32_t cross_low = cross << 16;
  const std::uint32_t result_low = low + cross_low;     // may wrap: the carry is worth 2^32
  if (result_low < low) high += 1u;
  high += cross >> 16;
  return (static_cast<std::uint64_t>(high) << 32) | result_low;
}

/// The product the fixed-point code uses on this target.
constexpr std::uint64_t umul32_wide(std::uint32_t a, std::uint32_t b) noexcept {
#if MICROKF_FIXED_PARTIAL_PRODUCTS
  return umul32_wide_partial16(a, b);
#else
  return umul32_wide_native(a, b);
#endif
}

/// High word of a * b, rounded to nearest (ties up): (a*b + 2^31) >> 32. Never overflows,
/// since a*b <= (2^32-1)^2 leaves the high word at most 2^32-2.
constexpr std::uint32_t umul32_high_rounded(std::uint32_t a, std::uint32_t b) noexcept {
  const std::uint64_t p = umul32_wide(a, b);
  return static_cast<std::uint32_t>(p >> 32) + (static_cast<std::uint32_t>(p) >> 31);
}

} // namespace detail
} // namespace microkf
