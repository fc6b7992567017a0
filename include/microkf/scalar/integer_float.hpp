// IntegerFloat: binary floating point done in integer arithmetic only, for user model code on
// cores without an FPU (the Cortex-M0+).
//
// Why. The scaled fixed-point filters keep their words in power-of-two units that move with the
// uncertainty, but a user's model (EKF process and measurement functions written in physical
// units, templated on a scalar S) has intermediate values spread over far more binades than one
// 32-bit word holds. IntegerFloat evaluates such a model with a 31-bit significand and an int
// exponent, from 32 x 32 -> 64 integer products, the 64-bit integer divide, shifts and the
// integer kernels of the fixed-point types, so that firmware links no soft-float routine
// (__aeabi_d*, __aeabi_f*) and no libm. The filter then moves each result into its word with
// to_raw<F>(unit), exactly as it does a model constant: IntegerFloat is the representation of
// detail::Normalised (scaling/detail/power_of_two.hpp) with arithmetic on it.
//
// Representation. value = mantissa() * 2^exponent(), mantissa an int32 with |mantissa| in
// [2^30, 2^31), or mantissa == 0 with exponent == 0 for zero (Normalised's zero; there is no -0).
// Every value has exactly one representation, so == compares the two words.
// Range: exponent in [min_exponent, max_exponent] = [-2^20, 2^20], i.e. magnitudes from
// 2^(30 - 2^20) up to (2^31 - 1) * 2^(2^20). That is far beyond any physical model, and narrow
// enough that no exponent sum or difference inside the arithmetic can overflow an int (the
// exponent arguments of from_word, from_wide and to_raw are clamped to +-2^22 first).
// There is no NaN and no infinity:
//   - a result beyond the range saturates to +-max() and raises the sticky overflow flag
//     (scalar/overflow_flag.hpp), so a filter step that evaluates the model can report
//     Status::saturated;
//   - a result below the smallest magnitude flushes to zero without the flag (as Fixed rounds a
//     product below its resolution to 0);
//   - x / 0 gives max() for x > 0, -max() for x < 0 and 0 for x == 0, and raises the flag;
//   - sqrt(x) for x < 0 gives 0 and raises the flag;
//   - sin/cos of |x| >= 2^126 (beyond the stored bits of 1/(2 pi)) give 0 and 1 and raise it.
// Nothing else raises the flag; to_raw reports its saturation in the RawResult instead, like
// the detail/ kernels, and leaves the flag to the caller.
//
// Rounding. + - * / and sqrt return the exact result rounded to 31 significant bits, to nearest
// with ties away from zero (the rounding of Fixed's multiply and of Normalised; odd-symmetric,
// so (-a) * b == -(a * b) bit for bit). Their relative error is therefore at most 2^-31 (half a
// unit in the last place of a mantissa >= 2^30), one ulp (2^-30) being the design target. Add
// and subtract are exact whenever the exact result has 31 significant bits or fewer: x - x == 0,
// and (a + b) - a == b when a + b is representable. Comparisons and negation are exact.
//
// Math found by argument-dependent lookup (generic code writes `using std::sin; sin(x)`):
// abs, sqrt, sin, cos, sin_cos (one argument reduction for both), atan2, ldexp (exact scaling by
// 2^n). Angles are radians.
//   sin, cos: x / (2 pi) modulo one turn is formed in integers as a 32-bit binary angle from a
//     192-bit table of 1/(2 pi) (the bits a product with a 31-bit mantissa needs, for
//     |x| < 2^126), then evaluated by the binary-angle kernels of Fixed's trig
//     (detail/binary_angle.hpp). Absolute error <= 2^-28 for |x| < 2^126: the binary angle is
//     within 7.3e-10 rad of the exact one whatever |x|, plus the kernel's few 2^-32 and the final
//     rounding (2^-32); measured 1.13e-9 (2^-29.7), the same below and above |x| = 2^20 and at
//     the quadrant edges. For |x| < 2^-10 the Taylor polynomials x - x^3/6 and 1 - x^2/2 are
//     used instead, so sin keeps its relative accuracy for small angles (bound 2^-30, measured
//     2^-31.05).
//   atan2(y, x): the binary-angle CORDIC kernel on the two mantissas brought to a common
//     exponent. Absolute error <= 2^-28 rad; measured 1.43e-9 (2^-29.4, near +-pi, where half
//     an ulp of the result is 2^-30). atan2(0, 0) = 0; atan2(0, x) is 0 for x > 0 and pi for
//     x < 0, atan2(y, 0) = +-pi/2 (pi and pi/2 rounded to 31 bits), exactly.
// + - * / sqrt measured at most 0.99999 * 2^-31 relative. The bounds are REQUIREd by
// tests/test_integer_float.cpp (4000 operands per case); the figures above are its maxima with
// the operand count raised to 10^6.
//
// Conversions: from int (constexpr; exact for every 32-bit integer, wider ones rounded),
// from_word(word, e) = word * 2^e exactly (a Fixed<I, F> word in unit 2^u enters as
// from_word(raw, u - F)), from_wide (a 64-bit word, rounded), from_normalised / to_normalised
// (exact), to_raw<F>(unit) (Normalised::to_raw's contract), from_double and to_double.
// from_double and to_double are the only functions that use floating point: set-up and host
// read-back. from_double is constexpr, so a model constant written
// `constexpr IntegerFloat g = IntegerFloat::from_double(9.80665);` is folded by the compiler and
// costs the target nothing. There is deliberately no constructor from double: S(0.5) in model
// code would be a soft-float conversion at run time on the target.
//
// Traits. Eigen::NumTraits<IntegerFloat> (matrices: sums, products, transposes, eval) and
// std::numeric_limits<IntegerFloat> are specialised below, and so is microkf::ScalarTraits, for
// generic code, Counted<IntegerFloat> and microkf::to_double. IntegerFloat is a scalar for
// user models, not for the filters themselves (they build constants with T(double)), so
// ScalarTraits says is_floating_point = false (no IEEE semantics, no <cmath>) and
// is_fixed_point = false (its resolution is relative, like a float's, not absolute).
//
// Cost on ARMv6-M: a multiply is one partial-product 32 x 32 -> 64 multiply
// (detail/wide_multiply.hpp) and a normalisation; a divide is one 64-bit integer division
// (__aeabi_uldivmod); bit counting calls the integer routine __clzdi2 (no CLZ on the M0+).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "microkf/detail/binary_angle.hpp"
#include "microkf/detail/fixed_raw_result.hpp"
#include "microkf/detail/integer_sqrt.hpp"
#include "microkf/detail/wide_multiply.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/scalar/traits.hpp"
#include "microkf/scaling/detail/power_of_two.hpp"

