// Fixed<IntBits, FracBits>: a saturating binary fixed-point number in one int32 word.
//
// The value is raw() / 2^FracBits. IntBits counts the sign bit, so the range is
// [-2^(IntBits-1), 2^(IntBits-1) - 2^-FracBits] with resolution 2^-FracBits:
//   q16_16 = Fixed<16, 16>: [-32768, 32768 - 2^-16], resolution 1.53e-5;
//   q1_31  = Fixed<1, 31>:  [-1, 1 - 2^-31],          resolution 4.66e-10.
//
// Every operation returns the representable value nearest the exact result (multiply: ties away
// from zero; divide: ties away from zero; sqrt: exact ties cannot occur). A result beyond the
// range saturates to the nearest bound and raises the sticky overflow flag
// (scalar/overflow_flag.hpp); so does a division by zero and the square root of a negative
// number. Nothing else ever raises the flag. Add and subtract are exact when they do not saturate.
//
// There are no implicit conversions: constants are written q16_16(0.5), q16_16(1), and mixing
// formats needs an explicit conversion. All operations are constexpr; a constant expression that
// would saturate is rejected by the compiler (raising the flag is not a constant expression).
//
// sqrt, reciprocal, abs (here) and sin, cos, atan2 (scalar/fixed_trig.hpp) are found by
// argument-dependent lookup, so generic code writes `using std::sqrt; sqrt(x)`.
#pragma once

#include <cstdint>
#include <limits>
#include <type_traits>

#include "microkf/detail/fixed_divide.hpp"
#include "microkf/detail/fixed_multiply.hpp"
#include "microkf/detail/fixed_raw_result.hpp"
#include "microkf/detail/integer_sqrt.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/scalar/traits.hpp"

namespace microkf {

namespace detail {

/// 2^F as a double, exact for every F used here.
template <int F>
inline constexpr double fixed_scale = static_cast<double>(std::uint64_t{1} << F);

/// Nearest raw word to v * 2^F (ties away from zero), saturated; NaN gives 0, saturated.
/// Adding 1/2 before truncating is exact: |v * 2^F| < 2^32 here, far below 2^52.
template <int F>
constexpr RawResult fixed_from_double(double v) noexcept {
  if (!(v == v)) return {0, true};
  const double scaled = v * fixed_scale<F>;
  if (scaled >= 2147483648.0) return {raw_max, true};
  if (scaled <= -2147483649.0) return {raw_min, true};
  const double shifted = scaled >= 0.0 ? scaled + 0.5 : scaled - 0.5;
  return saturate_int64(static_cast<std::int64_t>(shifted));  // truncation towards zero
}

/// Raw word of an integer value, saturated.
template <int F, class Int>
constexpr RawResult fixed_from_integer(Int v) noexcept {
  constexpr std::int64_t largest = static_cast<std::int64_t>(raw_max) >> F;
  constexpr std::int64_t smallest = -(std::int64_t{1} << (31 - F));
  if constexpr (std::is_signed_v<Int>) {
    const auto wide = static_cast<long long>(v);
    if (wide > largest) return {raw_max, true};
    if (wide < smallest) return {raw_min, true};
    return {static_cast<std::int32_t>(static_cast<std::uint32_t>(wide) << F), false};
  } else {
    const auto wide = static_cast<unsigned long long>(v);
    if (wide > static_cast<unsigned long long>(largest)) return {raw_max, true};
    return {static_cast<std::int32_t>(static_cast<std::uint32_t>(wide) << F), false};
  }
}

/// Converts between fraction widths: exact when widening, rounded (ties away from zero) when
/// narrowing, saturated either way.
template <int ToF, int FromF>
constexpr RawResult fixed_convert_raw(std::int32_t raw) noexcept {
  if constexpr (ToF == FromF) {
    return {raw, false};
  } else if constexpr (ToF > FromF) {
    return saturate_int64(static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::int64_t>(raw))
                                                    << (ToF - FromF)));
  } else {
    const std::uint64_t magnitude = round_shift_half_away<FromF - ToF>(magnitude32(raw));
    return saturate_signed_magnitude(magnitude, raw < 0);
  }
}

} // namespace detail

template <int IntBits, int FracBits>
class Fixed {
  static_assert(IntBits >= 1 && FracBits >= 1 && IntBits + FracBits == 32,
                "Fixed<IntBits, FracBits> stores one int32: IntBits (with the sign) + FracBits == 32");

public:
  using raw_type = std::int32_t;
  static constexpr int int_bits = IntBits;
  static constexpr int frac_bits = FracBits;

