// The tilt model: state x = [theta, b] (angle, gyro bias), input u = in-plane gyro rate.
//
// All matrices are in the stored units of TiltUnits<T> (tilt_units.hpp); in SI they read
//   process      theta_k = theta_{k-1} + dt (u_k - b_{k-1}),   b_k = b_{k-1}
//                F = [[1, -dt], [0, 1]],  B = [[dt], [0]],  Q = diag(q_angle, K^2 dt)
//   (a) angle    z = theta (the accelerometer angle atan2(a_y, a_z)),  H = [1, 0]
//   (b) gravity  z = g [sin theta, cos theta] (accelerometer y and z),
//                H = dh/dx = g [[cos theta, 0], [-sin theta, 0]]
//                (evaluated in a frame turned by the predicted angle, see GravityMeasurement)
// With stored values theta' = theta / A, b' = b / Bb, u' = u dt_nominal / A, z' = z / G and a
// covariance scale c (tilt_units.hpp), the same equations become
//   F' = [[1, -dt Bb / A], [0, 1]],  B' = [[dt / dt_nominal], [0]],  Q' = c diag(q / A^2, ...)
//   h'(x') = (g / G) [sin(A theta'), cos(A theta')],  H' = (g A / G) [[cos, 0], [-sin, 0]].
// The model holds its coefficients as T, computed once per dt in double/float, so no quantised
// dt ever enters the gyro integration. No heap, no exceptions, no iostream: this header is
// compiled unchanged into the Cortex-M0+ firmware.
#pragma once

#include "tilt_units.hpp"
#include "tilt_units_fixed.hpp"

#include <microkf/scalar/eigen.hpp> // Eigen::NumTraits for the fixed-point scalars

#include <Eigen/Core>

namespace tilt {

template <class T>
using TiltState = Eigen::Matrix<T, 2, 1>;
template <class T>
using TiltMatrix = Eigen::Matrix<T, 2, 2>;
template <class T>
using TiltInputVector = Eigen::Matrix<T, 1, 1>;

/// Process model x_k = f(x_{k-1}, u_k): linear, so f, its Jacobian and (F, B) agree exactly.
/// The runner sets dt and Q before each predict (time-varying model).
template <class T>
struct TiltProcess {
  T one = TiltUnits<T>::clamped(1.0);  ///< F'(0,0) = F'(1,1) (1 - 2^-31 on q1_31)
  T b_in = one;      ///< B'(0): dt / dt_nominal
  T f_bias = T(0);   ///< F'(0,1): -dt Bb / A
  TiltMatrix<T> q = TiltMatrix<T>::Zero();

  void set_dt(double dt, const Units& u) {
    b_in = TiltUnits<T>::clamped(dt / u.dt_nominal);
    f_bias = TiltUnits<T>::clamped(-dt * u.bias / u.angle);
  }

  TiltState<T> f(const TiltState<T>& x, const TiltInputVector<T>& u, const T& /*dt*/) const {
    TiltState<T> next;
    next(0) = one * x(0) + b_in * u(0) + f_bias * x(1);  // exactly F x + B u
    next(1) = one * x(1);
    return next;
  }
  TiltMatrix<T> jacobian(const TiltState<T>&, const TiltInputVector<T>&, const T&) const {
    return F();
  }
  TiltMatrix<T> noise(const T& /*dt*/) const { return q; }

  TiltMatrix<T> F() const {
    TiltMatrix<T> m;
    m(0, 0) = one;
    m(0, 1) = f_bias;
    m(1, 0) = T(0);
    m(1, 1) = one;
    return m;
  }
  Eigen::Matrix<T, 2, 1> B() const {
    Eigen::Matrix<T, 2, 1> m;
    m(0) = b_in;
    m(1) = T(0);
    return m;
  }
};

/// (a) The accelerometer angle, for the linear KF: z = theta.
template <class T>
struct AngleMeasurement {
  static constexpr int rows = 1;
  Eigen::Matrix<T, 1, 1> r = Eigen::Matrix<T, 1, 1>::Identity();