namespace microkf {
namespace detail {

inline constexpr int integer_float_max_exponent = 1 << 20;
inline constexpr int integer_float_min_exponent = -(1 << 20);
/// Exponent arguments from outside (from_word, from_wide, to_raw's unit) are clamped to +-2^22
/// first: nothing that far out is representable, and every sum formed below stays inside an int.
inline constexpr int integer_float_argument_limit = 1 << 22;

constexpr int clamp_exponent_argument(int e) noexcept {
  return e > integer_float_argument_limit    ? integer_float_argument_limit
         : e < -integer_float_argument_limit ? -integer_float_argument_limit
                                             : e;
}

/// A rounded IntegerFloat before the flag rule: its words and whether it saturated.
struct IntegerFloatParts {
  std::int32_t mantissa;
  int exponent;
  bool saturated;
};

/// +-magnitude * 2^exponent rounded to 31 significant bits, to nearest, ties away from zero;
/// saturated beyond the range, zero below it. |exponent| must stay below about 2^30 (every
/// caller passes at most 2^23).
constexpr IntegerFloatParts integer_float_round(bool negative, std::uint64_t magnitude, int exponent) noexcept {
  if (magnitude == 0) return {0, 0, false};
  // One shift brings the top bit to 2^30: exact to the left, rounded half away to the right
  // (shift_magnitude). Only a right shift that rounds up from 2^31 - 1/2 can reach 2^31.
  const int shift = 31 - bit_length(magnitude);
  // (shift_magnitude's two cases, without its saturation test: the left shift cannot overflow)
  std::uint64_t m = shift >= 0 ? magnitude << shift
                               : (magnitude >> -shift) + ((magnitude >> (-shift - 1)) & 1u);
  exponent -= shift;
  if (m >> 31) {
    m >>= 1;  // exactly 2^31 -> 2^30: nothing is lost
    ++exponent;
  }
  if (exponent > integer_float_max_exponent) {
    return {negative ? -INT32_MAX : INT32_MAX, integer_float_max_exponent, true};
  }
  if (exponent < integer_float_min_exponent) return {0, 0, false};
  const auto s = static_cast<std::int32_t>(m);
  return {negative ? -s : s, exponent, false};
}

} // namespace detail

class IntegerFloat {
public:
  /// The exponent range of mantissa() * 2^exponent() (see the file comment).
  static constexpr int max_exponent = detail::integer_float_max_exponent;
  static constexpr int min_exponent = detail::integer_float_min_exponent;

