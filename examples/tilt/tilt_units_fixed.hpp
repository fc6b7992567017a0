// TiltUnits for the fixed-point scalars q16_16 and q1_31 (see tilt_units.hpp for the why).
//
// q16_16 (resolution 2^-16, range +-32768):
//   angle 2^-11 rad (+-pi = +-6434, resolution 1.4e-5 deg), bias 2^-9 rad/s, accel 2^-6 m/s^2,
//   covariance scale 1/2. Powers of two keep unit conversions exact. Sizes at 285.7 Hz:
//   R of the accelerometer angle from (0.29 deg)^2 = 220 up to the (5 deg)^2 cap = 16,000
//   (< 32,768 with P added), steady-state P_theta ~ 0.06 (4,000 LSB), process noise per step
//   ~1e-4 (6 LSB: accumulated to >= 16 LSB before it is added, see tilt_runner.hpp).
//   Bias unit schedule (tilt_runner.hpp): at rest P_b is ~60 LSB in 2^-9 rad/s; the runner
//   refines the unit while P'_b <= 1,024, |b'| <= 4,096, |K'_b| <= 1 (K'_b |y'| within half a
//   turn, 6,434) and |F'(0,1)| >= 2^-10 (64 LSB: at most 0.8% relative error of the bias
//   coefficient): at 285.7 Hz that is k = 2 (F'(0,1) = 229 LSB), at 26 Hz k = 6.
// q1_31 (resolution 2^-31, range [-1, 1)):
//   angle 2 pi rad (one turn, wrapped to +-1/2), bias 16 pi rad/s, accel 2 pi g / 0.999,
//   covariance scale 2^8 for the UKF and hybrid, 2^11 for the KF and EKF.
//   Why these: in stored units every Kalman gain must stay below 1, and the gain times the
//   measurement slope is P / (P + R / H^2) < 1. For the gravity measurement the slope
//   dz'/dtheta' = g A / G must itself be below 1, so it is set to 0.999 (G = 2 pi g / 0.999,
//   accelerations up to 6.3 g), and the angle gain stays below 1 whenever
//   P / (P + R / H^2) < 0.999, which the variance ceiling guarantees. The bias gain
//   dK_b/dtheta reaches sqrt(P_b0 / R) / 2 = 5.6 /s at start-up (P_b0 = (3 deg/s)^2,
//   R = (0.27 deg)^2): a bias unit of 8 turns/s keeps it at 0.7.
//   Sizes at c = 2^8 and 285.7 Hz: R of the angle from 1.4e-4 to the cap 0.049, steady-state
//   P_theta ~ 4e-7 (1,000 LSB), process noise per step ~3e-10 (0.6 LSB: accumulated to >= 16
//   LSB). The UKF bounds the scale from above: sigma points theta +- sqrt(3 c P_theta) at the
//   5 deg ceiling of P_theta reach 1/2 + 0.38 turn, still inside [-1, 1). Without sigma points
//   (KF, EKF) the bound is S = P + R < 1 at the two 5 deg caps: c = 2^11, 8 times finer, which
//   matters for the bias variance at rest (docs/tilt.md).
//   The bias unit of 8 turns/s is what start-up needs; at rest the bias variance is then
//   ~1.5 LSB (P_b falls from (3 deg/s)^2 to (0.005 deg/s)^2). The runner therefore refines the
//   bias unit by powers of two while |K'_b| <= 1/2, |b'| <= 3/8, P'_b <= 1/16 and
//   |F'(0,1)| >= 2^-16 hold (bias_shift_max = 8: down to 1/32 turn/s = 11.25 deg/s, where
//   F'(0,1) = -8 dt 2^-8 still has 2^17 LSB at 285.7 Hz; "Bias unit schedule" in
//   tilt_runner.hpp).
#pragma once

#include "tilt_units.hpp"

#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/fixed_trig.hpp>

#include <cstdint>

