// The operations of the structure-aware tilt step (tilt_fast_filter.hpp) whose best form
// depends on the scalar type: finiteness of an input, the process-noise accumulator, the
// multiply, sin and cos of a stored angle, and the pair of Kalman gains K = P h^T / S.
//
//   FastTiltScalar<T>::Variance         a per-step variance as the filter accumulates it
//   FastTiltScalar<T>::release(p, min)  the part of an accumulated variance passed to predict
//   FastTiltScalar<T>::mul(a, b)        a * b
//   FastTiltScalar<T>::sin_cos(...)     sin, cos of the predicted angle (the measurement frame)
//   FastTiltScalar<T>::gains(...)       k0 = a0 / S, k1 = a1 / S
//
// The fixed-point kernels that run once per step (release, sin_cos, gains, the wide products by
// the bias gain) are out of line: their call costs a few cycles, their
// inlined copies would cost flash; the ones that run several times per step (add, sub, mul_unit,
// mul_gain_unit) are inline.
//
// IEEE types (float, double): variances are plain T; nothing is held back (min_noise = 0). The
// gains are two correctly rounded divides. double takes std::sin/std::cos; float takes the
// library's integer sine on binary angles (detail/binary_angle.hpp, error below 2^-31), which
// is both about 5x faster than newlib's sinf + cosf on a core without an FPU and the same bits on
// every target, so the float firmware reproduces its host build bit for bit.
//
// Fixed<I, F>: a variance is an int64 with 16 more fraction bits than T (2^-(F+16) per unit),
// so a per-step noise of 0.4 LSB is neither rounded away nor up; whole LSBs are released once
// min_noise is reached, the remainder carried over (the rule of tilt_runner.hpp, without its
// float/double bookkeeping). The multiply gives the library's bits (rounding to nearest, ties
// away from zero; saturation and flag) from four 16 x 16 MULS summed in 32-bit words with
// explicit carries, instead of a 64-bit sum, round and shift (q16_16). sin and cos come
// from the stored angle's raw word turned into a binary angle by one constant 32 x 64-bit
// product (no rounding of the angle to the radian format first), and share one octant
// reduction; for F <= 16 the Taylor series stop at u^7 (sin) and u^8 (cos), whose truncation
// errors 3.1e-7 and 2.5e-8 are below 2^-21, 1/32 ulp of q16_16. The gains share one normalised reciprocal of S by Newton-Raphson (three
// iterations from the 48/17 - 32/17 d estimate, relative error below 2^-29) instead of two
// 32-step divides: each gain is then within 0.56 ulp of the correctly rounded quotient.
// No floating-point operation is executed at run time on fixed point.
#pragma once

#include <microkf/detail/binary_angle.hpp>
#include <microkf/detail/fixed_raw_result.hpp>
#include <microkf/detail/wide_multiply.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/fixed_trig.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace tilt {

namespace fast_detail {

/// Nearest integer to v (ties away from zero), for constants formed at compile time.
constexpr std::int64_t round_to_int64(double v) {
  return static_cast<std::int64_t>(v >= 0 ? v + 0.5 : v - 0.5);
}

/// sqrt for constants formed at compile time (Newton's method in double, to the last bit).
constexpr double constexpr_sqrt(double v) {
  if (!(v > 0)) return 0.0;
  double x = v > 1 ? v : 1.0;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (x + v / x);
    if (next == x) break;
    x = next;
  }
  return x;
}

/// A Q0.32 sign-magnitude unit value (detail::UnitValue) as the nearest float: the integer
/// magnitude converted once (correctly rounded), then scaled by 2^-32 through the exponent
/// field, which is exact for every non-zero magnitude (2^-32 is far above FLT_MIN).
inline float unit_value_to_float(microkf::detail::UnitValue v) {
  if (v.magnitude >= (std::uint64_t{1} << 32)) return v.negative ? -1.0f : 1.0f;
  const auto m = static_cast<std::uint32_t>(v.magnitude);
  if (m == 0) return 0.0f;
  float f = static_cast<float>(m);
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  bits -= std::uint32_t{32} << 23;   // times 2^-32
  if (v.negative) bits |= 0x80000000u;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// Binary angle (2^-32 turn) of a float angle in radians, for |theta| below about 3 pi: one
/// float multiply (relative error 2^-23, i.e. about the float resolution of theta itself), a
/// turn added or removed to bring the phase into the int32 range, and truncation to 2^-32
/// turn (1.5e-9 rad, the absolute floor of this sine: below float resolution for |theta| < 0.01).
inline std::uint32_t float_binary_angle(float theta) {
  constexpr float phase_per_rad = static_cast<float>(4294967296.0 / (2.0 * 3.14159265358979323846));
  float t = theta * phase_per_rad;
  if (t >= 2147483648.0f) t -= 4294967296.0f;
  if (t < -2147483648.0f) t += 4294967296.0f;
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(t));
}