  /// Zero.
  constexpr IntegerFloat() noexcept = default;

  /// Exact for every integer of 32 bits or fewer; wider integers are rounded to 31 bits
  /// (nearest, ties away from zero). Never saturates.
  template <class Int, std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  constexpr explicit IntegerFloat(Int v) noexcept : IntegerFloat(from_integer(v)) {}

  /// word * 2^power, exact unless it leaves the range (saturates and raises the flag, or
  /// flushes to zero). A Fixed<I, F> word stored in unit 2^u is from_word(raw, u - F).
  static constexpr IntegerFloat from_word(std::int32_t word, int power) noexcept {
    return make(detail::integer_float_round(word < 0, detail::magnitude32(word),
                                            detail::clamp_exponent_argument(power)));
  }

  /// word * 2^power for a 64-bit word (e.g. an extended accumulator word), rounded to 31 bits.
  static constexpr IntegerFloat from_wide(std::int64_t word, int power) noexcept {
    const std::uint64_t magnitude =
        word < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(word) : static_cast<std::uint64_t>(word);
    return make(detail::integer_float_round(word < 0, magnitude, detail::clamp_exponent_argument(power)));
  }

  /// Exact: a Normalised is the same representation (an unnormalised one is normalised, still
  /// exactly, unless it leaves the range).
  static constexpr IntegerFloat from_normalised(detail::Normalised n) noexcept {
    return from_word(n.mantissa, n.exponent);
  }
  /// Exact.
  constexpr detail::Normalised to_normalised() const noexcept {
    detail::Normalised n;
    n.mantissa = m_;
    n.exponent = e_;
    return n;
  }

  /// Set-up only (floating point). Nearest value with ties away from zero, the same words as
  /// detail::Normalised::from_double; +-infinity saturates and NaN gives 0, both raising the
  /// flag. constexpr without <cmath>, so a constant can be folded at compile time (a NaN or an
  /// infinity there is a compile error, as raising the flag is not a constant expression).
  /// Scaling by powers of two is exact in double, so the only rounding is the final one.
  static constexpr IntegerFloat from_double(double v) noexcept {
    if (!(v == v)) return make({0, 0, true});
    const bool negative = v < 0;
    double a = negative ? -v : v;
    if (a > std::numeric_limits<double>::max()) {
      return make({negative ? -INT32_MAX : INT32_MAX, max_exponent, true});
    }
    if (a == 0) return IntegerFloat();
    int e = 0;
    constexpr double two64 = 18446744073709551616.0;
    constexpr double two31 = 2147483648.0;
    constexpr double two30 = 1073741824.0;
    while (a >= two31 * two64) { a /= two64; e += 64; }
    while (a < two30 / two64) { a *= two64; e -= 64; }
    while (a >= two31) { a /= 2; ++e; }
    while (a < two30) { a *= 2; --e; }
    // a in [2^30, 2^31): its ulp is at most 2^-22, so a + 1/2 is exact and truncating it rounds
    // half away from zero.
    const auto m = static_cast<std::uint64_t>(a + 0.5);
    return make(detail::integer_float_round(negative, m, e));
  }

  /// Host read-back (floating point): exact when the exponent is inside double's range.
  double to_double() const noexcept { return std::ldexp(static_cast<double>(m_), e_); }

  /// round(value * 2^(FracBits - unit)) as a raw word of a format with FracBits fraction bits in
  /// unit 2^unit, saturated to int32, with Normalised::to_raw's contract: one rounding (ties away
  /// from zero); exactly one ulp beyond the positive bound (+1 in Q1.31) is stored as the bound
  /// without counting as saturation. Saturation is reported in the result, not in the flag.
  template <int FracBits>
  detail::RawResult to_raw(int unit) const noexcept {
    return to_normalised().template to_raw<FracBits>(detail::clamp_exponent_argument(unit));
  }

  constexpr std::int32_t mantissa() const noexcept { return m_; }
  constexpr int exponent() const noexcept { return e_; }
  constexpr bool is_zero() const noexcept { return m_ == 0; }
  /// floor(log2 |value|): the value lies in [2^l, 2^(l+1)). Meaningless for zero (gives 30, as
  /// Normalised::log2_floor does): test is_zero() first.
  constexpr int log2_floor() const noexcept { return e_ + 30; }

  /// The largest value, (2^31 - 1) * 2^max_exponent; lowest() is its negative.
  static constexpr IntegerFloat max() noexcept { return parts(INT32_MAX, max_exponent); }
  static constexpr IntegerFloat lowest() noexcept { return parts(-INT32_MAX, max_exponent); }
  /// The smallest positive value, 2^30 * 2^min_exponent.
  static constexpr IntegerFloat min_positive() noexcept { return parts(std::int32_t{1} << 30, min_exponent); }
  /// One unit in the last place at 1: 2^-30.
  static constexpr IntegerFloat epsilon() noexcept { return parts(std::int32_t{1} << 30, -60); }