  /// Zero. (Deterministic contents for Eigen matrices and filter state.)
  constexpr Fixed() noexcept : raw_(0) {}

  /// Nearest value (ties away from zero); out of range saturates and raises the flag; NaN
  /// gives 0 and raises the flag.
  constexpr explicit Fixed(double v) noexcept : raw_(checked(detail::fixed_from_double<FracBits>(v))) {}
  constexpr explicit Fixed(float v) noexcept : Fixed(static_cast<double>(v)) {}

  /// Exact when in range; saturates and raises the flag otherwise (q1_31(1) saturates).
  template <class Int, std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  constexpr explicit Fixed(Int v) noexcept
      : raw_(checked(detail::fixed_from_integer<FracBits>(v))) {}

  /// From another format: exact, or rounded to nearest; saturates and raises the flag.
  template <int I2, int F2, std::enable_if_t<F2 != FracBits, int> = 0>
  constexpr explicit Fixed(Fixed<I2, F2> other) noexcept
      : raw_(checked(detail::fixed_convert_raw<FracBits, F2>(other.raw()))) {}

  static constexpr Fixed from_raw(std::int32_t raw) noexcept {
    Fixed f;
    f.raw_ = raw;
    return f;
  }
  constexpr std::int32_t raw() const noexcept { return raw_; }

  /// Exact (every value is a double).
  constexpr explicit operator double() const noexcept { return raw_ / detail::fixed_scale<FracBits>; }
  /// Nearest float.
  constexpr explicit operator float() const noexcept { return static_cast<float>(static_cast<double>(*this)); }
  constexpr double to_double() const noexcept { return static_cast<double>(*this); }
  /// Truncated toward zero, as a double converts to an integer (q16_16(-2.75) gives -2; every
  /// q1_31 value gives 0 but -1 itself). Exact for every value of a 32-bit format in an int32;
  /// a narrower integer type receives the usual integral conversion of that result.
  template <class Int, std::enable_if_t<std::is_integral_v<Int> && !std::is_same_v<Int, bool>, int> = 0>
  constexpr explicit operator Int() const noexcept {
    return static_cast<Int>(static_cast<std::int64_t>(raw_) / (std::int64_t{1} << FracBits));
  }

  static constexpr Fixed max() noexcept { return from_raw(detail::raw_max); }
  static constexpr Fixed lowest() noexcept { return from_raw(detail::raw_min); }
  /// The resolution 2^-FracBits (one unit in the last place).
  static constexpr Fixed epsilon() noexcept { return from_raw(1); }
  static constexpr double resolution() noexcept { return 1.0 / detail::fixed_scale<FracBits>; }

  constexpr Fixed& operator+=(Fixed b) noexcept { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) noexcept { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) noexcept { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) noexcept { return *this = *this / b; }

  constexpr Fixed operator+() const noexcept { return *this; }
  /// Exact, except -lowest() which saturates to max() and raises the flag.
  constexpr Fixed operator-() const noexcept {
    return make(detail::saturate_int64(-static_cast<std::int64_t>(raw_)));
  }

  /// Exact unless the sum leaves the range.
  friend constexpr Fixed operator+(Fixed a, Fixed b) noexcept {
    return make(detail::saturate_int64(static_cast<std::int64_t>(a.raw_) + b.raw_));
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) noexcept {
    return make(detail::saturate_int64(static_cast<std::int64_t>(a.raw_) - b.raw_));
  }
  /// Rounded to nearest, ties away from zero (so (-a) * b == -(a * b)).
  friend constexpr Fixed operator*(Fixed a, Fixed b) noexcept {
    return make(detail::fixed_multiply_raw<FracBits>(a.raw_, b.raw_));
  }
  /// Rounded to nearest, ties away from zero; x / 0 gives max() for x > 0, lowest() for x < 0,
  /// 0 for x == 0, and raises the flag in all three cases.
  friend constexpr Fixed operator/(Fixed a, Fixed b) noexcept {
    return make(detail::fixed_divide_raw<FracBits>(a.raw_, b.raw_));
  }

  friend constexpr bool operator==(Fixed a, Fixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) noexcept { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) noexcept { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) noexcept { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) noexcept { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) noexcept { return a.raw_ >= b.raw_; }