/// sin(2 pi phase / 2^32) and cos(2 pi phase / 2^32) from one octant reduction and one u^2:
/// the polynomials of detail/binary_angle.hpp (sin_octant_q32, cos_octant_q32) with the first
/// `Terms` coefficients (6: all, error below 2^-32; 4: truncation errors 3.1e-7 and 2.5e-8).
/// Start of the reciprocal (FastTiltScalar<Fixed>::reciprocal_q30): for D in
/// [1/2 + i/128, 1/2 + (i+1)/128), round((x_i - 1) 2^16) with x_i = 2 / (D_lo + D_hi), whose
/// relative error |1 - D x_i| stays below 2^-7 over the interval. Formed at compile time.
struct ReciprocalStart {
  std::uint16_t entry[64];
  constexpr ReciprocalStart() : entry{} {
    for (int i = 0; i < 64; ++i) {
      const double lo = 0.5 + i / 128.0, hi = lo + 1.0 / 128.0;
      entry[i] = static_cast<std::uint16_t>((2.0 / (lo + hi) - 1.0) * 65536.0 + 0.5);
    }
  }
  constexpr std::uint16_t operator[](std::uint32_t i) const { return entry[i]; }
};
inline constexpr ReciprocalStart reciprocal_start{};

/// The high word of a * b without the al bl partial product and the low halves of the cross
/// products: at most 2 below floor(a b / 2^32), i.e. within 2^-31 of a Q0.32 product. Three MULS
/// instead of four and no carry chain, for the q16_16 sine and reciprocal, whose results are
/// rounded to 2^-16 (or carry 2^-27 of relative error) anyway.
constexpr std::uint32_t umul32_high_approx(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t ah = a >> 16, al = a & 0xFFFFu, bh = b >> 16, bl = b & 0xFFFFu;
  return ah * bh + ((ah * bl) >> 16) + ((al * bh) >> 16);
}

/// High word of a * b, rounded (Exact) or as umul32_high_approx.
template <bool Exact>
constexpr std::uint32_t umul32_high(std::uint32_t a, std::uint32_t b) {
  if constexpr (Exact) {
    return microkf::detail::umul32_high_rounded(a, b);
  } else {
    return umul32_high_approx(a, b);
  }
}

struct SinCos {
  microkf::detail::UnitValue sin, cos;
};

template <int Terms>
constexpr SinCos sin_cos_binary_angle(std::uint32_t phase) {
  using microkf::detail::umul32_high_rounded;
  const std::uint32_t octant = phase >> 29;
  std::uint32_t within = phase & 0x1FFFFFFFu;  // 2^29 = pi/4
  if (octant & 1u) within = 0x20000000u - within;
  std::uint64_t sin_theta = microkf::detail::sqrt_half_q32, cos_theta = microkf::detail::sqrt_half_q32;
  if (within != 0x20000000u) {
    const std::uint32_t u = within << 3;
    const std::uint32_t v = umul32_high_rounded(u, u);
    std::uint32_t p = microkf::detail::sin_coefficients_q32[Terms - 1];
    std::uint32_t q = microkf::detail::cos_coefficients_q32[Terms - 1];
    for (int k = Terms - 2; k >= 0; --k) {
      p = microkf::detail::sin_coefficients_q32[k] - umul32_high_rounded(v, p);
      q = microkf::detail::cos_coefficients_q32[k] - umul32_high_rounded(v, q);
    }
    sin_theta = umul32_high_rounded(u, p);
    cos_theta = (std::uint64_t{1} << 32) - umul32_high_rounded(v, q);
  }
  // Octants 1, 2, 5, 6 lie nearer the y axis: sin(phase) = +-cos(theta) there (as
  // sin_binary_angle); cos(phase) = sin(phase + quarter turn) takes the other polynomial
  // wherever sin takes one, with the sign of octant + 2.
  const bool swap = ((octant + 1u) >> 1) & 1u;
  const std::uint64_t sm = swap ? cos_theta : sin_theta;
  const std::uint64_t cm = swap ? sin_theta : cos_theta;
  return {{sm, octant >= 4 && sm != 0}, {cm, ((octant + 2u) & 7u) >= 4 && cm != 0}};
}

}  // namespace fast_detail