  /// Builds a value from rounded parts, raising the flag if they saturated. Public so that the
  /// math functions and user extensions share the one flag rule (as Fixed::make).
  static constexpr IntegerFloat make(detail::IntegerFloatParts p) noexcept {
    if (p.saturated) raise_overflow_flag();
    return parts(p.mantissa, p.exponent);
  }

  constexpr IntegerFloat& operator+=(IntegerFloat b) noexcept { return *this = *this + b; }
  constexpr IntegerFloat& operator-=(IntegerFloat b) noexcept { return *this = *this - b; }
  constexpr IntegerFloat& operator*=(IntegerFloat b) noexcept { return *this = *this * b; }
  constexpr IntegerFloat& operator/=(IntegerFloat b) noexcept { return *this = *this / b; }

  constexpr IntegerFloat operator+() const noexcept { return *this; }
  /// Exact: the mantissa is never -2^31.
  constexpr IntegerFloat operator-() const noexcept { return parts(-m_, e_); }

  /// Correctly rounded (ties away from zero). Both mantissas are aligned in a 64-bit word:
  /// the larger exponent's mantissa at bits 32..62, the other one d bits lower. For d <= 32 the
  /// other mantissa's bits all fit, so the sum is exact before its one rounding. For d > 32 the
  /// smaller operand is below a quarter of the larger one's ulp (|b| < 2^(e_b + 31) <=
  /// 2^(e_a - 2)), and the exact result rounds to a itself: adding it cannot reach half an ulp;
  /// subtracting it from a mantissa above 2^30 cannot either, and from a mantissa of exactly
  /// 2^30 (where the result's ulp halves) it stays below half of the halved ulp.
  friend constexpr IntegerFloat operator+(IntegerFloat a, IntegerFloat b) noexcept {
    if (b.m_ == 0) return a;
    if (a.m_ == 0) return b;
    if (a.e_ < b.e_) {
      const IntegerFloat t = a;
      a = b;
      b = t;
    }
    const int d = a.e_ - b.e_;
    if (d > 32) return a;
    const std::uint64_t ma = static_cast<std::uint64_t>(detail::magnitude32(a.m_)) << 32;
    const std::uint64_t mb = static_cast<std::uint64_t>(detail::magnitude32(b.m_)) << (32 - d);
    const bool a_negative = a.m_ < 0;
    if (a_negative == (b.m_ < 0)) {
      return make(detail::integer_float_round(a_negative, ma + mb, a.e_ - 32));  // < 2^64
    }
    // Opposite signs: the larger magnitude sets the sign (a unless d == 0 and |b| > |a|);
    // equal magnitudes give the zero.
    if (ma >= mb) return make(detail::integer_float_round(a_negative, ma - mb, a.e_ - 32));
    return make(detail::integer_float_round(!a_negative, mb - ma, a.e_ - 32));
  }
  friend constexpr IntegerFloat operator-(IntegerFloat a, IntegerFloat b) noexcept { return a + (-b); }

  /// Correctly rounded: the 62-bit product of the mantissas, rounded once.
  friend constexpr IntegerFloat operator*(IntegerFloat a, IntegerFloat b) noexcept {
    if (a.m_ == 0 || b.m_ == 0) return IntegerFloat();
    const std::uint64_t p = detail::umul32_wide(detail::magnitude32(a.m_), detail::magnitude32(b.m_));
    return make(detail::integer_float_round((a.m_ < 0) != (b.m_ < 0), p, a.e_ + b.e_));
  }

  /// Correctly rounded; x / 0 gives +-max() (0 for 0 / 0) and raises the flag.
  /// (|m_a| 2^32) / |m_b| lies in (2^31, 2^33): its floor has one or two bits below the 31 kept,
  /// which is all that rounding half away needs (floor(floor(q) / 2^k) = floor(q / 2^k)).
  friend constexpr IntegerFloat operator/(IntegerFloat a, IntegerFloat b) noexcept {
    if (b.m_ == 0) {
      if (a.m_ == 0) return make({0, 0, true});
      return make({a.m_ > 0 ? INT32_MAX : -INT32_MAX, max_exponent, true});
    }
    if (a.m_ == 0) return a;
    const std::uint64_t q =
        (static_cast<std::uint64_t>(detail::magnitude32(a.m_)) << 32) / detail::magnitude32(b.m_);
    return make(detail::integer_float_round((a.m_ < 0) != (b.m_ < 0), q, a.e_ - b.e_ - 32));
  }

