// Calibration mode: with the orientation known, estimate the gyro bias and the in-plane
// accelerometer offset and scale with a dedicated linear Kalman filter.
//
// State c = [b, o_y, o_z, s] (gyro bias rad/s, accelerometer offsets m/s^2, common in-plane
// scale). While the sensor is held still at a known angle theta (and out-of-plane tilt phi),
// each sample gives three linear measurements
//     rate - dtheta/dt = b                          (dtheta/dt = 0 when still)
//     a_y = o_y + s g cos(phi) sin(theta)
//     a_z = o_z + s g cos(phi) cos(theta)
// i.e. z = H c + v with H = [[1, 0, 0, 0], [0, 1, 0, g u_y], [0, 0, 1, g u_z]] (time-varying
// through the known angle), v ~ N(0, diag(sigma_g^2, sigma_a^2, sigma_a^2)). The parameters are
// constant apart from the bias random walk. At a single angle o_z and s are not separable
// (both shift a_z); the prior (offsets ~0.2 m/s^2, scale ~2 %) then splits the sum, and the
// posterior covariance says so. Rest periods at two or more angles separate them.
// A separate filter (rather than augmenting the tilt state) keeps the run-time model at two
// states, which is what the MCU runs; calibration is a set-up step.
#pragma once

#include "tilt_params.hpp"

#include <microkf/kalman_filter.hpp>

#include <cmath>

namespace tilt {

struct CalibrationPrior {
  double bias_sigma = 3.0 * 3.14159265358979323846 / 180.0; ///< rad/s
  double offset_sigma = 0.2;                                ///< m/s^2
  double scale_sigma = 0.02;                                ///< relative
  /// How far the bias may move between calibration and use (turn-on repeatability,
  /// temperature): added to the calibrated bias's own uncertainty for estimation mode. It
  /// also keeps P_b0 resolvable on fixed point (the posterior 0.003 deg/s is < 1 LSB on q1_31).
  double bias_drift_sigma = 0.05 * 3.14159265358979323846 / 180.0; ///< rad/s
};

template <class Real = double>
class CalibrationFilter {
 public:
  using Filter = microkf::KalmanFilter<Real, 4, 3, 0>;
  using Vector = Eigen::Matrix<Real, 4, 1>;

  CalibrationFilter(const TiltParams& p, double sample_dt, const CalibrationPrior& prior = {})
      : params_(p), prior_(prior), filter_(initial_state(), initial_covariance(prior)) {
    const double sg = p.gyro_noise_density / std::sqrt(sample_dt);
    R_.setZero();
    R_(0, 0) = Real(sg * sg);
    R_(1, 1) = Real(p.accel_noise * p.accel_noise);
    R_(2, 2) = R_(1, 1);
  }

  /// One still sample at the known angle theta_ref (rad) and out-of-plane tilt phi (rad):
  /// `rate` is the in-plane gyro rate (rad/s), acc_y/acc_z the raw accelerometer (m/s^2).
  microkf::Status step(Real rate, Real acc_y, Real acc_z, Real theta_ref, Real phi, Real dt) {
    Eigen::Matrix<Real, 4, 4> F = Eigen::Matrix<Real, 4, 4>::Identity();
    Eigen::Matrix<Real, 4, 4> Q = Eigen::Matrix<Real, 4, 4>::Zero();
    Q(0, 0) = Real(params_.bias_random_walk * params_.bias_random_walk) * dt;
    const microkf::Status predicted = filter_.predict(F, Q);
    const Real g = Real(params_.gravity);
    Eigen::Matrix<Real, 3, 4> H = Eigen::Matrix<Real, 3, 4>::Zero();
    H(0, 0) = Real(1);
    H(1, 1) = Real(1);
    H(2, 2) = Real(1);
    H(1, 3) = g * std::cos(phi) * std::sin(theta_ref);
    H(2, 3) = g * std::cos(phi) * std::cos(theta_ref);
    Eigen::Matrix<Real, 3, 1> z;
    z << rate, acc_y, acc_z;
    const microkf::Status updated = filter_.update(H, R_, z).status;
    ++samples_;
    return predicted != microkf::Status::ok ? predicted : updated;
  }

  Real bias() const { return filter_.x()(0); }
  Real offset_y() const { return filter_.x()(1); }
  Real offset_z() const { return filter_.x()(2); }
  Real scale() const { return filter_.x()(3); }
  Real sigma(int i) const { return std::sqrt(filter_.P()(i, i)); }
  long samples() const { return samples_; }
  const Filter& filter() const { return filter_; }

  /// The estimation-mode parameters with this calibration applied.
  TiltParams calibrated(TiltParams p) const {
    p.initial_bias = static_cast<double>(bias());
    const double s = static_cast<double>(sigma(0));
    p.initial_bias_sigma = std::sqrt(s * s + prior_.bias_drift_sigma * prior_.bias_drift_sigma);
    p.acc_offset_y = static_cast<double>(offset_y());
    p.acc_offset_z = static_cast<double>(offset_z());
    p.acc_scale = static_cast<double>(scale());
    return p;
  }

 private:
  static Vector initial_state() {
    Vector x;
    x << Real(0), Real(0), Real(0), Real(1);
    return x;
  }
  static Eigen::Matrix<Real, 4, 4> initial_covariance(const CalibrationPrior& prior) {
    Eigen::Matrix<Real, 4, 4> P = Eigen::Matrix<Real, 4, 4>::Zero();
    P(0, 0) = Real(prior.bias_sigma * prior.bias_sigma);
    P(1, 1) = Real(prior.offset_sigma * prior.offset_sigma);
    P(2, 2) = P(1, 1);
    P(3, 3) = Real(prior.scale_sigma * prior.scale_sigma);
    return P;
  }

  TiltParams params_;
  CalibrationPrior prior_;
  Filter filter_;
  Eigen::Matrix<Real, 3, 3> R_;
  long samples_ = 0;
};

} // namespace tilt
