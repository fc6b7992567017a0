// Scaling policy of the tilt case study: the units in which a scalar type T stores each quantity.
//
// Stored value = physical value / unit. One model serves every scalar because the model never
// uses SI numbers directly: it asks TiltUnits<T> for the units and for the two operations whose
// form depends on them (sin/cos of a stored angle and wrapping a stored angle to one turn).
//
// Why units at all. Fixed point has a fixed absolute resolution (q16_16: 2^-16 over +-32768,
// q1_31: 2^-31 over [-1, 1)). A Kalman filter stores states AND covariances, and the covariance
// spans the square of the state's dynamic range: at 285.7 Hz the angle process noise per step is
// (0.112 deg/s * 3.5 ms)^2 = 1.5e-7 deg^2 while the accelerometer variance is ~0.1 deg^2 and the
// state must cover +-180 deg. The units below put every quantity where the type resolves it:
//
//   quantity            double/float   q16_16              q1_31
//   angle theta         1 rad          2^-11 rad           2 pi rad (one turn; |theta| <= 1/2)
//   gyro bias b         1 rad/s        2^-9 rad/s          16 pi rad/s (8 turns/s)
//   gyro input u        angle unit per nominal step (so B = dt / dt_nominal = 1 at the nominal
//                       rate: dt itself is never quantised into the gyro integration)
//   acceleration        1 m/s^2        2^-6 m/s^2          2 pi g / 0.999 (dz'/dtheta' <= 0.999)
//   covariance scale c  1              1/2                 2^8 (UKF, hybrid), 2^11 (KF, EKF)
//
// The covariance scale c multiplies P0, Q and R alike. The Kalman gain K = P H^T (H P H^T + R)^-1
// and hence every estimate of the KF and EKF are invariant to it (P, Q, R -> cP, cQ, cR leaves K
// unchanged), so c only moves the covariances up into the resolved range of q1_31: without it
// the steady-state angle variance (0.015 deg / 360 deg)^2 = 1.7e-9 would be 3.7 LSB. NIS and any
// innovation gate scale as 1/c. The UKF draws its sigma points from the stored P, so with c != 1
// its points spread sqrt(c) times wider than the physical uncertainty; the gravity measurement
// model undoes that for c = 4^k (tilt_model.hpp), so the UKF sees the physical spread too.
//
// q1_31 stores the angle in turns, not in units of pi: theta/pi would fill the whole range
// [-1, 1) and a saturating add at +-180 deg would clip instead of wrapping. In turns the state
// stays within +-1/2 after every step's wrap, sigma points and innovations may exceed it without
// saturating, and sin/cos (which take units of pi on q1_31) get 2 theta wrapped exactly by
// integer overflow of the raw value.
//
// Process noise smaller than `min_noise` (stored units) would round to zero on fixed point; the
// runners accumulate it over steps and add it once it reaches that size (variances add, so the
// covariance after k steps is the same; see tilt_runner.hpp).
#pragma once

#include <cmath>
#include <cstdint>

namespace tilt {

/// The units of one scalar type (all in SI per stored unit), see the table above.
struct Units {
  double angle = 1.0;       ///< rad per stored angle unit
  double bias = 1.0;        ///< rad/s per stored bias unit
  double accel = 1.0;       ///< m/s^2 per stored acceleration unit
  double cov_scale = 1.0;   ///< stored covariance = cov_scale * covariance in stored units
  double min_noise = 0.0;   ///< smallest stored Q diagonal entry worth passing to a predict
  double dt_nominal = 1.0;  ///< s; the gyro input is stored in angle units per nominal step
  /// log2(sqrt(cov_scale)) when cov_scale is a power of 4 above 1, else 0: the UKF's sigma
  /// points are then pulled back to the physical spread (GravityMeasurement, tilt_model.hpp).
  int spread_shift = 0;
  /// Finest bias unit the runner may switch to: bias / 2^bias_shift_max (0: the bias unit is
  /// fixed). See "Bias unit schedule" in tilt_runner.hpp.
  int bias_shift_max = 0;
  /// Bounds the schedule keeps in stored units: the bias gain |K'_b| (a power of two), the bias
  /// |b'|, its variance P'_b, and the smallest |F'(0,1)| = dt b_unit / A (its rounding is a
  /// relative error of the bias coefficient).
  double bias_gain_max = 0.5;
  double bias_value_max = 0.375;
  double bias_var_max = 0.0625;
  double bias_coefficient_min = 0.0;

  /// rad/s per stored gyro-input unit.
  constexpr double input() const { return angle / dt_nominal; }
};

constexpr double kPi = 3.14159265358979323846;

/// Primary template: IEEE float and double, SI units.
template <class T>
struct TiltUnits {
  static constexpr Units make(double dt_nominal, double gravity, bool sigma_points = true) {
    Units u{};
    u.dt_nominal = dt_nominal;
    (void)gravity;
    (void)sigma_points;
    return u;
  }
  /// Half a turn in stored angle units (the wrap limit).
  static T half_turn(const Units& u) { return T(kPi / u.angle); }
  /// The value nearest to v that T holds, without raising the overflow flag (1 is not a
  /// q1_31 number: F = [[1, .], [0, 1]] and B = 1 use 1 - 2^-31 there).
  static T clamped(double v) { return T(v); }
  /// sin and cos of a stored angle (any value, not only the wrapped range).
  static void sin_cos(const T& theta, const Units& u, T& s, T& c) {
    using std::cos;
    using std::sin;
    const T rad = theta * T(u.angle);
    s = sin(rad);
    c = cos(rad);
  }
  /// Wraps a stored angle into (-half turn, half turn].
  static T wrap(const T& theta, const Units& u) {
    const T half = half_turn(u);
    T w = theta;
    while (w > half) w = w - half - half;
    while (w <= -half) w = w + half + half;
    return w;
  }
};

} // namespace tilt
