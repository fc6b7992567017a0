// Inputs of the fast tilt step (FastTiltInput<T>, tilt_fast_filter.hpp), two ways:
//
//  * fast_tilt_input(StepInput, ...): from the runner's prepared input (tilt_input.hpp, SI
//    units, any Real), with the conversions of TiltRunner::step in Real; for IEEE T (the float
//    firmware) and for host comparisons.
//  * FastTiltRawInput: raw IMU words (sensor LSB) straight to FastTiltInput<q16_16> in integer
//    arithmetic only, equations (1)-(3) of tilt_input.hpp rearranged so that no square root or
//    division is spent on a quantity that is only ever squared or multiplied:
//        tan(phi) (gyr_y sin theta + gyr_z cos theta) = a_x (gyr_y a_y + gyr_z a_z) / |a_yz|^2 (1')
//        (dt |omega_perp| e)^2 = (dt e)^2 (gyr_y^2 + gyr_z^2)                                  (2')
//        r |a_yz|^2 = sigma_a^2 + (motion_gain d g)^2, compared with the cap before dividing   (3')
//    Two square roots (|a_yz| and |a|), four divides (five when tan(phi) is clipped).
//    All constants are formed in double by the constexpr constructor, so a constexpr
//    converter puts only integers into the firmware.
//
// Working units of FastTiltRawInput: accelerations in 2^12 calibrated LSB (a +-4 g sensor
// gives 2.0 per g, q16_16 resolution 1/16 LSB), gyro rates in 2^12 LSB; both exact on entry.
// Calibration (TiltParams::acc_offset_y/z, acc_scale): the offsets are subtracted in whole
// LSB (rounded: 0.6 mg at most on the LSM6DS3's 0.122 mg/LSB), and since dividing a_y, a_z by
// the common scale s is the same as multiplying a_x by s in units of LSB / s, s multiplies a_x.
#pragma once

#include "tilt_fast_filter.hpp"
#include "tilt_input.hpp"
#include "tilt_params.hpp"
#include "tilt_units.hpp"

#include <microkf/detail/fixed_divide.hpp>
#include <microkf/detail/integer_sqrt.hpp>
#include <microkf/scalar/fixed.hpp>

#include <cmath>
#include <cstdint>

namespace tilt {

/// The runner's conversions (TiltRunner::step) from a prepared input to stored units, in Real.
template <class Real>
struct FastTiltInputScales {
  Real angle_per_step;  ///< dt / A: rad/s -> stored angle per step (B = dt / dt_nominal folded in)
  Real angle_var;       ///< c / A^2: rad^2 -> stored angle variance (Q and the tangential R)
  Real direction;       ///< 1 / A: the in-plane accelerometer direction in stored angle units

  template <class T>
  static constexpr FastTiltInputScales make(const FastTiltConfig<T>& k) {
    const Units& u = k.units;
    return {Real(u.dt_nominal / u.angle), Real(u.cov_scale / (u.angle * u.angle)),
            Real(1.0 / u.angle)};
  }
};

template <class T, class Real>
FastTiltInput<T> fast_tilt_input(const StepInput<Real>& in, const TiltParams& p,
                                 const FastTiltInputScales<Real>& k) {
  using std::sqrt;
  using Scalar = FastTiltScalar<T>;
  FastTiltInput<T> out;
  out.u = T(k.angle_per_step * in.rate);
  if constexpr (Scalar::is_fixed_point) {
    out.q_angle = Scalar::variance(static_cast<double>(k.angle_var * in.q_angle));
  } else {
    out.q_angle = static_cast<T>(k.angle_var * in.q_angle);
  }
  const Real norm = sqrt(in.acc_y * in.acc_y + in.acc_z * in.acc_z);
  const Real scale = norm > Real(0) ? k.direction / norm : Real(0);
  out.z_y = T(scale * in.acc_y);
  out.z_z = T(scale * in.acc_z);
  out.r = T(k.angle_var * angle_variance(in, p));
  return out;
}

/// round(numerator / divisor) with a sign, saturated, as the library's fixed-point divide does
/// it on this target (32-step shift-subtract on ARMv6-M, a 64-bit divide elsewhere: the same
/// bits). The quotient must fit int32 for the result to be exact.
inline microkf::detail::RawResult divide_rounded(std::uint64_t numerator, std::uint32_t divisor,
                                                 bool negative) {
#if MICROKF_FIXED_SHIFT_SUBTRACT_DIVIDE
  return microkf::detail::fixed_divide_magnitude_shift_subtract(
      static_cast<std::uint32_t>(numerator >> 32), static_cast<std::uint32_t>(numerator), divisor,
      negative);
#else
  return microkf::detail::fixed_divide_magnitude_portable(numerator, divisor, negative);
#endif
}

/// Raw sensor words to FastTiltInput<q16_16>, integer arithmetic only (see the file comment).
///
/// Where precision is made: squares and the norms |a_yz|, |a| come from the integer LSB exactly
/// (one rounded integer square root each, |a_yz| with 8 fraction bits of an LSB); the tilt
/// correction of (1') is formed in gyro LSB with 16 fraction bits by one 64/32-bit divide and
/// turned into the angle increment with a 32-bit-fraction constant, so at rest (where it is a
/// few hundredths of an LSB) it keeps its relative precision; the direction 1 / (A |a_yz|) is
/// one 64/32-bit divide to 2^-16 of its ~1000.
class FastTiltRawInput {
 public:
  using T = microkf::q16_16;

