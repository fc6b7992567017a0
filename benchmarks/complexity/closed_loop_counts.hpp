// Hand counts of the work a tilt firmware step does besides the filter's own equations (which
// complexity::step counts exactly): the tilt model's functions (examples/tilt/tilt_model.hpp),
// the runner around the filter (examples/tilt/tilt_runner.hpp, tilt_units.hpp,
// tilt_units_fixed.hpp, tilt_input.hpp's angle_variance) and, for the structure-aware variants,
// the whole step (examples/tilt/tilt_fast_filter.hpp, tilt_fast_scalar.hpp). Every figure is
// read off the code as written, one step after the first (which only initialises), per call of
// microkf_fw_step(); the comments cite the line of code each one counts.
//
// Not counted (what the error column then contains): loads, stores, copies and loop control;
// integer comparisons and shifts (the fixed-point wraps, the bias unit schedule's 64-bit
// tests); the library's own comparisons (finiteness and status checks, the covariance checks),
// which complexity.hpp does not count; the first step after a change of dt (set_dt, a few
// divides in double, once per run at a constant rate).
#pragma once

#include "microkf/complexity.hpp"
#include "microkf/mcu.hpp"

namespace microkf_bench {

namespace cx = microkf::complexity;

/// Operations of the model and runner in one step. `scalar` and `real` are in the classes of
/// complexity::Ops: `scalar` in the filter's type T (priced by its profile), `real` in the
/// runner's float (priced by the float profile; on a float filter both are float).
struct StepCounts {
  cx::Ops scalar{};
  cx::Ops real{};
  double real_compare = 0;     ///< float comparisons (T comparisons too when T is float)
  double to_scalar = 0;        ///< Fixed(float) conversions (fixed point only)
  double real_to_int64 = 0, int_to_real = 0;
  double square_to_real = 0;   ///< float(d * d) of a double parameter
  double half_turn = 0;        ///< pi / unit into T, at run time
  double unit_to_scalar = 0;   ///< a double unit into T, at run time
  double inverse_power = 0;    ///< q1_31(1 / 2^k), at run time
  // Trigonometry by operand class (float: newlib's cost depends on the operand).
  double sin_cos_zero = 0;     ///< sin and cos of exactly 0
  double sin_cos_spread = 0;   ///< of a sigma point's deviation, |x| <= 0.151 rad
  double sin_cos_frame = 0;    ///< of the predicted angle (the recording's angles)
  double atan2_frame = 0;      ///< of the recording's accelerometer (a_y, a_z)
};

enum class Kind { kf, ekf, ukf, hybrid };

inline bool is_fixed(microkf::mcu::Format f) {
  return f == microkf::mcu::Format::q16_16 || f == microkf::mcu::Format::q1_31;
}

/// TiltUnits<T>::sin_cos(theta): rad = theta * T(u.angle), then sin and cos
/// (tilt_units.hpp, tilt_units_fixed.hpp). q1_31 doubles the raw word instead (integer).
inline void count_sin_cos(StepCounts& c, microkf::mcu::Format f, double& trig_class) {
  trig_class += 1;
  if (f == microkf::mcu::Format::q1_31) return;
  c.unit_to_scalar += 1;                 // T(u.angle): u is the runner's run-time Units
  c.scalar += cx::Ops{0, 1, 0, 0};       // theta * T(u.angle)
}

/// TiltUnits<T>::wrap(theta): half = T(kPi / u.angle), two comparisons (w > half,
/// w <= -half). q1_31 compares raw words (integer, not counted). `first` tells whether the half
/// turn is formed: on float GCC forms kPi / u.angle once per step for the three inlined wraps of
/// the KF (units_ is not written between them); the q16_16 wrap is a function of its own and
/// forms it on every call.
inline void count_wrap(StepCounts& c, microkf::mcu::Format f, bool first) {
  if (f == microkf::mcu::Format::q1_31) return;
  if (f == microkf::mcu::Format::float32) {
    if (first) c.half_turn += 1;
    c.real_compare += 2;
  } else {
    c.half_turn += 1;  // integer comparisons of the raw words: not counted
  }
}

/// Model and runner of one generic tilt step (TiltRunner<K, T, float>::step, after the first).
inline StepCounts generic_step_counts(Kind k, microkf::mcu::Format f) {
  const bool fixed = is_fixed(f);
  StepCounts c;
  // ---- predict --------------------------------------------------------------------------
  c.real_compare += 1;                    // in.dt == last_dt_
  c.real += cx::Ops{2, 2, 0, 0};          // pending_q_angle_ += k * q, pending_q_bias_ += k * dt
  // release() of both accumulators (counted as released every step: the bias noise is, with
  // the bias unit schedule; the angle noise once it reaches min_noise):
  c.real_compare += 2;                    // pending >= min_noise_
  if (fixed) {
    c.real += 2 * cx::Ops{1, 2, 0, 0};    // pending * raw_per_unit_, Real(raw) * unit_per_raw_,
    c.real_to_int64 += 2;                 //   pending -= ...; static_cast<int64_t>(...)
    c.int_to_real += 2;                   //   Real(int32)
  } else {
    c.real += 2 * cx::Ops{1, 0, 0, 0};    // pending -= q (T(double(pending)) folds to nothing)
  }
  c.scalar += cx::Ops{2, 0, 0, 0};        // room = cap - P00, lack = floor - P11
  if (!fixed) c.real_compare += 2;        // q00 > room, lack > q11 (integer on fixed point)
  c.real += cx::Ops{0, 1, 0, 0};          // u(0) = T(k_input_ * in.rate)
  if (fixed) c.to_scalar += 1;
  if (fixed && (k == Kind::ekf || k == Kind::ukf)) c.to_scalar += 1;  // predict(.., T(in.dt))
  // process f of the UKF's predict at its 5 sigma points (TiltProcess::f):
  // next(0) = one x0 + b_in u + f_bias x1 (3 mul, 2 add), next(1) = one x1 (1 mul).
  if (k == Kind::ukf) c.scalar += 5 * cx::Ops{2, 4, 0, 0};

  // ---- update ---------------------------------------------------------------------------
  c.real += cx::Ops{1, 0, 0, 0};          // angle_variance: r_white + r_motion
  c.square_to_real += 1;                  //   Real(max_angle_sigma^2) from the double params
  c.real_compare += 1;                    //   r < cap
  if (fixed) {
    c.real += cx::Ops{0, 1, 0, 0};        // schedule_bias_unit: k_angle_var_raw_ * r_angle
    c.real_to_int64 += 1;                 //   static_cast<int64_t>(...)
  }
  if (k == Kind::kf) {
    c.atan2_frame += 1;                   // atan2(in.acc_y, in.acc_z)
    c.real += cx::Ops{0, 1, 0, 0};        // k_angle_ * atan2
    if (fixed) c.to_scalar += 1;          // T(...)
    count_wrap(c, f, true);               // wrap(prior)
    count_wrap(c, f, false);              // wrap(measured - wrap(prior))
    c.scalar += cx::Ops{2, 0, 0, 0};      // measured - ..., prior + ...
    c.real += cx::Ops{0, 1, 0, 0};        // R(0) = T(k_angle_var_ * r_angle)
    if (fixed) c.to_scalar += 1;
  } else {
    c.real += cx::Ops{1, 2, 0, 1};        // norm = sqrt(a_y^2 + a_z^2)
    c.real_compare += 1;                  // norm > 0
    c.real += cx::Ops{0, 0, 1, 0};        // k = k_accel_ / norm
    c.real += cx::Ops{0, 3, 0, 0};        // z(0) = T(k a_y), z(1) = T(k a_z), r = T(k' r_angle)
    if (fixed) c.to_scalar += 3;
    // rotate_measurement: sin_cos(center), then 4 mul, 2 add (z_c = Rot(-theta_c) z).
    count_sin_cos(c, f, c.sin_cos_frame);
    c.scalar += cx::Ops{2, 4, 0, 0};
    if (k == Kind::ekf) {
      // h(x) at the predicted x = center: delta = x(0) - center = 0 exactly; project():
      // g s, g c. Jacobian at the same x: sin_cos(0), slope c, T(0) - slope s.
      c.scalar += cx::Ops{1, 2, 0, 0};
      count_sin_cos(c, f, c.sin_cos_zero);
      c.scalar += cx::Ops{2, 2, 0, 0};
      count_sin_cos(c, f, c.sin_cos_zero);
    } else {
      // h at the 5 sigma points of the update (draw_sigma_points, unscented_transform.hpp):
      // chi_0 = x, chi_{1,3} = x +- U(0, :) (angle deviation +-sqrt(3 P00)), chi_{2,4} =
      // x +- U(1, :), whose angle entry is x(0) itself (U is upper triangular).
      for (int i = 0; i < 5; ++i) {
        c.scalar += cx::Ops{1, 2, 0, 0};  // delta = x(0) - center; g s, g c
        count_sin_cos(c, f, i == 1 || i == 3 ? c.sin_cos_spread : c.sin_cos_zero);
        if (f == microkf::mcu::Format::q1_31) {
          // spread_shift = 4 (c = 2^8): pulled = delta * T(1 / 2^4); d(1) -= g; 4 doublings
          // of d; d(1) += g (GravityMeasurement::h).
          c.inverse_power += 1;
          c.scalar += cx::Ops{1 + 8 + 1, 1, 0, 0};
        }
      }
    }
  }
  // ---- keep the angle within one turn ----------------------------------------------------
  count_wrap(c, f, k != Kind::kf);
  if (!fixed) c.real_compare += 1;        // wrapped != x(0)
  return c;
}

/// The structure-aware step (FastTiltFilter<T>::step, after the first): the counts of
/// tilt_fast_filter.hpp, (P1)-(P2) and (U1)-(U4), with its checks.
struct FastCounts {
  // float: add/sub, mul, div; q16_16: the kernels of FastTiltScalar<q16_16>.
  double add = 0, mul = 0, div = 0;
  double compare = 0, isfinite = 0;     // float only (fixed point: integer tests)
  double mul_unit = 0, mul_unit_by_fine = 0, mul_gain = 0, mul_gain_unit = 0, mul_gain_fine = 0;
  double release = 0, gains = 0, sin_cos = 0;
};

inline FastCounts fast_step_counts(microkf::mcu::Format f) {
  FastCounts c;
  // Additions and subtractions in T, the same on both scalars:
  //   predict: room = cap - p00; theta + u, + bias f; p01 + f p11; p01 + t, p00 + .., + q (7)
  //   update: z_y c - z_z s; p00 + r; theta + y k0; bias + y k1; p00 - ..; p01 - .. (6)
  // (the Variance sums pending + q, p11 + q_bias, p11 - .. are int64 on q16_16: not counted;
  // on float they are float: 3 more).
  c.add = 13;
  c.sin_cos = 1;                        // M::sin_cos(theta)
  if (f == microkf::mcu::Format::float32) {
    c.add += 3;
    // bias f, f p11, (p01 + t) f; z_y c, z_z s; y k0, y k1, p01 k1, p00 k0, p01 k0
    c.mul = 10;
    c.div = 2;                          // gains: a0 / s, a1 / s
    // q_angle > room, floor > p11, S > 0, in.r < 0, q_angle < 0, p00 > 0, p11 > 0, and the
    // wrap's theta > half, theta <= -half
    c.compare = 9;
    c.isfinite = 9;                     // u, z_y, z_z, r, q_angle; theta, bias, p01, p11
  } else {
    c.mul_unit = 4;                     // bias f, (p01 + t) f, z_y c, z_z s
    c.mul_unit_by_fine = 1;             // f p11
    c.mul_gain_unit = 3;                // y k0, p00 k0, p01 k0
    c.mul_gain = 1;                     // y k1
    c.mul_gain_fine = 1;                // p01 k1
    c.release = 1;                      // M::release(pending_angle)
    c.gains = 1;                        // M::gains(p00, p01, S)
  }
  return c;
}

} // namespace microkf_bench
