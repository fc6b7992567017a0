// Integer-only sine and arctangent on binary angles.
//
// A binary angle is a uint32 phase in units of 2^-32 turn: wrap-around of the word is exactly
// the periodicity of the angle, so range reduction is free once an angle is in this form.
// Fixed-point trig (scalar/fixed_trig.hpp) converts to and from these units.
//
// sine: octant reduction to theta in [0, pi/4], then Taylor polynomials of sin and cos in
// u = theta / (pi/4), evaluated by Horner's rule in unsigned Q0.32 with rounded 32 x 32 high
// products. Truncation errors: sin after the u^11 term, (pi/4)^13/13! = 6.9e-12; cos after the
// u^12 term, (pi/4)^14/14! = 3.9e-13; both far below the 2^-32 = 2.3e-10 of the arithmetic.
// Every Horner partial sum stays positive (each coefficient dominates the next), so the whole
// evaluation is unsigned.
//
// arctangent: CORDIC in vectoring mode (rotate (x, y) onto the x axis by +-atan(2^-i),
// accumulating the angle) on int64 coordinates normalised to about 2^60, so shift truncation
// costs nothing at 32-bit output precision; 34 steps leave at most atan(2^-33) = 1.2e-10 rad.
// Angles accumulate in units of 2^-62 turn.
#pragma once

#include <cstdint>

#include "microkf/detail/wide_multiply.hpp"

namespace microkf {
namespace detail {

/// round(c_k * 2^32), c_k = (pi/4)^(2k+1) / (2k+1)!, k = 0..5: sin(theta) = u * sum (-1)^k c_k u^2k.
inline constexpr std::uint32_t sin_coefficients_q32[6] = {3373259426u, 346799334u, 10696163u,
                                                         157094u,     1346u,      8u};
/// round(d_k * 2^32), d_k = (pi/4)^(2k) / (2k)!, k = 1..6: cos(theta) = 1 - sum (-1)^(k+1) d_k u^2k.
inline constexpr std::uint32_t cos_coefficients_q32[6] = {1324675879u, 68093890u, 1400124u,
                                                         15423u,      106u,      0u};
/// round(sqrt(1/2) * 2^32): sin and cos of pi/4, the one octant point where u = 1 has no Q0.32 form.
inline constexpr std::uint32_t sqrt_half_q32 = 3037000500u;

/// A value in [-1, 1] as sign and magnitude in Q0.32 (magnitude up to 2^32, so 1 is exact).
struct UnitValue {
  std::uint64_t magnitude = sqrt_half_q32;
  bool negative;
};

/// sin(u * pi/4) or cos(u * pi/4) in Q0.32 for u in [0, 1) given in Q0.32.
constexpr std::uint64_t sin_octant_q32(std::uint32_t u) noexcept {
  const std::uint32_t v = umul32_high_rounded(u, u);
  std::uint32_t p = sin_coefficients_q32[5];
  for (int k = 4; k >= 0; --k) p = sin_coefficients_q32[k] - umul32_high_rounded(v, p);
  return umul32_high_rounded(u, p);
}
constexpr std::uint64_t cos_octant_q32(std::uint32_t u) noexcept {
  const std::uint32_t v = umul32_high_rounded(u, u);
  std::uint32_t q = cos_coefficients_q32[5];
  for (int k = 4; k >= 0; --k) q = cos_coefficients_q32[k] - umul32_high_rounded(v, q);
  return (std::uint64_t{1} << 32) - umul32_high_rounded(v, q);
}

/// sin(2 pi phase / 2^32).
constexpr UnitValue sin_binary_angle(std::uint32_t phase) noexcept {
  const std::uint32_t octant = phase >> 29;
  std::uint32_t within = phase & 0x1FFFFFFFu;  // position inside the octant, 2^29 = pi/4
  // Odd octants run backwards: theta is the distance to the octant's far end.
  if (octant & 1u) within = 0x20000000u - within;
  const bool negative = octant >= 4;
  // Octants 1, 2, 5, 6 lie nearer the y axis: there sin(phase) = +-cos(theta).
  const bool use_cos = ((octant + 1u) >> 1) & 1u;
  std::uint64_t magnitude = sqrt_half_q32;
  if (within != 0x20000000u) {  // else theta = pi/4 exactly
    const std::uint32_t u = within << 3;  // theta / (pi/4) in Q0.32
    magnitude = use_cos ? cos_octant_q32(u) : sin_octant_q32(u);
  }
  return {magnitude, negative && magnitude != 0};
}

/// cos(2 pi phase / 2^32) = sin of the phase a quarter turn on (exact in binary angles).
constexpr UnitValue cos_binary_angle(std::uint32_t phase) noexcept {
  return sin_binary_angle(phase + 0x40000000u);
}

/// round(atan(2^-i) / (2 pi) * 2^62), i = 0..33.
inline constexpr std::int64_t cordic_atan_turns_q62[34] = {
    576460752303423488, 340304653033718298, 179807632645220259, 91273161881380487,
    45813697873323707,  22929182573009054,  11467389120678282,  5734044481687724,
    2867065987018958,   1433538461969102,   716769914547871,    358385042719534,
    179192532040472,    89596267355325,     44798133844548,     22399066943135,
    11199533474175,     5599766737413,      2799883368747,      1399941684379,
    699970842190,       349985421095,       174992710548,       87496355274,
    43748177637,        21874088818,        10937044409,        5468522205,
    2734261102,         1367130551,         683565276,          341782638,
    170891319,          85445659};

inline constexpr std::int64_t half_turn_q62 = std::int64_t{1} << 61;

/// atan2(y, x) in units of 2^-62 turn, in [-2^61, 2^61] (i.e. [-pi, pi]); atan2(0, 0) = 0.
constexpr std::int64_t atan2_turns_q62(std::int32_t y, std::int32_t x) noexcept {
  if (x == 0 && y == 0) return 0;
  std::int64_t cx = x, cy = y, angle = 0;
  // Fold the left half-plane onto the right one: rotating by a half turn negates both axes.
  if (cx < 0) {
    cx = -cx;
    cy = -cy;
    angle = y >= 0 ? half_turn_q62 : -half_turn_q62;
  }
  // Normalise so the larger coordinate has its top bit at 2^60 or 2^61: the CORDIC gain 1.647
  // times sqrt(2) then stays below 2^63.
  std::uint64_t larger = static_cast<std::uint64_t>(cx) > static_cast<std::uint64_t>(cy < 0 ? -cy : cy)
                             ? static_cast<std::uint64_t>(cx)
                             : static_cast<std::uint64_t>(cy < 0 ? -cy : cy);
  int shift = 0;
  for (int step = 32; step >= 1; step >>= 1) {
    if (larger < (std::uint64_t{1} << (61 - step))) {  // i.e. larger * 2^step < 2^61, no wrap
      larger <<= step;
      shift += step;
    }
  }
  // Left shift in unsigned arithmetic: shifting a negative value is not defined before C++20.
  cx = static_cast<std::int64_t>(static_cast<std::uint64_t>(cx) << shift);
  cy = static_cast<std::int64_t>(static_cast<std::uint64_t>(cy) << shift);
  for (int i = 0; i < 34; ++i) {
    const std::int64_t dx = cx >> i;  // arithmetic shift (GCC, Clang, and C++20 guarantee it)
    const std::int64_t dy = cy >> i;
    if (cy > 0) {
      cx += dy;
      cy -= dx;
      angle += cordic_atan_turns_q62[i];
    } else {
      cx -= dy;
      cy += dx;
      angle -= cordic_atan_turns_q62[i];
    }
  }
  return angle;
}

} // namespace detail
} // namespace microkf
