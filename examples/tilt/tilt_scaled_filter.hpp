// What the tilt filters on the library's scaling (tilt_scaled_kf.hpp, tilt_scaled_ekf.hpp)
// share: the parameters, the filter built at the first sample, the prior from that sample, the
// runner's process-noise conventions (the ceiling TiltParams::max_angle_state_sigma on the
// angle's variance, the floor TiltParams::min_bias_sigma on the bias's), the angle wrapped to
// (-pi, pi] after each step, and the physical read-back. Host code (double).
#pragma once

#include "tilt_input.hpp"
#include "tilt_params.hpp"
#include "tilt_units.hpp"  // kPi

#include <microkf/scaling/scaling_options.hpp>
#include <microkf/status.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <optional>

namespace tilt {

/// Filter: a microkf::Scaled<...> with states [theta (rad), b (rad/s)].
template <class Filter>
class ScaledTiltFilter {
 public:
  bool initialised() const { return filter_.has_value(); }
  double angle() const { return filter_ ? filter_->x()(0) : 0.0; }  ///< rad
  double bias() const { return filter_ ? filter_->x()(1) : 0.0; }   ///< rad/s
  double angle_variance_now() const { return filter_ ? filter_->P()(0, 0) : 0.0; }  ///< rad^2
  double angle_sigma() const { return std::sqrt(angle_variance_now()); }
  const Filter& filter() const { return *filter_; }

 protected:
  ScaledTiltFilter(const TiltParams& params, const microkf::ScalingOptions& scaling)
      : params_(params), scaling_(scaling) {}

  /// The prior at the first sample: the accelerometer angle and the configured bias.
  Eigen::Vector2d initial_state(double measured_angle) const {
    return Eigen::Vector2d(measured_angle, params_.initial_bias);
  }
  Eigen::Matrix2d initial_covariance() const {
    Eigen::Matrix2d P0 = Eigen::Matrix2d::Zero();
    P0(0, 0) = params_.initial_angle_sigma * params_.initial_angle_sigma;
    P0(1, 1) = params_.initial_bias_sigma * params_.initial_bias_sigma;
    return P0;
  }

  /// This step's process noise (physical): q_angle (tilt_input.hpp, (2)) up to the room left
  /// below the angle's variance ceiling, the bias random walk K^2 dt raised to what the bias
  /// variance needs to reach its floor.
  Eigen::Matrix2d process_noise(const StepInput<double>& in) const {
    const Eigen::Matrix2d P = filter_->P();
    Eigen::Matrix2d Q = Eigen::Matrix2d::Zero();
    const double cap = params_.max_angle_state_sigma * params_.max_angle_state_sigma;
    Q(0, 0) = std::min(in.q_angle, std::max(cap - P(0, 0), 0.0));
    Q(1, 1) = params_.bias_random_walk * params_.bias_random_walk * in.dt;
    const double floor = params_.min_bias_sigma * params_.min_bias_sigma;
    if (floor - P(1, 1) > Q(1, 1)) Q(1, 1) = floor - P(1, 1);
    return Q;
  }

  /// Wraps the angle to one turn; the step's status is the predict's unless that was ok.
  microkf::Status finish_step(microkf::Status predicted, microkf::Status updated) {
    Eigen::Vector2d x = filter_->x();
    if (x(0) > kPi || x(0) <= -kPi) {
      x(0) = std::remainder(x(0), 2 * kPi);
      filter_->set_x(x);
    }
    return predicted != microkf::Status::ok ? predicted : updated;
  }

  TiltParams params_;
  microkf::ScalingOptions scaling_;
  std::optional<Filter> filter_;
};

} // namespace tilt