  friend constexpr bool operator==(IntegerFloat a, IntegerFloat b) noexcept { return a.m_ == b.m_ && a.e_ == b.e_; }
  friend constexpr bool operator!=(IntegerFloat a, IntegerFloat b) noexcept { return !(a == b); }
  friend constexpr bool operator<(IntegerFloat a, IntegerFloat b) noexcept { return compare(a, b) < 0; }
  friend constexpr bool operator<=(IntegerFloat a, IntegerFloat b) noexcept { return compare(a, b) <= 0; }
  friend constexpr bool operator>(IntegerFloat a, IntegerFloat b) noexcept { return compare(a, b) > 0; }
  friend constexpr bool operator>=(IntegerFloat a, IntegerFloat b) noexcept { return compare(a, b) >= 0; }

private:
  static constexpr IntegerFloat parts(std::int32_t m, int e) noexcept {
    IntegerFloat f;
    f.m_ = m;
    f.e_ = e;
    return f;
  }

  template <class Int>
  static constexpr IntegerFloat from_integer(Int v) noexcept {
    if constexpr (std::is_signed_v<Int>) {
      const auto wide = static_cast<long long>(v);
      const std::uint64_t magnitude = wide < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(wide)
                                               : static_cast<std::uint64_t>(wide);
      return make(detail::integer_float_round(wide < 0, magnitude, 0));
    } else {
      return make(detail::integer_float_round(false, static_cast<std::uint64_t>(v), 0));
    }
  }

  /// -1, 0, 1. Normalised mantissas order by exponent first (for equal signs).
  static constexpr int compare(IntegerFloat a, IntegerFloat b) noexcept {
    if (a == b) return 0;
    const int sa = (a.m_ > 0) - (a.m_ < 0);
    const int sb = (b.m_ > 0) - (b.m_ < 0);
    if (sa != sb) return sa < sb ? -1 : 1;
    const bool smaller_magnitude = a.e_ != b.e_ ? a.e_ < b.e_
                                                : detail::magnitude32(a.m_) < detail::magnitude32(b.m_);
    return (sa > 0) == smaller_magnitude ? -1 : 1;
  }