namespace tilt {

template <>
struct TiltUnits<microkf::q16_16> {
  using T = microkf::q16_16;
  static constexpr Units make(double dt_nominal, double gravity, bool sigma_points = true) {
    Units u{};
    (void)sigma_points;
    u.angle = 1.0 / 2048.0;
    u.bias = 1.0 / 512.0;
    u.accel = 1.0 / 64.0;
    (void)gravity;
    u.cov_scale = 0.5;
    u.min_noise = 16.0 / 65536.0;
    u.bias_shift_max = 6;
    u.bias_gain_max = 1.0;        // K'_b |y'| <= half a turn = 6,434 stays far inside the range
    u.bias_value_max = 4096.0;
    u.bias_var_max = 1024.0;
    u.bias_coefficient_min = 1.0 / 1024.0;  // F'(0,1) keeps 64 LSB (0.8% relative)
    u.dt_nominal = dt_nominal;
    return u;
  }
  static T half_turn(const Units& u) { return T(kPi / u.angle); }
  static T clamped(double v) { return T(v); }
  /// q16_16 sin/cos take radians: theta' * 2^-11 (rounded to the format's 1.5e-5 rad).
  static void sin_cos(const T& theta, const Units& u, T& s, T& c) {
    const T rad = theta * T(u.angle);
    s = microkf::sin(rad);
    c = microkf::cos(rad);
  }
  static T wrap(const T& theta, const Units& u) {
    const T half = half_turn(u);
    T w = theta;
    while (w > half) w = w - half - half;
    while (w <= -half) w = w + half + half;
    return w;
  }
};

template <>
struct TiltUnits<microkf::q1_31> {
  using T = microkf::q1_31;
  /// sigma_points: the filter draws sigma points from P (UKF, hybrid), which bounds c.
  static constexpr Units make(double dt_nominal, double gravity, bool sigma_points = true) {
    Units u{};
    u.angle = 2.0 * kPi;
    u.bias = 16.0 * kPi;
    u.accel = 2.0 * kPi * gravity / 0.999;
    if (sigma_points) {
      u.cov_scale = 256.0;
      u.spread_shift = 4; // sqrt(256) = 2^4: see GravityMeasurement
    } else {
      u.cov_scale = 2048.0;  // S = P + R <= 2 c (5 deg / 360 deg)^2 = 0.79 at both caps
    }
    u.min_noise = 16.0 / 2147483648.0;
    u.bias_shift_max = 8;
    u.bias_coefficient_min = 1.0 / 65536.0;  // F'(0,1) keeps 2^15 LSB (1.5e-5 relative)
    u.dt_nominal = dt_nominal;
    return u;
  }
  static T half_turn(const Units&) { return T(0.5); }
  /// 1 - 2^-31 for v >= 1 (the largest q1_31), without raising the overflow flag.
  static T clamped(double v) {
    return v >= 1.0 ? T::max() : (v < -1.0 ? T::lowest() : T(v));
  }
  /// q1_31 sin/cos take the angle in units of pi: 2 theta' (turns -> half turns). Doubling the
  /// raw word with unsigned overflow wraps it modulo one turn exactly, for any theta'.
  static void sin_cos(const T& theta, const Units&, T& s, T& c) {
    const auto doubled = static_cast<std::uint32_t>(theta.raw()) * 2u;
    const T pi_units = T::from_raw(static_cast<std::int32_t>(doubled));
    s = microkf::sin(pi_units);
    c = microkf::cos(pi_units);
  }
  /// Wrap to (-1/2, 1/2]: in turns, exact integer arithmetic on the raw word.
  static T wrap(const T& theta, const Units&) {
    const std::int32_t half = std::int32_t{1} << 30;
    std::int32_t r = theta.raw();
    if (r > half) {
      r -= half;
      r -= half;
    } else if (r <= -half) {
      r += half;
      r += half;
    }
    return T::from_raw(r);
  }
};

} // namespace tilt
