// The tilt KF (kind kf of tilt_runner.hpp) on the library's scaling: the model is written once
// in SI units, microkf::Scaled<KalmanFilter<T, 2, 1, 1>> chooses and moves the units of the
// angle, the gyro bias and the covariance, and accumulates the sub-resolution process noise.
// No per-scalar unit table, bias-unit schedule or noise accumulator here: compare
// tilt_units.hpp, tilt_units_fixed.hpp and TiltRunner's schedule, which the other kinds still use.
//
//   tilt::ScaledTiltKf<microkf::q16_16> kf{params};
//   microkf::Status s = kf.step(make_step_input(sample, dt, params));
//   double theta = kf.angle();   // rad, wrapped to (-pi, pi]
//
// Model (tilt_model.hpp, in SI units): x = [theta, b], u = the in-plane rate,
//   theta_k = theta_{k-1} + dt (u - b),  b_k = b_{k-1};   z = theta (the accelerometer angle)
//   Q = diag(q_angle (tilt_input.hpp, (2)), K^2 dt),      R = angle_variance (3)
// with the runner's conventions: the innovation the short way round, the angle wrapped after
// each step, the ceiling TiltParams::max_angle_state_sigma on the angle's variance and the floor
// TiltParams::min_bias_sigma on the bias's. Host code (inputs as double).
#pragma once

#include "tilt_input.hpp"
#include "tilt_params.hpp"
#include "tilt_units.hpp"  // kPi

#include <microkf/scaled_kalman_filter.hpp>

#include <cmath>
#include <optional>

namespace tilt {

template <class T>
class ScaledTiltKf {
 public:
  using Filter = microkf::Scaled<microkf::KalmanFilter<T, 2, 1, 1>>;

  explicit ScaledTiltKf(const TiltParams& params, const microkf::ScalingOptions& scaling = {})
      : params_(params), scaling_(scaling) {}

  /// One step; the first one initialises the angle from its accelerometer (no predict).
  microkf::Status step(const StepInput<double>& in) {
    const double measured = std::atan2(in.acc_y, in.acc_z);
    if (!filter_) {
      const Eigen::Vector2d x0(measured, params_.initial_bias);
      Eigen::Matrix2d P0 = Eigen::Matrix2d::Zero();
      P0(0, 0) = params_.initial_angle_sigma * params_.initial_angle_sigma;
      P0(1, 1) = params_.initial_bias_sigma * params_.initial_bias_sigma;
      filter_.emplace(model(in.dt), x0, P0, microkf::FilterOptions{}, scaling_);
      dt_ = in.dt;
      return filter_->status();
    }
    if (in.dt != dt_) {  // F and B change only with dt (decimated or jittering rates)
      filter_->set_model(model(in.dt));
      dt_ = in.dt;
    }
    // Process noise with the ceiling on the angle variance and the floor on the bias variance.
    const Eigen::Matrix2d P = filter_->P();
    Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
    const double cap = params_.max_angle_state_sigma * params_.max_angle_state_sigma;
    Q(0, 0) = std::min(in.q_angle, std::max(cap - P(0, 0), 0.0));
    Q(1, 1) = params_.bias_random_walk * params_.bias_random_walk * in.dt;
    const double floor = params_.min_bias_sigma * params_.min_bias_sigma;
    if (floor - P(1, 1) > Q(1, 1)) Q(1, 1) = floor - P(1, 1);
    Eigen::Matrix<double, 1, 1> u;
    u << in.rate;
    const microkf::Status predicted = filter_->predict(u, Q);

    // z = theta: the accelerometer angle within half a turn of the prediction.
    const double prior = filter_->x()(0);
    Eigen::Matrix<double, 1, 1> z, R;
    z << prior + std::remainder(measured - std::remainder(prior, 2 * kPi), 2 * kPi);
    R << angle_variance(in, params_);
    const microkf::Status updated = filter_->update(z, R).status;

    Eigen::Vector2d x = filter_->x();
    if (x(0) > kPi || x(0) <= -kPi) {
      x(0) = std::remainder(x(0), 2 * kPi);
      filter_->set_x(x);
    }
    return predicted != microkf::Status::ok ? predicted : updated;
  }

  bool initialised() const { return filter_.has_value(); }
  double angle() const { return filter_ ? filter_->x()(0) : 0.0; }  ///< rad
  double bias() const { return filter_ ? filter_->x()(1) : 0.0; }   ///< rad/s
  double angle_variance_now() const { return filter_ ? filter_->P()(0, 0) : 0.0; }  ///< rad^2
  double angle_sigma() const { return std::sqrt(angle_variance_now()); }
  const Filter& filter() const { return *filter_; }

 private:
  static microkf::LinearModel<2, 1, 1> model(double dt) {
    microkf::LinearModel<2, 1, 1> m;
    m.F << 1, -dt, 0, 1;
    m.B << dt, 0;
    m.H << 1, 0;
    m.R << 0;  // Q and R are given per step
    return m;
  }

  TiltParams params_;
  microkf::ScalingOptions scaling_;
  std::optional<Filter> filter_;
  double dt_ = 0;
};

} // namespace tilt