template <class T, class Enable = void>
struct FastTiltScalar;

/// float and double.
template <class T>
struct FastTiltScalar<T, std::enable_if_t<std::is_floating_point_v<T>>> {
  using Variance = T;
  static constexpr bool is_fixed_point = false;

  static constexpr Variance variance(double v) { return static_cast<T>(v); }
  static bool finite(T v) { return std::isfinite(v); }
  static bool finite_variance(Variance v) { return std::isfinite(v); }
  static constexpr Variance min_noise(double) { return T(0); }

  /// A variance held at the accumulator's resolution (IEEE: itself), and back.
  static Variance fine(T v) { return v; }
  static T coarse(Variance v) { return v; }
  /// a * b at the accumulator's resolution, and a * v for v held at it.
  static Variance mul_fine(T a, T b) { return a * b; }
  static T mul_unit_by_fine(T u, Variance v) { return u * v; }

  /// Everything accumulated (min_noise = 0: IEEE types resolve any variance).
  static T release(Variance& pending, Variance) {
    const T q = pending;
    pending = T(0);
    return q;
  }

  /// Angle unit: for IEEE types the stored angle is in radians (TiltUnits<T>).
  static void sin_cos(T theta, std::uint64_t /*phase_per_raw*/, T& s, T& c) {
    if constexpr (std::is_same_v<T, float>) {
      const fast_detail::SinCos sc =
          fast_detail::sin_cos_binary_angle<6>(fast_detail::float_binary_angle(theta));
      s = fast_detail::unit_value_to_float(sc.sin);
      c = fast_detail::unit_value_to_float(sc.cos);
    } else {
      using std::cos;
      using std::sin;
      s = sin(theta);
      c = cos(theta);
    }
  }
  static constexpr std::uint64_t phase_per_raw(double /*angle_unit*/) { return 0; }

  static T add(T a, T b) { return a + b; }
  static T sub(T a, T b) { return a - b; }
  static T mul(T a, T b) { return a * b; }
  static T mul_unit(T a, T u) { return a * u; }

  /// k = a / S for the two rows of P h^T; S > 0 is checked by the caller. IEEE types hold the
  /// gains as they are (gain_bits = 0); mul_gain(a, k) = a k, mul_gain_fine(a, k) = a k.
  static constexpr int gain_bits = 0;
  static void gains(T a0, T a1, T s, T& k0, T& k1) {
    k0 = a0 / s;
    k1 = a1 / s;
  }
  static T mul_gain(T a, T k) { return a * k; }
  static T mul_gain_unit(T a, T k) { return a * k; }
  static Variance mul_gain_fine(T a, T k) { return a * k; }
};

/// Fixed<I, F>.
template <int I, int F>
struct FastTiltScalar<microkf::Fixed<I, F>, void> {
  using T = microkf::Fixed<I, F>;
  /// 2^-(F+16) per unit: 16 fraction bits below T's own.
  using Variance = std::int64_t;
  static constexpr int extra_bits = 16;
  static constexpr bool is_fixed_point = true;

  /// A variance in stored units as the accumulator holds it (compile time or host only).
  static constexpr Variance variance(double v) {
    return fast_detail::round_to_int64(v * static_cast<double>(std::int64_t{1} << (F + extra_bits)));
  }
  static constexpr bool finite(T) { return true; }
  static constexpr bool finite_variance(Variance) { return true; }
  static constexpr Variance min_noise(double v) { return variance(v); }