  /// p: the tilt parameters; dt: the step period (s); gyro and accel sensitivities in rad/s
  /// and m/s^2 per LSB. The angle increment per gyro LSB, dt rad_s_per_lsb / A, must stay
  /// below 1 (0.024 for the LSM6DS3 at +-500 dps and 26 Hz on q16_16).
  constexpr FastTiltRawInput(const TiltParams& p, double dt, double gyro_rad_s_per_lsb,
                             double accel_m_s2_per_lsb) {
    const Units u = TiltUnits<T>::make(dt, p.gravity, false);
    const double A = u.angle, c = u.cov_scale, g = p.gravity;
    const double lsb_unit = 4096.0;                     // working units: 2^12 LSB
    const double s = p.acc_scale;
    const double ka = lsb_unit * accel_m_s2_per_lsb / s;  // m/s^2 per working accel unit
    const double kg = lsb_unit * gyro_rad_s_per_lsb;      // rad/s per working gyro unit
    offset_y_ = static_cast<std::int32_t>(fast_detail::round_to_int64(p.acc_offset_y / accel_m_s2_per_lsb));
    offset_z_ = static_cast<std::int32_t>(fast_detail::round_to_int64(p.acc_offset_z / accel_m_s2_per_lsb));
    scale_x_ = T(s);
    // | |a| - g | / g from 256 |a| in LSB: d = delta256 / g256.
    const double g256 = 256.0 * g * s / accel_m_s2_per_lsb;
    gravity256_ = static_cast<std::int32_t>(g256 + 0.5);
    limit_ = T(p.max_out_of_plane_tan);
    has_limit_ = p.max_out_of_plane_tan > 0;
    // direction = (1/A) / |a_yz| with |a_yz| = n256 / (256 * 4096): raw = 2^16 2^20 / (A n256).
    direction_num_ = static_cast<std::uint64_t>(65536.0 * 1048576.0 / A + 0.5);
    angle_per_lsb_q32_ = static_cast<std::uint32_t>(gyro_rad_s_per_lsb * dt / A * 4294967296.0 + 0.5);
    // (2'): c / A^2 (dt kg e)^2 w2 = (sqrt(c) dt kg / A * e)^2 w2, w2 in working units^2, with
    // e = model_error_gain d + clipped; the d part per unit of delta256 with 32 more bits.
    const double motion_noise = fast_detail::constexpr_sqrt(c) * dt * kg / A;
    motion_noise_ = T(motion_noise);
    noise_per_delta_q32_ = q32(motion_noise * p.model_error_gain * 65536.0 / g256);
    base_noise_ = FastTiltScalar<T>::variance(c / (A * A) * p.gyro_noise_density * p.gyro_noise_density * dt);
    // (3'): R = c / A^2 (sigma_a^2 + (motion_gain d g)^2) / (ka^2 |a_yz|^2), |a_yz| working.
    const double kr = c / (A * A * ka * ka);
    white_var_num_ = T(kr * p.accel_noise * p.accel_noise);
    motion_var_per_delta_q32_ = q32(fast_detail::constexpr_sqrt(kr) * p.motion_gain * g * 65536.0 / g256);
    const double cap = c / (A * A) * p.max_angle_sigma * p.max_angle_sigma;
    var_cap_ = T(cap);
    sigma_cap_ = T(fast_detail::constexpr_sqrt(cap));
  }

