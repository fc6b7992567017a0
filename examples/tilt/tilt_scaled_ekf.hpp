// The tilt EKF (kind ekf of tilt_runner.hpp) on the library's scaling: the process and the
// gravity measurement are written once, in SI units and templated on the model scalar, and
// microkf::Scaled<ExtendedKalmanFilter<T, 2, 2, 1>> evaluates them (in IntegerFloat on fixed
// point), chooses and moves the units, and accumulates the sub-resolution process noise.
// No unit table, bias-unit schedule, noise accumulator or spread scaling here.
//
//   tilt::ScaledTiltEkf<microkf::q16_16> ekf{params};
//   microkf::Status s = ekf.step(make_step_input(sample, dt, params));
//   double theta = ekf.angle();   // rad, wrapped to (-pi, pi]
//
// Model (SI): x = [theta, b], u = the in-plane rate,
//   f(x, u) = [theta + dt (u - b), b],  F = [[1, -dt], [0, 1]],  Q = diag(q_angle (2), K^2 dt)
//   h(x) = g [sin(theta - theta_c), cos(theta - theta_c)],  H = g [[cos, 0], [-sin, 0]],
//   z_c = Rot(-theta_c) a_n,  R = g^2 r I  (r: angle variance (3); a_n: the in-plane
//   accelerometer scaled to magnitude g, tilt_input.hpp)
// in the frame turned by the predicted angle theta_c, as GravityMeasurement (tilt_model.hpp)
// explains: S is then nearly diagonal. The runner's conventions hold: the angle wrapped after
// each step, the ceiling TiltParams::max_angle_state_sigma on the angle's variance and the floor
// TiltParams::min_bias_sigma on the bias's. Host code (inputs as double).
#pragma once

#include "tilt_scaled_filter.hpp"

#include <microkf/scaled_extended_kalman_filter.hpp>

#include <Eigen/Core>

#include <cmath>

namespace tilt {

/// theta_k = theta_{k-1} + dt (u - b), b_k = b_{k-1}; Q set per step.
template <class S>
struct SiTiltProcess {
  Eigen::Matrix<S, 2, 2> q;

  Eigen::Matrix<S, 2, 1> f(const Eigen::Matrix<S, 2, 1>& x, const Eigen::Matrix<S, 1, 1>& u,
                           const S& dt) const {
    Eigen::Matrix<S, 2, 1> next;
    next(0) = x(0) + dt * (u(0) - x(1));
    next(1) = x(1);
    return next;
  }
  Eigen::Matrix<S, 2, 2> jacobian(const Eigen::Matrix<S, 2, 1>&, const Eigen::Matrix<S, 1, 1>&,
                                  const S& dt) const {
    Eigen::Matrix<S, 2, 2> F;
    F(0, 0) = S(1);
    F(0, 1) = -dt;
    F(1, 0) = S(0);
    F(1, 1) = S(1);
    return F;
  }
  Eigen::Matrix<S, 2, 2> noise(const S&) const { return q; }
};

/// z = g [sin(theta - theta_c), cos(theta - theta_c)] in the frame turned by theta_c.
template <class S>
struct SiGravity {
  static constexpr int rows = 2;
  S g = S(0);
  S center = S(0);  ///< theta_c, rad
  Eigen::Matrix<S, 2, 2> r;

  Eigen::Matrix<S, 2, 1> h(const Eigen::Matrix<S, 2, 1>& x) const {
    using std::cos;
    using std::sin;
    const S d = x(0) - center;
    Eigen::Matrix<S, 2, 1> z;
    z(0) = g * sin(d);
    z(1) = g * cos(d);
    return z;
  }
  Eigen::Matrix<S, 2, 2> jacobian(const Eigen::Matrix<S, 2, 1>& x) const {
    using std::cos;
    using std::sin;
    const S d = x(0) - center;
    Eigen::Matrix<S, 2, 2> H;
    H(0, 0) = g * cos(d);
    H(0, 1) = S(0);
    H(1, 0) = -(g * sin(d));
    H(1, 1) = S(0);
    return H;
  }
  Eigen::Matrix<S, 2, 2> noise() const { return r; }
};

template <class T>
class ScaledTiltEkf : public ScaledTiltFilter<microkf::Scaled<microkf::ExtendedKalmanFilter<T, 2, 2, 1>>> {
  using Base = ScaledTiltFilter<microkf::Scaled<microkf::ExtendedKalmanFilter<T, 2, 2, 1>>>;

 public:
  using Filter = microkf::Scaled<microkf::ExtendedKalmanFilter<T, 2, 2, 1>>;
  using S = typename Filter::ModelScalar;

  explicit ScaledTiltEkf(const TiltParams& params, const microkf::ScalingOptions& scaling = {})
      : Base(params, scaling) {
    gravity_.g = microkf::model_constant<S>(params.gravity);
  }

  /// One step; the first one initialises the angle from its accelerometer (no predict).
  microkf::Status step(const StepInput<double>& in) {
    auto& filter = this->filter_;
    if (!filter) {
      filter.emplace(this->initial_state(std::atan2(in.acc_y, in.acc_z)), this->initial_covariance(),
                     microkf::FilterOptions{}, this->scaling_);
      return filter->status();
    }
    const Eigen::Matrix2d Q = this->process_noise(in);
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) process_.q(i, j) = microkf::model_constant<S>(Q(i, j));
    }
    Eigen::Matrix<double, 1, 1> u;
    u << in.rate;
    const microkf::Status predicted = filter->predict(process_, u, in.dt);

    // z_c = Rot(-theta_c) g a / |a| (in-plane accelerometer, magnitude g), theta_c the prior.
    const double center = filter->x()(0);
    const double norm = std::hypot(in.acc_y, in.acc_z);
    const double k = norm > 0.0 ? this->params_.gravity / norm : 0.0;
    const double ay = k * in.acc_y, az = k * in.acc_z;
    const double c = std::cos(center), s = std::sin(center);
    Eigen::Vector2d z(ay * c - az * s, az * c + ay * s);
    const double r = this->params_.gravity * this->params_.gravity * angle_variance(in, this->params_);
    gravity_.center = microkf::model_constant<S>(center);
    gravity_.r(0, 0) = microkf::model_constant<S>(r);
    gravity_.r(1, 1) = gravity_.r(0, 0);
    gravity_.r(0, 1) = S(0);
    gravity_.r(1, 0) = S(0);
    return this->finish_step(predicted, filter->update(gravity_, z).status);
  }

 private:
  SiTiltProcess<S> process_{};
  SiGravity<S> gravity_{};
};

} // namespace tilt