  /// A variance held at the accumulator's resolution: the raw word with 16 more fraction bits.
  static Variance fine(T v) { return shifted_up(v.raw()); }
  /// Rounded to T (to nearest, ties up), saturated with the flag raised.
  static T coarse(Variance v) {
    const Variance whole = (v + (Variance{1} << (extra_bits - 1))) >> extra_bits;
    if (whole > microkf::detail::raw_max) return saturated(false);
    if (whole < microkf::detail::raw_min) return saturated(true);
    return T::from_raw(static_cast<std::int32_t>(whole));
  }
  /// The exact product a * b at the accumulator's resolution (2^-(F+16)): raw(a) raw(b) is
  /// 2^-2F, so for F = 16 it is the accumulator's unit already; for F > 16 it is rounded.
  static Variance mul_fine(T a, T b) {
    static_assert(F >= extra_bits, "mul_fine keeps 2F >= F + 16 fraction bits");
    const std::uint64_t m = microkf::detail::umul32_wide(microkf::detail::magnitude32(a.raw()),
                                                         microkf::detail::magnitude32(b.raw()));
    std::uint64_t q = m;
    if constexpr (F > extra_bits) q = microkf::detail::round_shift_half_away<F - extra_bits>(m);
    const auto v = static_cast<Variance>(q);  // < 2^62
    return (a.raw() < 0) != (b.raw() < 0) ? -v : v;
  }

  /// u * v for |u| < 1 (F'(0,1)) and v at the accumulator's resolution, rounded to T (to
  /// nearest, ties away from zero): with |v| = vh 2^32 + vl, vl = vm 2^16 + vn and m = |u| < 2^16,
  ///   round(m |v| / 2^32) = m vh + (m vm + (m vn >> 16) + 2^15) >> 16,
  /// three MULS whose sums stay below 2^32. Saturates (with the flag) only if |v| >= 2^47.
  static T mul_unit_by_fine(T u, Variance v) {
    static_assert(F == extra_bits, "mul_unit_by_fine is written for q16_16");
    const std::uint32_t m = microkf::detail::magnitude32(u.raw());
    const auto mv = static_cast<std::uint64_t>(v < 0 ? -v : v);
    const auto vh = static_cast<std::uint32_t>(mv >> 32), vl = static_cast<std::uint32_t>(mv);
    const bool negative = (u.raw() < 0) != (v < 0);
    if (vh >= 0x8000u || m >= 0x10000u) return saturated(negative);
    const std::uint32_t t = m * (vl >> 16) + ((m * (vl & 0xFFFFu)) >> 16) + 0x8000u;
    const std::uint32_t r = m * vh + (t >> 16);
    return T::from_raw(static_cast<std::int32_t>(negative ? 0u - r : r));
  }

  /// The representable part of `pending` once it reaches `min_noise` (rounded to nearest; the
  /// remainder, within half an LSB, stays pending), else 0. Saturates at T::max() without
  /// raising the flag: the caller clips the noise to the variance ceiling anyway.
  [[gnu::noinline]] static T release(Variance& pending, Variance min_noise) {
    if (pending < min_noise) return T(0);
    const std::int64_t whole = (pending + (std::int64_t{1} << (extra_bits - 1))) >> extra_bits;
    const std::int32_t raw = whole > microkf::detail::raw_max ? microkf::detail::raw_max
                                                               : static_cast<std::int32_t>(whole);
    pending -= shifted_up(raw);
    return T::from_raw(raw);
  }

  /// round(unit * 2^(32 - F) / (2 pi) * 2^32): binary-angle units per raw word of a stored
  /// angle whose unit is `angle_unit` radians, with 32 fraction bits (compile time).
  static constexpr std::uint64_t phase_per_raw(double angle_unit) {
    return static_cast<std::uint64_t>(
        angle_unit * static_cast<double>(std::uint64_t{1} << (64 - F)) / (2.0 * 3.14159265358979323846) + 0.5);
  }