  /// gyro[3], accel[3]: raw words, sensor frame (rotation about x).
  FastTiltInput<T> convert(const std::int16_t gyro[3], const std::int16_t accel[3]) const {
    using microkf::abs;
    using M = FastTiltScalar<T>;
    namespace d = microkf::detail;
    // Calibrated accelerometer in LSB (y, z) and a_x times the common scale (1/16 LSB).
    const std::int32_t ay = clamp16(accel[1] - offset_y_), az = clamp16(accel[2] - offset_z_);
    const T ax = M::mul(working(accel[0]), scale_x_);
    const std::int32_t ax_lsb = clamp16((ax.raw() + 8) >> 4);
    const std::int32_t gx = gyro[0], gy = gyro[1], gz = gyro[2];

    const auto yz2 = static_cast<std::uint32_t>(ay * ay) + static_cast<std::uint32_t>(az * az);
    const std::uint32_t n2 = yz2 + static_cast<std::uint32_t>(ax_lsb * ax_lsb);
    const auto n256 = static_cast<std::uint32_t>(d::isqrt64_rounded(std::uint64_t{yz2} << 16));  // 256 |a_yz|
    const T norm_yz = T::from_raw(static_cast<std::int32_t>((n256 + 8u) >> 4));
    const T yz2_w = T::from_raw(static_cast<std::int32_t>((yz2 + 128u) >> 8));  // working units^2
    // d = | |a| - g | / g enters only through constant multiples, formed from delta256 directly
    // (d itself in q16_16 would keep 2 digits at rest, where d ~ 0.001).
    const auto norm256 = static_cast<std::int32_t>(d::isqrt64_rounded(std::uint64_t{n2} << 16));
    const auto delta256 = static_cast<std::uint32_t>(norm256 > gravity256_ ? norm256 - gravity256_
                                                                            : gravity256_ - norm256);

    // (1') tilt correction t = tan(phi) (gyr_y sin theta + gyr_z cos theta) in gyro LSB, Q16.
    std::int32_t t = 0;
    T clipped = T(0), to_out = T(0);
    if (yz2 != 0) {
      const std::int64_t dot = std::int64_t{gy * ay} + std::int64_t{gz * az};  // LSB^2, each < 2^30
      const auto dot_m = static_cast<std::uint32_t>(dot < 0 ? -dot : dot);  // < 2^31
      const T abs_x = abs(ax);
      if (!has_limit_) {
        // 1-axis model: no correction, no model error from it.
      } else if (M::mul(limit_, norm_yz) >= abs_x) {
        // a_x dot / |a_yz|^2: |.| <= tan(30 deg) |omega| < 2^15 LSB, so the Q16 quotient fits.
        const std::uint64_t num = d::umul32_wide(static_cast<std::uint32_t>(ax_lsb < 0 ? -ax_lsb : ax_lsb), dot_m);
        t = divide_rounded(num << 16, yz2, (ax_lsb < 0) != (dot < 0)).raw;
      } else {
        // +-limit dot / |a_yz| (x axis beyond the limit), and the clipped part of tan(phi).
        const std::uint64_t num = d::umul32_wide(static_cast<std::uint32_t>(limit_.raw()), dot_m) << 8;
        t = divide_rounded(num, n256, (ax.raw() < 0) != (dot < 0)).raw;
        clipped = abs_x / norm_yz - limit_;
      }
      to_out = T::make(divide_rounded(direction_num_, n256, false));
    } else if (has_limit_) {
      clipped = T(1);  // x axis vertical: the in-plane angle is undefined; distrust the model
    }
    // u = (gyr_x - t) dt / A per LSB, from 16 + 32 fraction bits, rounded to nearest. gyr_x is
    // scaled by a product: a left shift of a negative value is undefined before C++20.
    const std::int64_t rate_q16 = std::int64_t{gx} * 65536 - t;
    const auto rate_m = static_cast<std::uint32_t>(rate_q16 < 0 ? -rate_q16 : rate_q16);
    const std::uint64_t u_m = (d::umul32_wide(rate_m, angle_per_lsb_q32_) + (std::uint64_t{1} << 31)) >> 32;
    const T u = T::make(d::saturate_signed_magnitude(u_m, rate_q16 < 0));

    // (2') angle process noise, in the accumulator's units (16 bits below q16_16's).
    const auto w2 = static_cast<std::uint32_t>(gy * gy) + static_cast<std::uint32_t>(gz * gz);  // LSB^2
    const T m = M::add(T::make(d::saturate_signed_magnitude(mul_q32(delta256, noise_per_delta_q32_), false)),
                       M::mul(motion_noise_, clipped));
    // m^2 w2 in the accumulator's 2^-32 from the exact m^2 (2^-32) and w2 (2^-24 working
    // units^2), so that a small m times a large rate keeps its precision.
    const std::uint64_t m2 = d::umul32_wide(static_cast<std::uint32_t>(m.raw()),
                                            static_cast<std::uint32_t>(m.raw()));
    std::uint64_t qm;
    if (m2 < (std::uint64_t{1} << 32)) {
      qm = (d::umul32_wide(static_cast<std::uint32_t>(m2), w2) + (1u << 23)) >> 24;
    } else {
      const std::uint64_t m2_q16 = (m2 + (1u << 15)) >> 16;  // |m| >= 1
      const auto m2_low = static_cast<std::uint32_t>(m2_q16 > 0x7FFFFFFFu ? 0x7FFFFFFFu : m2_q16);
      qm = (d::umul32_wide(m2_low, w2) + (1u << 7)) >> 8;  // beyond the ceiling when clamped
    }
    static_assert(FastTiltScalar<T>::extra_bits == 16, "the accumulator holds 2^-32 of q16_16");
    const FastTiltScalar<T>::Variance q_angle = base_noise_ + static_cast<std::int64_t>(qm);

    // (3') variance of the tangential row, white part plus motion part, at most the cap; each
    // part is compared with the cap before it is divided out, so nothing saturates.
    T r = var_cap_;
    const bool white_fits = d::umul32_wide(static_cast<std::uint32_t>(var_cap_.raw()),
                                           static_cast<std::uint32_t>(yz2_w.raw())) >
                            (std::uint64_t{static_cast<std::uint32_t>(white_var_num_.raw())} << 16);
    const T mv = T::make(d::saturate_signed_magnitude(mul_q32(delta256, motion_var_per_delta_q32_), false));
    if (yz2 != 0 && white_fits && mv < M::mul(sigma_cap_, norm_yz)) {
      const T white = white_var_num_ / yz2_w;
      const T motion = mv / norm_yz;
      const T sum = M::add(white, M::mul(motion, motion));
      if (sum < var_cap_) r = sum;
    }
    // Built whole at the end (no zero-initialisation of the struct first).
    return {u, q_angle, M::mul(to_out, working(ay)), M::mul(to_out, working(az)), r};
  }