  std::int32_t m_ = 0;
  int e_ = 0;
};

/// |x|, exact.
constexpr IntegerFloat abs(IntegerFloat x) noexcept { return x.mantissa() < 0 ? -x : x; }

/// x * 2^n, exact unless it leaves the range (saturates and raises the flag, or flushes to zero).
constexpr IntegerFloat ldexp(IntegerFloat x, int n) noexcept {
  if (x.is_zero()) return x;
  return IntegerFloat::from_word(x.mantissa(), x.exponent() + detail::clamp_exponent_argument(n));
}

/// Correctly rounded square root. sqrt(m 2^e) = sqrt(m 2^k) 2^((e - k) / 2) with k in {30, 31}
/// chosen so that e - k is even: m 2^k lies in [2^60, 2^62), so its correctly rounded integer
/// root (detail::isqrt64_rounded; exact ties cannot occur) has 31 bits, or is 2^31, which the
/// rounding renormalises exactly. sqrt of a negative number gives 0 and raises the flag.
constexpr IntegerFloat sqrt(IntegerFloat x) noexcept {
  if (x.mantissa() < 0) return IntegerFloat::make({0, 0, true});
  if (x.is_zero()) return x;
  const int k = (x.exponent() & 1) != 0 ? 31 : 30;
  const std::uint64_t root = detail::isqrt64_rounded(static_cast<std::uint64_t>(x.mantissa()) << k);
  return IntegerFloat::make(detail::integer_float_round(false, root, (x.exponent() - k) / 2));
}

namespace detail {

/// The first 192 bits of 1/(2 pi) (turns per radian), after two zero words: word j + 2 holds
/// bits 32 j + 1 .. 32 j + 32 of the binary fraction 0.0010100010111110...; truncated.
/// (The first two table words are inv_two_pi_q64 of fixed_trig.hpp, truncated instead of rounded.)
inline constexpr std::uint32_t inv_two_pi_bits[8] = {0u,          0u,          0x28BE60DBu, 0x9391054Au,
                                                     0x7F09D5F4u, 0x7D4D3770u, 0x36D8A566u, 0x4F10E410u};

/// Bits of a word pair starting r bits into the first word.
constexpr std::uint32_t funnel_left(std::uint32_t high, std::uint32_t low, int r) noexcept {
  return r == 0 ? high : (high << r) | (low >> (32 - r));
}

/// The largest exponent of a mantissa whose angle the table reduces (|x| < 2^126).
inline constexpr int integer_float_trig_max_exponent = 95;
/// Below |x| = 2^-10 (log2_floor < -10) sin and cos use their Taylor polynomials.
inline constexpr int integer_float_small_angle_log2 = -10;

/// The binary angle (2^-32 turn) of magnitude * 2^e rad, rounded to nearest, for
/// magnitude < 2^31 and e in [-64, 95]: round(magnitude * C * 2^s) mod 2^32, C = 1/(2 pi),
/// s = e + 32.
/// Only C * 2^s modulo 2^32 matters (the integer magnitude times the bits of C worth 2^32 and
/// more is a multiple of 2^32); it is taken with 64 fraction bits, F = floor(C 2^(s+64))
/// mod 2^96 = three words f2.f1f0 read from the table s bits after the start of word 1 (bits
/// s - 31 .. s + 64 of C). Then phase = magnitude * F / 2^64 mod 2^32 needs two 32 x 32 -> 64
/// products and the low word of a third. Error: F is short of its exact value by less than
/// 2^-64, which moves the phase by less than magnitude * 2^-64 < 2^-33 of a unit; with the
/// final rounding the binary angle is within (1/2 + 2^-32) units of the exact angle, i.e.
/// 2 pi * 2^-33 = 7.3e-10 rad, whatever the size of x.
constexpr std::uint32_t integer_float_binary_angle(std::uint32_t magnitude, int e) noexcept {
  const int offset = e + 64;  // bit offset of C's bit s - 31 in the table (two zero words first)
  const int q = offset >> 5;
  const int r = offset & 31;
  const std::uint32_t f2 = funnel_left(inv_two_pi_bits[q], inv_two_pi_bits[q + 1], r);
  const std::uint32_t f1 = funnel_left(inv_two_pi_bits[q + 1], inv_two_pi_bits[q + 2], r);
  const std::uint32_t f0 = funnel_left(inv_two_pi_bits[q + 2], inv_two_pi_bits[q + 3], r);
  // magnitude * F = magnitude f2 2^64 + magnitude f1 2^32 + magnitude f0; acc is the part below
  // 2^64 in units of 2^32 (< 2^63 + 2^31: no overflow), bit 31 of acc the rounding bit.
  const std::uint64_t acc = umul32_wide(magnitude, f1) + (umul32_wide(magnitude, f0) >> 32);
  return magnitude * f2 + static_cast<std::uint32_t>(acc >> 32) + (static_cast<std::uint32_t>(acc >> 31) & 1u);
}

/// An IntegerFloat's binary angle; false when |x| is beyond the table (the caller raises the flag).
constexpr bool integer_float_phase(IntegerFloat x, std::uint32_t& phase) noexcept {
  if (x.exponent() > integer_float_trig_max_exponent) return false;
  // Round the magnitude's angle, then negate: sin(-x) == -sin(x) and cos(-x) == cos(x) exactly.
  const std::uint32_t p = integer_float_binary_angle(magnitude32(x.mantissa()), x.exponent());
  phase = x.mantissa() < 0 ? 0u - p : p;
  return true;
}

/// A Q0.32 sign-magnitude value of the kernels (magnitude <= 2^32), rounded to 31 bits.
constexpr IntegerFloat integer_float_from_unit(UnitValue v) noexcept {
  return IntegerFloat::make(integer_float_round(v.negative, v.magnitude, -32));
}

/// round(2^33 / 6) * 2^-33: 1/6 to 31 bits (relative error 2.3e-10, in the x^3 term only).
inline constexpr IntegerFloat integer_float_one_sixth = IntegerFloat::from_word(1431655765, -33);

/// Small angles, |x| < 2^-10: sin x = x - x^3/6 (the next term is below 2^-46.9 relative), and
/// cos x = 1 - x^2/2 (the next term is below 2^-44.6 absolute).
constexpr IntegerFloat integer_float_small_sin(IntegerFloat x) noexcept {
  return x - x * (x * x * integer_float_one_sixth);
}
constexpr IntegerFloat integer_float_small_cos(IntegerFloat x) noexcept {
  return IntegerFloat(1) - ldexp(x * x, -1);
}

/// round(2 pi * 2^61): radians per turn with 64 significant bits.
inline constexpr std::uint64_t two_pi_q61 = 14488038916154245685u;

/// High 64 bits of the 128-bit product a * b (truncated), from four 32 x 32 -> 64 products.
constexpr std::uint64_t umul64_high(std::uint64_t a, std::uint64_t b) noexcept {
  const auto a0 = static_cast<std::uint32_t>(a), a1 = static_cast<std::uint32_t>(a >> 32);
  const auto b0 = static_cast<std::uint32_t>(b), b1 = static_cast<std::uint32_t>(b >> 32);
  const std::uint64_t p00 = umul32_wide(a0, b0), p01 = umul32_wide(a0, b1);
  const std::uint64_t p10 = umul32_wide(a1, b0), p11 = umul32_wide(a1, b1);
  const std::uint64_t middle = (p00 >> 32) + static_cast<std::uint32_t>(p01) + static_cast<std::uint32_t>(p10);
  return p11 + (p01 >> 32) + (p10 >> 32) + (middle >> 32);
}

} // namespace detail

/// sin(x), x in radians: absolute error <= 2^-28 for |x| < 2^126 (see the file comment).
constexpr IntegerFloat sin(IntegerFloat x) noexcept {
  if (x.is_zero()) return x;
  if (x.log2_floor() < detail::integer_float_small_angle_log2) return detail::integer_float_small_sin(x);
  std::uint32_t phase = 0;
  if (!detail::integer_float_phase(x, phase)) return IntegerFloat::make({0, 0, true});
  return detail::integer_float_from_unit(detail::sin_binary_angle(phase));
}

/// cos(x), x in radians: absolute error <= 2^-28 for |x| < 2^126.
constexpr IntegerFloat cos(IntegerFloat x) noexcept {
  if (x.is_zero()) return IntegerFloat(1);
  if (x.log2_floor() < detail::integer_float_small_angle_log2) return detail::integer_float_small_cos(x);
  std::uint32_t phase = 0;
  if (!detail::integer_float_phase(x, phase)) {
    raise_overflow_flag();
    return IntegerFloat(1);
  }
  return detail::integer_float_from_unit(detail::cos_binary_angle(phase));
}

/// s = sin(x), c = cos(x) from one argument reduction; the same bits as sin(x) and cos(x).
constexpr void sin_cos(IntegerFloat x, IntegerFloat& s, IntegerFloat& c) noexcept {
  if (x.is_zero()) {
    s = x;
    c = IntegerFloat(1);
    return;
  }
  if (x.log2_floor() < detail::integer_float_small_angle_log2) {
    s = detail::integer_float_small_sin(x);
    c = detail::integer_float_small_cos(x);
    return;
  }
  std::uint32_t phase = 0;
  if (!detail::integer_float_phase(x, phase)) {
    s = IntegerFloat::make({0, 0, true});
    c = IntegerFloat(1);
    return;
  }
  s = detail::integer_float_from_unit(detail::sin_binary_angle(phase));
  c = detail::integer_float_from_unit(detail::cos_binary_angle(phase));
}

/// atan2(y, x) in [-pi, pi] radians, absolute error <= 2^-28. atan2(0, 0) = 0; on the axes the
/// result is exact (0, or pi and +-pi/2 rounded to 31 bits); atan2(0, x < 0) = +pi (there is no
/// -0). Otherwise the coordinate with the smaller exponent is rounded to the other's
/// (detail::shift_raw; the angle moves by at most 2^-31 rad, half a unit over a mantissa of at
/// least 2^30) and the CORDIC kernel runs on |y| and x (atan2(-y, x) = -atan2(y, x) exactly, and
/// a y that rounds to zero keeps its sign). Its angle, in 2^-62 turn, is normalised to 64 bits
/// and multiplied by 2 pi with 64 significant bits, then rounded once.
constexpr IntegerFloat atan2(IntegerFloat y, IntegerFloat x) noexcept {
  constexpr IntegerFloat pi = IntegerFloat::from_word(1686629713, -29);       // round(pi 2^29)
  constexpr IntegerFloat half_pi = IntegerFloat::from_word(1686629713, -30);
  const bool negative = y.mantissa() < 0;
  if (y.is_zero()) return x.mantissa() < 0 ? pi : IntegerFloat();
  if (x.is_zero()) return negative ? -half_pi : half_pi;
  auto yw = static_cast<std::int32_t>(detail::magnitude32(y.mantissa()));  // < 2^31
  std::int32_t xw = x.mantissa();
  const int d = y.exponent() - x.exponent();
  if (d > 0) xw = detail::shift_raw(xw, -d).raw;
  if (d < 0) yw = detail::shift_raw(yw, d).raw;
  const std::int64_t turns = detail::atan2_turns_q62(yw, xw);  // in [0, 2^61] (y >= 0)
  if (turns <= 0) return IntegerFloat();
  // radians = turns * 2 pi / 2^62 = P * 2^(L - 123), P = floor(M * two_pi_q61 / 2^64) with
  // M = turns * 2^(64 - L) (top bit at 2^63); P >= 2^62, so the truncations are below 2^-61.
  const auto magnitude = static_cast<std::uint64_t>(turns);
  const int length = detail::bit_length(magnitude);
  const std::uint64_t p = detail::umul64_high(magnitude << (64 - length), detail::two_pi_q61);
  return IntegerFloat::make(detail::integer_float_round(negative, p, length - 123));
}

/// No NaN or infinity: these exist for generic code and Eigen.
constexpr bool isfinite(IntegerFloat) noexcept { return true; }
constexpr bool isnan(IntegerFloat) noexcept { return false; }
constexpr bool isinf(IntegerFloat) noexcept { return false; }

template <>
struct ScalarTraits<IntegerFloat, void> {
  using underlying = IntegerFloat;
  static constexpr bool is_floating_point = false;  ///< not IEEE: no NaN/infinity, no <cmath>
  static constexpr bool is_fixed_point = false;     ///< its resolution is relative (below)
  static constexpr bool is_counted = false;
  static constexpr bool is_finite(IntegerFloat) noexcept { return true; }
  /// Relative resolution 2^-30 (one unit in the last place at 1), like an IEEE epsilon.
  static constexpr double resolution() noexcept { return 1.0 / 1073741824.0; }
  static double to_double(IntegerFloat v) noexcept { return v.to_double(); }
  /// Trig angles are radians.
  static constexpr bool angles_pi_scaled = false;
};

} // namespace microkf