  /// Builds a value from a kernel result, raising the flag if the kernel saturated. Public so
  /// that the transcendental functions and user extensions share the one flag rule.
  static constexpr Fixed make(detail::RawResult r) noexcept { return from_raw(checked(r)); }

private:
  static constexpr std::int32_t checked(detail::RawResult r) noexcept {
    if (r.saturated) raise_overflow_flag();
    return r.raw;
  }

  std::int32_t raw_;
};

using q16_16 = Fixed<16, 16>;
using q1_31 = Fixed<1, 31>;

/// |x|; |lowest()| saturates to max() and raises the flag.
template <int I, int F>
constexpr Fixed<I, F> abs(Fixed<I, F> x) noexcept {
  return x.raw() < 0 ? -x : x;
}

/// Correctly rounded square root: the representable value nearest sqrt(x). sqrt of a negative
/// number has no value in range: it gives 0 and raises the flag.
template <int I, int F>
constexpr Fixed<I, F> sqrt(Fixed<I, F> x) noexcept {
  if (x.raw() < 0) return Fixed<I, F>::make({0, true});
  // sqrt(raw * 2^-F) * 2^F = sqrt(raw * 2^F): the root of the raw word widened by F bits.
  const std::uint64_t root = detail::isqrt64_rounded(static_cast<std::uint64_t>(x.raw()) << F);
  return Fixed<I, F>::make(detail::saturate_signed_magnitude(root, false));
}

/// 1 / x, rounded like a divide; reciprocal(0) gives max() and raises the flag.
template <int I, int F>
constexpr Fixed<I, F> reciprocal(Fixed<I, F> x) noexcept {
  return Fixed<I, F>::make(detail::fixed_reciprocal_raw<F>(x.raw()));
}

/// Fixed point has no NaN or infinity: these exist for generic code and Eigen.
template <int I, int F>
constexpr bool isfinite(Fixed<I, F>) noexcept { return true; }
template <int I, int F>
constexpr bool isnan(Fixed<I, F>) noexcept { return false; }
template <int I, int F>
constexpr bool isinf(Fixed<I, F>) noexcept { return false; }

template <int I, int F>
constexpr double to_double(Fixed<I, F> x) noexcept { return static_cast<double>(x); }

template <int I, int F>
struct ScalarTraits<Fixed<I, F>, void> {
  using underlying = Fixed<I, F>;
  static constexpr bool is_floating_point = false;
  static constexpr bool is_fixed_point = true;
  static constexpr bool is_counted = false;
  static constexpr bool is_finite(Fixed<I, F>) noexcept { return true; }
  /// Absolute resolution 2^-F.
  static constexpr double resolution() noexcept { return Fixed<I, F>::resolution(); }
  static constexpr double to_double(Fixed<I, F> v) noexcept { return static_cast<double>(v); }
  /// Trig angles: radians, or (when pi is out of range, IntBits < 3) angle / pi.
  static constexpr bool angles_pi_scaled = I < 3;
};

} // namespace microkf

/// Fixed point models real numbers, so min() means the smallest positive value, as for
/// floating point (Eigen's LDLT uses it as the "zero pivot" tolerance).
namespace std {
template <int I, int F>
struct numeric_limits<microkf::Fixed<I, F>> {
  using T = microkf::Fixed<I, F>;
  static constexpr bool is_specialized = true;
  static constexpr bool is_signed = true;
  static constexpr bool is_integer = false;
  static constexpr bool is_exact = true;
  static constexpr bool has_infinity = false;
  static constexpr bool has_quiet_NaN = false;
  static constexpr bool has_signaling_NaN = false;
  static constexpr bool is_bounded = true;
  static constexpr bool is_modulo = false;
  static constexpr int radix = 2;
  static constexpr int digits = 31;       // value bits below the sign
  static constexpr int digits10 = 9;      // floor(31 * log10(2))
  static constexpr std::float_round_style round_style = std::round_to_nearest;
  static constexpr T min() noexcept { return T::epsilon(); }
  static constexpr T max() noexcept { return T::max(); }
  static constexpr T lowest() noexcept { return T::lowest(); }
  static constexpr T epsilon() noexcept { return T::epsilon(); }
  static constexpr T round_error() noexcept { return T::from_raw(std::int32_t{1} << (F - 1)); }  // 0.5
  static constexpr T infinity() noexcept { return T::max(); }
  static constexpr T quiet_NaN() noexcept { return T(); }
  static constexpr T signaling_NaN() noexcept { return T(); }
  static constexpr T denorm_min() noexcept { return T::epsilon(); }
};
} // namespace std

#include "microkf/scalar/fixed_trig.hpp"
