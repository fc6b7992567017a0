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

#include "tilt_scaled_filter.hpp"

#include <microkf/scaled_kalman_filter.hpp>

#include <cmath>

namespace tilt {

template <class T>
class ScaledTiltKf : public ScaledTiltFilter<microkf::Scaled<microkf::KalmanFilter<T, 2, 1, 1>>> {
  using Base = ScaledTiltFilter<microkf::Scaled<microkf::KalmanFilter<T, 2, 1, 1>>>;

 public:
  using Filter = microkf::Scaled<microkf::KalmanFilter<T, 2, 1, 1>>;

  explicit ScaledTiltKf(const TiltParams& params, const microkf::ScalingOptions& scaling = {})
      : Base(params, scaling) {}

  /// One step; the first one initialises the angle from its accelerometer (no predict).
  microkf::Status step(const StepInput<double>& in) {
    auto& filter = this->filter_;
    const double measured = std::atan2(in.acc_y, in.acc_z);
    if (!filter) {
      filter.emplace(model(in.dt), this->initial_state(measured), this->initial_covariance(),
                     microkf::FilterOptions{}, this->scaling_);
      dt_ = in.dt;
      return filter->status();
    }
    if (in.dt != dt_) {  // F and B change only with dt (decimated or jittering rates)
      filter->set_model(model(in.dt));
      dt_ = in.dt;
    }
    Eigen::Matrix<double, 1, 1> u;
    u << in.rate;
    const microkf::Status predicted = filter->predict(u, this->process_noise(in));

    // z = theta: the accelerometer angle within half a turn of the prediction.
    const double prior = filter->x()(0);
    Eigen::Matrix<double, 1, 1> z, R;
    z << prior + std::remainder(measured - std::remainder(prior, 2 * kPi), 2 * kPi);
    R << angle_variance(in, this->params_);
    return this->finish_step(predicted, filter->update(z, R).status);
  }

 private:
  static microkf::LinearModel<2, 1, 1> model(double dt) {
    microkf::LinearModel<2, 1, 1> m;
    m.F << 1, -dt, 0, 1;
    m.B << dt, 0;
    m.H << 1, 0;
    m.R << 0;  // Q and R are given per step
    return m;
  }

  double dt_ = 0;
};

} // namespace tilt
