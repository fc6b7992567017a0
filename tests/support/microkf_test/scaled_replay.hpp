// Replays a FilterPy KF reference file through Scaled<KalmanFilter<T, ...>> from the file's
// physical matrices (no hand scaling), and measures how far the filter is from the reference
// in the reference's own standard deviations: max over steps and states of
// |x_i - x_ref_i| / sqrt(P_ref_ii), after every predict and update.
#pragma once

#include <microkf_test/oracle.hpp>

#include <microkf/scaled_kalman_filter.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace microkf_test {

struct ScaledReplayReport {
  double max_sigma = 0.0;  ///< worst |x - x_ref| / sigma_ref
  int worst_step = 0;
  double max_P_rel = 0.0;  ///< worst |P_ii - P_ref_ii| / P_ref_ii
  int steps = 0;           ///< steps compared
  int not_ok = 0;          ///< predicts and updates that did not return ok
  std::vector<int> not_ok_steps;
  std::vector<microkf::Status> not_ok_status;
  std::uint8_t warnings = 0;
  int min_state_exponent = 1000, max_state_exponent = -1000;
  int min_cov_exponent = 1000, max_cov_exponent = -1000;
};

template <int N, int M, int Nu>
microkf::LinearModel<N, M, Nu> linear_model_of(const OracleCase& c) {
  microkf::LinearModel<N, M, Nu> m;
  m.F = *c.F;
  if constexpr (Nu > 0) m.B = *c.B;
  m.Q = c.Q;
  m.H = *c.H;
  m.R = c.R;
  return m;
}

/// Runs the file's steps up to (and excluding) step index `stop` (default: all).
template <class T, int N, int M, int Nu>
ScaledReplayReport replay_scaled(const OracleCase& c, const microkf::FilterOptions& options = {},
                                 const microkf::ScalingOptions& scaling = {},
                                 std::size_t stop = static_cast<std::size_t>(-1)) {
  using Filter = microkf::Scaled<microkf::KalmanFilter<T, N, M, Nu>>;
  const Eigen::Matrix<double, N, 1> x0 = c.x0;
  const Eigen::Matrix<double, N, N> P0 = c.P0;
  Filter kf(linear_model_of<N, M, Nu>(c), x0, P0, options, scaling);
  ScaledReplayReport rep;
  if (kf.status() != microkf::Status::ok) {
    ++rep.not_ok;
    rep.not_ok_steps.push_back(0);
    rep.not_ok_status.push_back(kf.status());
    return rep;
  }
  auto compare = [&](const Eigen::MatrixXd& x_ref, const Eigen::MatrixXd& P_ref, int k) {
    const auto x = kf.x();
    const auto P = kf.P();
    for (int i = 0; i < N; ++i) {
      const double sigma = std::sqrt(P_ref(i, i));
      const double d = std::fabs(x(i) - x_ref(i)) / sigma;
      if (d > rep.max_sigma) {
        rep.max_sigma = d;
        rep.worst_step = k;
      }
      rep.max_P_rel = std::max(rep.max_P_rel, std::fabs(P(i, i) - P_ref(i, i)) / P_ref(i, i));
      rep.min_state_exponent = std::min(rep.min_state_exponent, kf.state_exponent(i));
      rep.max_state_exponent = std::max(rep.max_state_exponent, kf.state_exponent(i));
    }
    rep.min_cov_exponent = std::min(rep.min_cov_exponent, kf.covariance_exponent());
    rep.max_cov_exponent = std::max(rep.max_cov_exponent, kf.covariance_exponent());
    ++rep.steps;
  };
  auto fail = [&](int k, microkf::Status s) {
    ++rep.not_ok;
    rep.not_ok_steps.push_back(k);
    rep.not_ok_status.push_back(s);
  };
  for (std::size_t i = 0; i < c.steps.size() && i < stop; ++i) {
    const OracleStep& s = c.steps[i];
    microkf::Status ps;
    if constexpr (Nu > 0) {
      const Eigen::Matrix<double, Nu, 1> u = *s.u;
      ps = kf.predict(u);
    } else {
      ps = kf.predict();
    }
    if (ps != microkf::Status::ok) fail(s.k, ps);
    compare(s.x_prior, s.P_prior, s.k);
    if (s.z) {
      const Eigen::Matrix<double, M, 1> z = *s.z;
      const auto r = kf.update(z);
      if (r.status != microkf::Status::ok) fail(s.k, r.status);
    }
    compare(s.x_post, s.P_post, s.k);
  }
  rep.warnings = kf.scaling_warnings();
  return rep;
}

} // namespace microkf_test
