// Replays ekf_range.json through microkf::ExtendedKalmanFilter on any scalar (kf_replay.hpp
// has the comparison rules).
#pragma once

#include <microkf_test/kf_replay.hpp>
#include <microkf_test/range_bearing.hpp>

#include <microkf/extended_kalman_filter.hpp>

namespace microkf_test {

struct EkfScaling {
  double state = 1.0;                  // a: x' = a x (positions and velocities), P' = a^2 P
  double bearing_units_per_rad = 1.0;  // b: z'_bearing = b * bearing (z'_range = a * range)
  Eigen::MatrixXd D() const {
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(2, 2);
    d(0, 0) = state;
    d(1, 1) = bearing_units_per_rad;
    return d;
  }
};

/// model_predict: the model-based predict (ConstantVelocity4) instead of predict(F, Q).
template <class T>
ReplayReport replay_ekf_range(const OracleCase& c, const microkf::FilterOptions& options,
                              const EkfScaling& sc, const ReplayTolerance& tol,
                              bool model_predict = false) {
  using EKF = microkf::ExtendedKalmanFilter<T, 4, 2>;
  const double a = sc.state;
  const Eigen::MatrixXd D = sc.D();
  EKF ekf(to_scalar<T, 4, 1>(c.x0, a), to_scalar<T, 4, 4>(c.P0, a * a), options);
  const auto F = to_scalar<T, 4, 4>(*c.F);
  const auto Q = to_scalar<T, 4, 4>(c.Q, a * a);
  RangeBearingSensor<T> sensor;
  sensor.bearing_units_per_rad = sc.bearing_units_per_rad;
  sensor.R = to_scalar<T, 2, 2>(D * c.R * D);
  ConstantVelocity4<T> process{Q};
  return replay(
      ekf, c, options, a, D, tol,
      [&](EKF& f, const OracleStep& s) {
        return model_predict ? f.predict(process, T(s.dt)) : f.predict(F, Q);
      },
      [&](EKF& f, const OracleStep&, const Eigen::MatrixXd& z, typename EKF::template Gain<2>& K) {
        return f.update(sensor, to_scalar<T, 2, 1>(z), K);
      });
}

/// The Jacobian of the reference at each step's x_prior (original units), for the tolerance
/// derivation.
inline std::vector<Eigen::MatrixXd> range_bearing_jacobians(const OracleCase& c) {
  std::vector<Eigen::MatrixXd> H;
  for (const OracleStep& s : c.steps) {
    Eigen::Matrix<double, 4, 1> x = s.x_prior;
    RangeBearingSensor<double> sensor;
    H.emplace_back(sensor.jacobian(x));
  }
  return H;
}

} // namespace microkf_test
