// Replays ekf_range.json through microkf::ExtendedKalmanFilter on any scalar (see
// kf_replay.hpp for the report and the bounds).
#pragma once

#include <microkf_test/kf_replay.hpp>
#include <microkf_test/range_bearing.hpp>

#include <microkf/extended_kalman_filter.hpp>

#include <algorithm>
#include <cmath>

namespace microkf_test {

struct EkfScaling {
  double state = 1.0;                  // a: x' = a x (positions and velocities), P' = a^2 P
  double bearing_units_per_rad = 1.0;  // c: z'_bearing = c * bearing
};

/// model_predict: use the model-based predict (ConstantVelocity4) instead of predict(F, Q).
template <class T>
ReplayReport replay_ekf_range(const OracleCase& c, const microkf::FilterOptions& options,
                              const EkfScaling& sc, double rel, bool model_predict = false) {
  using EKF = microkf::ExtendedKalmanFilter<T, 4, 2>;
  const double a = sc.state, b = sc.bearing_units_per_rad;
  ReplayReport rep;
  EKF ekf(to_scalar<T, 4, 1>(c.x0, a), to_scalar<T, 4, 4>(c.P0, a * a), options);
  const auto F = to_scalar<T, 4, 4>(*c.F);
  const auto Q = to_scalar<T, 4, 4>(c.Q, a * a);
  // z' = D z with D = diag(a, b): R' = D R D, y' = D y, S' = D S D, K' = a K D^-1.
  Eigen::Matrix2d D = Eigen::Matrix2d::Zero();
  D(0, 0) = a;
  D(1, 1) = b;
  RangeBearingSensor<T> sensor;
  sensor.bearing_units_per_rad = b;
  sensor.R = to_scalar<T, 2, 2>(D * c.R * D);
  ConstantVelocity4<T> process{Q};
  for (const OracleStep& s : c.steps) {
    const microkf::Status ps = model_predict ? ekf.predict(process, T(s.dt)) : ekf.predict(F, Q);
    if (ps != microkf::Status::ok) ++rep.not_ok;
    rep.x_prior.add(relative_deviation(to_double(ekf.x(), a), s.x_prior, max_abs(s.x_prior)), s.k);
    rep.P_prior.add(relative_deviation(to_double(ekf.P(), a * a), s.P_prior, max_abs(s.P_prior)), s.k);
    if (s.z) {
      typename EKF::template Gain<2> K;
      const Eigen::MatrixXd zd = D * *s.z;
      const auto r = ekf.update(sensor, to_scalar<T, 2, 1>(zd), K);
      ++rep.updates;
      rep.statuses.push_back(r.status);
      if (r.status != microkf::Status::ok) ++rep.not_ok;
      // Compared in the scaled units: y' and S' against their own scale (the bearing and range
      // rows differ by orders of magnitude in the original units).
      const Eigen::MatrixXd y_ref = D * s.y, S_ref = D * s.S * D;
      const Eigen::MatrixXd K_ref = a * s.K * D.inverse();
      const Eigen::MatrixXd z_ref = D * *s.z;
      const double zscale = std::max(max_abs(z_ref), max_abs(z_ref - y_ref));
      rep.y.add(relative_deviation(to_double(r.innovation), y_ref, zscale), s.k);
      rep.S.add(relative_deviation(to_double(r.S), S_ref, max_abs(S_ref)), s.k);
      if (!(options.sequential_update && options.symmetrize)) {
        rep.K.add(relative_deviation(to_double(K), K_ref, max_abs(K_ref)), s.k);
      }
      const double lmin = min_eigenvalue(S_ref);
      const double nis_bound =
          2.0 * std::sqrt(s.nis) * rel * zscale / std::sqrt(lmin) + rel * s.nis + 1e-300;
      rep.nis_over_bound.add(std::fabs(microkf::to_double(r.nis) - s.nis) / nis_bound, s.k);
      if (options.compute_log_likelihood && s.log_likelihood_plain) {
        // ln N changes by -ln det D under z' = D z; compare in the original units.
        const double cond = max_abs(S_ref) / lmin;
        const double ll_bound = 0.5 * (2 * rel * cond + nis_bound);
        const double ll = microkf::to_double(r.log_likelihood) + std::log(a * b);
        rep.log_likelihood_over_bound.add(std::fabs(ll - s.log_likelihood) / ll_bound, s.k);
      }
    }
    rep.x_post.add(relative_deviation(to_double(ekf.x(), a), s.x_post, max_abs(s.x_post)), s.k);
    rep.P_post.add(relative_deviation(to_double(ekf.P(), a * a), s.P_post, max_abs(s.P_post)), s.k);
  }
  return rep;
}

} // namespace microkf_test