namespace std {
/// A radix-2 format with 31 significand bits; min() is the smallest positive value (there are
/// no subnormals), infinity() is max() and quiet_NaN() is 0 (neither exists).
template <>
struct numeric_limits<microkf::IntegerFloat> {
  using T = microkf::IntegerFloat;
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = false;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = false;
  static constexpr bool has_signaling_NaN = false;
  static constexpr bool is_bounded = true;
  static constexpr bool is_modulo = false;
  static constexpr int radix = 2;
  static constexpr int digits = 31;
  static constexpr int digits10 = 9;   // floor(30 * log10(2))
  static constexpr int max_digits10 = 11;
  // IEEE convention: 2^(min_exponent - 1) is the smallest normal value, 2^max_exponent bounds
  // the largest.
  static constexpr int min_exponent = T::min_exponent + 31;
  static constexpr int max_exponent = T::max_exponent + 31;
  static constexpr std::float_round_style round_style = std::round_to_nearest;
  static constexpr T min() noexcept { return T::min_positive(); }
  static constexpr T max() noexcept { return T::max(); }
  static constexpr T lowest() noexcept { return T::lowest(); }
  static constexpr T epsilon() noexcept { return T::epsilon(); }
  static constexpr T round_error() noexcept { return T::from_word(1, -1); }
  static constexpr T infinity() noexcept { return T::max(); }
  static constexpr T quiet_NaN() noexcept { return T(); }
  static constexpr T signaling_NaN() noexcept { return T(); }
  static constexpr T denorm_min() noexcept { return T::min_positive(); }
};
} // namespace std