  /// sin and cos of the stored angle theta (raw r): phase = r * phase_per_raw / 2^32 modulo
  /// 2^32, i.e. bits 32..63 of the signed 32 x 64-bit product, rounded (as in
  /// microkf::detail::fixed_binary_angle, with the stored angle's unit folded in).
  [[gnu::noinline]] static void sin_cos(T theta, std::uint64_t phase_per_raw, T& s, T& c) {
    const auto raw = static_cast<std::uint32_t>(theta.raw());
    const auto c_low = static_cast<std::uint32_t>(phase_per_raw);
    const auto c_high = static_cast<std::uint32_t>(phase_per_raw >> 32);
    const std::uint64_t low_product = microkf::detail::umul32_wide(raw, c_low);
    std::uint32_t phase = static_cast<std::uint32_t>(low_product >> 32) + raw * c_high;
    if (theta.raw() < 0) phase -= c_low;
    phase += static_cast<std::uint32_t>(low_product) >> 31;
    const fast_detail::SinCos sc = fast_detail::sin_cos_binary_angle<(F <= 16 ? 4 : 6)>(phase);
    s = microkf::detail::fixed_from_unit<I, F>(sc.sin);
    c = microkf::detail::fixed_from_unit<I, F>(sc.cos);
  }

  /// a + b and a - b saturated (raising the flag): bit for bit the library's operators, with
  /// the overflow told from the signs in 32-bit words (a 64-bit sum and two 64-bit compares
  /// are a dozen instructions on ARMv6-M).
  static T add(T a, T b) {
    const auto ua = static_cast<std::uint32_t>(a.raw()), ub = static_cast<std::uint32_t>(b.raw());
    const std::uint32_t r = ua + ub;
    if (((ua ^ r) & (ub ^ r)) >> 31) return saturated(a.raw() < 0);  // both signs differ from r
    return T::from_raw(static_cast<std::int32_t>(r));
  }
  static T sub(T a, T b) {
    const auto ua = static_cast<std::uint32_t>(a.raw()), ub = static_cast<std::uint32_t>(b.raw());
    const std::uint32_t r = ua - ub;
    if (((ua ^ ub) & (ua ^ r)) >> 31) return saturated(a.raw() < 0);  // signs differ, r left a's
    return T::from_raw(static_cast<std::int32_t>(r));
  }

  /// a * b rounded to nearest, ties away from zero, saturated (raising the flag): bit for bit
  /// the library's operator*. With |a| = ah 2^16 + al and |b| = bh 2^16 + bl,
  ///   round(|a||b| / 2^F) = (ah bh 2^32 + (ah bl + al bh) 2^16 + al bl + 2^(F-1)) >> F,
  /// and when ah = bh = 0 (both magnitudes below 2^16 raw) only al bl remains: one MULS.
  static T mul(T a, T b) {
    const std::uint32_t ma = microkf::detail::magnitude32(a.raw());
    const std::uint32_t mb = microkf::detail::magnitude32(b.raw());
    const bool negative = (a.raw() < 0) != (b.raw() < 0);
    if constexpr (F == 16) {
      // In 32-bit words, with |a| = ah 2^16 + al <= |b| = bh 2^16 + bl:
      //   round(|a||b| / 2^16) = (al bl) >> 16 + bit 15 of al bl + al bh  [+ ah bl + ah bh 2^16],
      // the bracket only when |a| >= 1.0; the first three terms cannot exceed 32 bits, and any
      // carry in the bracket saturates.
      const std::uint32_t small = ma < mb ? ma : mb, large = ma < mb ? mb : ma;
      const std::uint32_t al = small & 0xFFFFu, ah = small >> 16;
      const std::uint32_t bl = large & 0xFFFFu, bh = large >> 16;
      const std::uint32_t low = al * bl;
      std::uint32_t m = (low >> 16) + ((low >> 15) & 1u) + al * bh;
      if (ah != 0) {
        const std::uint32_t high = ah * bh, cross = ah * bl, top = high << 16;
        bool carry = high > 0x8000u;  // 0x8000 itself may still give INT32_MIN
        m += cross;
        carry |= m < cross;
        m += top;
        carry |= m < top;
        if (carry) return saturated(negative);
      }
      // A negative result may reach 2^31 in magnitude (INT32_MIN), a positive one 2^31 - 1.
      if (m > 0x7FFFFFFFu + (negative ? 1u : 0u)) return saturated(negative);
      return T::from_raw(static_cast<std::int32_t>(negative ? 0u - m : m));
    } else {
      return T::make(microkf::detail::saturate_signed_magnitude(
          microkf::detail::round_shift_half_away<F>(microkf::detail::umul32_wide(ma, mb)), negative));
    }
  }