 private:
  /// A positive constant with 32 fraction bits (compile time).
  static constexpr std::uint64_t q32(double v) { return static_cast<std::uint64_t>(v * 4294967296.0 + 0.5); }
  /// round(x k / 2^32) for a Q32 constant k, from 32 x 32-bit products.
  static std::uint64_t mul_q32(std::uint32_t x, std::uint64_t k) {
    const std::uint64_t whole = microkf::detail::umul32_wide(x, static_cast<std::uint32_t>(k >> 32));
    const std::uint64_t part = microkf::detail::umul32_wide(x, static_cast<std::uint32_t>(k));
    return whole + ((part + (std::uint64_t{1} << 31)) >> 32);
  }

  static T working(std::int32_t lsb) {
    return T::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(lsb) << 4));
  }
  static std::int32_t clamp16(std::int32_t v) { return v > 32767 ? 32767 : (v < -32767 ? -32767 : v); }

  std::int32_t offset_y_ = 0, offset_z_ = 0, gravity256_ = 0;
  T scale_x_, limit_, motion_noise_, white_var_num_, var_cap_, sigma_cap_;
  std::uint64_t direction_num_ = 0, noise_per_delta_q32_ = 0, motion_var_per_delta_q32_ = 0;
  std::uint32_t angle_per_lsb_q32_ = 0;
  FastTiltScalar<T>::Variance base_noise_ = 0;
  bool has_limit_ = true;
};

}  // namespace tilt