namespace Eigen {

template <>
struct NumTraits<microkf::IntegerFloat> : GenericNumTraits<microkf::IntegerFloat> {
  using T = microkf::IntegerFloat;
  using Real = T;
  using NonInteger = T;
  using Literal = T;
  using Nested = T;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,  // the default constructor zeroes both words
    ReadCost = 1,
    // Aligning, adding and renormalising (or a wide product and renormalising) is tens of
    // instructions on ARMv6-M: Eigen unrolls less than for Fixed, which keeps firmware small.
    AddCost = 8,
    MulCost = 8
  };
  static constexpr T epsilon() noexcept { return T::epsilon(); }
  /// Tolerance of isApprox and friends: 2^-20 (about 1e-6), two thirds of the 31 bits.
  static constexpr T dummy_precision() noexcept { return T::from_word(1, -20); }
  static constexpr T highest() noexcept { return T::max(); }
  static constexpr T lowest() noexcept { return T::lowest(); }
  static constexpr T infinity() noexcept { return T::max(); }
  static constexpr T quiet_NaN() noexcept { return T(); }
  static constexpr int digits10() noexcept { return std::numeric_limits<T>::digits10; }
  static constexpr int digits() noexcept { return std::numeric_limits<T>::digits; }
  static constexpr int min_exponent() noexcept { return std::numeric_limits<T>::min_exponent; }
  static constexpr int max_exponent() noexcept { return std::numeric_limits<T>::max_exponent; }
};

} // namespace Eigen