  Eigen::Matrix<T, 1, 1> h(const TiltState<T>& x) const {
    Eigen::Matrix<T, 1, 1> z;
    z(0) = x(0);
    return z;
  }
  Eigen::Matrix<T, 1, 2> jacobian(const TiltState<T>&) const { return H(); }
  Eigen::Matrix<T, 1, 1> noise() const { return r; }
  static Eigen::Matrix<T, 1, 2> H() {
    Eigen::Matrix<T, 1, 2> m;
    m(0, 0) = TiltUnits<T>::clamped(1.0);
    m(0, 1) = T(0);
    return m;
  }
};

/// (b) The gravity projection, for the EKF, UKF and hybrid: z = g [sin theta, cos theta].
///
/// Expressed in a frame turned by a reference angle theta_c (`center`, the predicted angle):
///     h(x) = g [sin(theta - theta_c), cos(theta - theta_c)],   z_c = Rot(-theta_c) z
/// (rotate_measurement()). Turning z and h by the same known rotation changes nothing in the
/// filter (R is isotropic, so Rot R Rot^T = R), but it makes S nearly diagonal:
/// [H^2 P + R, 0; 0, R] (tangential, radial). On fixed point this keeps the intermediate
/// values of S^-1 Pxz (a triangular solve) at the size of the gain itself; in the sensor frame
/// they reach sqrt(P / R) / 2 and overflow Q1.31 when P >> R.
///
/// Covariance scale c = 4^k (q1_31: c = 2^8, k = 4): the UKF draws sigma points
/// chi = x +- sqrt((n + lambda) c P), 2^k times the physical spread. h then evaluates
///     h'(chi) = h(x_c) + 2^k [h(x_c + (chi - x_c) 2^-k) - h(x_c)],
/// the physical-spread unscented transform with its deviations scaled by 2^k, so that S and
/// Pxz (and hence K) come out in the stored (c-scaled) units, as a linearisation would give
/// them. The one term this does not map exactly is the second-order shift of the mean (2^k
/// times too large), which is radial (even in chi - x_c) and has zero cross covariance with the
/// angle: it cannot move theta. At chi = x_c (the EKF) h' = h.
template <class T>
struct GravityMeasurement {
  static constexpr int rows = 2;
  Units units{};
  T g = T(0);        ///< g / G: gravity in stored acceleration units
  T slope = T(0);    ///< g A / G: dz'/dtheta' at unit sin/cos
  T center = T(0);   ///< theta_c: the frame angle (stored units)
  Eigen::Matrix<T, 2, 2> r = Eigen::Matrix<T, 2, 2>::Identity();

  GravityMeasurement() = default;
  GravityMeasurement(double gravity, const Units& u)
      : units(u), g(T(gravity / u.accel)), slope(T(gravity * u.angle / u.accel)) {}

  /// z_c = Rot(-theta_c) z for a measurement z in the sensor frame (stored units).
  Eigen::Matrix<T, 2, 1> rotate_measurement(const Eigen::Matrix<T, 2, 1>& z) const {
    T s, c;
    TiltUnits<T>::sin_cos(center, units, s, c);
    Eigen::Matrix<T, 2, 1> out;
    out(0) = z(0) * c - z(1) * s;
    out(1) = z(1) * c + z(0) * s;
    return out;
  }

  Eigen::Matrix<T, 2, 1> h(const TiltState<T>& x) const {
    const T delta = x(0) - center;
    if (units.spread_shift <= 0) return project(delta);
    // h(x_c) = g [0, 1]; add 2^k times the deviation at the physical spread.
    const T pulled = delta * T(1.0 / static_cast<double>(1L << units.spread_shift));
    Eigen::Matrix<T, 2, 1> d = project(pulled);
    d(1) = d(1) - g;
    for (int k = 0; k < units.spread_shift; ++k) d = d + d;
    d(1) = d(1) + g;
    return d;
  }
  Eigen::Matrix<T, 2, 2> jacobian(const TiltState<T>& x) const {
    T s, c;
    TiltUnits<T>::sin_cos(x(0) - center, units, s, c);
    Eigen::Matrix<T, 2, 2> m;
    m(0, 0) = slope * c;
    m(0, 1) = T(0);
    m(1, 0) = T(0) - slope * s;
    m(1, 1) = T(0);
    return m;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }

 private:
  Eigen::Matrix<T, 2, 1> project(const T& theta) const {
    T s, c;
    TiltUnits<T>::sin_cos(theta, units, s, c);
    Eigen::Matrix<T, 2, 1> z;
    z(0) = g * s;
    z(1) = g * c;
    return z;
  }
};

} // namespace tilt