  /// a * u for |u| <= 1 (sin, cos, F'(0,1)): the same bits as mul(), from two MULS, since
  /// |a| u / 2^16 = ah u + (al u + 2^15) / 2^16 with al u + 2^15 < 2^32 and ah u <= 2^31. Only
  /// -32768 * -1 leaves the range.
  static T mul_unit(T a, T u) {
    if constexpr (F == 16) {
      const std::uint32_t ma = microkf::detail::magnitude32(a.raw());
      const std::uint32_t mu = microkf::detail::magnitude32(u.raw());  // <= 2^16
      const bool negative = (a.raw() < 0) != (u.raw() < 0);
      const std::uint32_t m = (ma >> 16) * mu + (((ma & 0xFFFFu) * mu + 0x8000u) >> 16);
      if (m > 0x7FFFFFFFu + (negative ? 1u : 0u)) return saturated(negative);
      return T::from_raw(static_cast<std::int32_t>(negative ? 0u - m : m));
    } else {
      return mul(a, u);
    }
  }

  /// x ~ 2^62 / d in Q30 for d in [2^31, 2^32) (i.e. 1/D, D = d 2^-32 in [1/2, 1)): a table
  /// start (relative error below 2^-7) and two Newton-Raphson steps x <- x (1 + e),
  /// e = 1 - D x, which square the error: 2^-14, then 2^-28 (plus the Q30 arithmetic's 2^-30).
  static std::uint32_t reciprocal_q30(std::uint32_t d) {
    std::uint32_t x = (std::uint32_t{1} << 30) +
                      (static_cast<std::uint32_t>(fast_detail::reciprocal_start[(d >> 25) & 63u]) << 14);
    for (int i = 0; i < 2; ++i) {
      // D x in Q32 is about 2^32; e = 1 - D x in Q32 as a signed word (|e| < 1/2).
      // (d x) >> 30 from the high word (x < 2^31, so d x < 2^63): the 3-MULS high word is
      // within 2 of exact, i.e. 2^-30 of D x; two steps end within 2^-27 of 1/D.
      const std::uint32_t high = fast_detail::umul32_high_approx(d, x);
      const std::uint32_t low_bits = static_cast<std::uint32_t>(d * x) >> 30;  // bits 30, 31 exactly
      const std::uint32_t dx = (high << 2) | low_bits;
      const auto e = static_cast<std::int32_t>(0u - dx);
      const std::uint32_t magnitude = e < 0 ? 0u - static_cast<std::uint32_t>(e) : static_cast<std::uint32_t>(e);
      const std::uint32_t correction = fast_detail::umul32_high_approx(x, magnitude);
      x = e < 0 ? x - correction : x + correction;
    }
    return x;
  }

  /// k0 = a0 / S, k1 = a1 / S from one reciprocal, held with gain_bits more fraction bits than
  /// T (2^-24 on q16_16): the bias gain of the tilt filter is only ~5e-4 in stored units at rest
  /// (36 LSB of q16_16), and a gain rounded to 1/36 is a systematic error of every bias update
  /// while it changes slowly. Range |k| < 2^(15 - gain_bits) = 128 (the tilt gains stay below 2).
  /// With S = d 2^-n (d normalised), a / S in these units is |a| x 2^(F + gain_bits + n - 62).
  static constexpr int gain_bits = 8;
  [[gnu::noinline]] static void gains(T a0, T a1, T s, T& k0, T& k1) {
    auto d = static_cast<std::uint32_t>(s.raw());   // S > 0: checked by the caller
    int n = 0;
    for (int step = 16; step >= 1; step >>= 1) {
      if (d < (std::uint32_t{1} << (32 - step))) {
        d <<= step;
        n += step;
      }
    }
    const std::uint32_t x = reciprocal_q30(d);
    const int shift = 62 - F - gain_bits - n;  // n <= 31 (raw >= 1): shift >= 7 - F + 16 >= 1
    k0 = scaled(a0, x, shift);
    k1 = scaled(a1, x, shift);
  }
  /// a k for a gain from gains(): round(a k / 2^(F + gain_bits)), saturated.
  [[gnu::noinline]] static T mul_gain(T a, T k) {
    const std::uint64_t m = microkf::detail::umul32_wide(microkf::detail::magnitude32(a.raw()),
                                                         microkf::detail::magnitude32(k.raw()));
    return T::make(microkf::detail::saturate_signed_magnitude(
        microkf::detail::round_shift_half_away<F + gain_bits>(m), (a.raw() < 0) != (k.raw() < 0)));
  }
  /// a k for a gain 0 <= k <= 1 (+ the reciprocal's 2^-26): |a k| <= |a| (+ 1 LSB), so the
  /// rounded product of the 64-bit magnitude fits one word: bits 24..55, plus bit 23.
  static T mul_gain_unit(T a, T k) {
    const std::uint64_t p = microkf::detail::umul32_wide(microkf::detail::magnitude32(a.raw()),
                                                         static_cast<std::uint32_t>(k.raw()));
    const auto m = static_cast<std::uint32_t>((p + (std::uint64_t{1} << (F + gain_bits - 1))) >> (F + gain_bits));
    const bool negative = a.raw() < 0;
    if (m > 0x7FFFFFFFu + (negative ? 1u : 0u)) return saturated(negative);
    return T::from_raw(static_cast<std::int32_t>(negative ? 0u - m : m));
  }
  /// a k at the accumulator's resolution 2^-(F+16): round(a k / 2^(F + gain_bits - 16)).
  [[gnu::noinline]] static Variance mul_gain_fine(T a, T k) {
    const std::uint64_t m = microkf::detail::umul32_wide(microkf::detail::magnitude32(a.raw()),
                                                         microkf::detail::magnitude32(k.raw()));
    const auto v = static_cast<Variance>(microkf::detail::round_shift_half_away<F + gain_bits - extra_bits>(m));
    return (a.raw() < 0) != (k.raw() < 0) ? -v : v;
  }

 private:
  /// v 2^16 as an int64, by a shift of the two's-complement word (an int64 multiply is a
  /// library call on ARMv6-M; shifting a negative value left is defined from C++20 on, and
  /// the unsigned detour gives the same bits in C++17).
  static Variance shifted_up(std::int32_t v) {
    return static_cast<Variance>(static_cast<std::uint64_t>(static_cast<Variance>(v)) << extra_bits);
  }

  /// The bound on the result's side, with the flag raised. Out of line and cold: it only runs
  /// when a step fails, and one copy serves every kernel inlined into the step.
  [[gnu::noinline, gnu::cold]] static T saturated(bool negative) {
    return T::make({negative ? microkf::detail::raw_min : microkf::detail::raw_max, true});
  }

  /// round(|a| x / 2^shift) with the sign of a, 7 <= shift <= 37 (q16_16): the 64-bit product
  /// shifted in 32-bit words (a variable 64-bit shift is a library call on ARMv6-M).
  static T scaled(T a, std::uint32_t x, int shift) {
    const std::uint64_t p = microkf::detail::umul32_wide(microkf::detail::magnitude32(a.raw()), x);
    const auto high = static_cast<std::uint32_t>(p >> 32), low = static_cast<std::uint32_t>(p);
    const int s1 = shift - 1;  // q = p >> (shift - 1), then (q + 1) >> 1 rounds half away
    std::uint32_t q;
    if (s1 >= 32) {
      q = high >> (s1 - 32);
    } else {
      if (high >> s1) return saturated(a.raw() < 0);  // q >= 2^32
      q = (high << (32 - s1)) | (low >> s1);
    }
    const std::uint32_t m = (q >> 1) + (q & 1u);
    const bool negative = a.raw() < 0;
    if (m > 0x7FFFFFFFu + (negative ? 1u : 0u)) return saturated(negative);
    return T::from_raw(static_cast<std::int32_t>(negative ? 0u - m : m));
  }
};

}  // namespace tilt
