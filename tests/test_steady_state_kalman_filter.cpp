// SteadyStateKalmanFilter: the gain computed at set-up is the limit of the KalmanFilter's, and
// after convergence both filters produce the same estimates, on every scalar; a model without a
// steady state is reported.
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/steady_state_kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/derived_tolerance.hpp>
#include <microkf_test/kf_replay.hpp>

#include <limits>
#include <vector>

using microkf::Status;

TEMPLATE_TEST_CASE("the steady-state filter equals the KF after convergence", "[steady_state]",
                   double, float, microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  const auto c = microkf_test::load_oracle("kf_cv1d.json");
  const double a = (microkf::is_fixed_point_v<T> && microkf::ScalarTraits<T>::resolution() < 1e-9)
                       ? 1.0 / 128
                       : 1.0;  // q1_31: as in test_kalman_filter_scalars.cpp
  const auto F = microkf_test::to_scalar<T, 2, 2>(*c.F);
  const auto Q = microkf_test::to_scalar<T, 2, 2>(c.Q, a * a);
  const auto H = microkf_test::to_scalar<T, 1, 2>(*c.H);
  const auto R = microkf_test::to_scalar<T, 1, 1>(c.R, a * a);
  const auto x0 = microkf_test::to_scalar<T, 2, 1>(c.x0, a);
  const auto P0 = microkf_test::to_scalar<T, 2, 2>(c.P0, a * a);
  microkf::SteadyStateKalmanFilter<T, 2, 1> ss;
  REQUIRE(ss.design(F, H, Q, R, P0) == Status::ok);
  CHECK(ss.designed());
  CHECK(ss.iterations() < 10000);

  // The gain is the KalmanFilter's limit: after the same number of Riccati steps from P0 the
  // KF's gain equals it to the derived bound on K (scaled by 2: both are computed in T).
  const std::vector<Eigen::MatrixXd> Hk(c.steps.size(), *c.H);
  const auto bounds =
      microkf_test::derive_bounds<T>(c, Hk, a, a * Eigen::MatrixXd::Identity(1, 1));
  double bK = 0, bx = 0;
  for (const auto& b : bounds.steps) {
    bK = std::max(bK, b.K);
    bx = std::max(bx, b.x_post);
  }
  // In double, FilterPy's own run ends at K = [0.27087, 0.042695]: within 1e-6 of the limit.
  if constexpr (std::is_same_v<T, double>) {
    CHECK(microkf_test::max_abs_diff(microkf_test::to_double(ss.K()), c.steps.back().K) < 1e-6);
  }

  // From the steady-state covariance on, the KF's gain no longer changes (in exact arithmetic),
  // so the two filters make the same estimates on the same data, up to each one's rounding.
  microkf::KalmanFilter<T, 2, 1> kf(x0, ss.P_posterior());
  ss.set_x(x0);
  double worst = 0.0;
  for (const auto& s : c.steps) {
    REQUIRE(kf.predict(F, Q) == Status::ok);
    REQUIRE(ss.predict() == Status::ok);
    const auto z = microkf_test::to_scalar<T, 1, 1>(*s.z, a);
    typename microkf::KalmanFilter<T, 2, 1>::template Gain<1> K;
    const auto rk = kf.update(H, R, z, K);
    const auto rs = ss.update(z);
    REQUIRE(rk.status == Status::ok);
    REQUIRE(rs.status == Status::ok);
    CHECK(microkf_test::max_abs_diff(microkf_test::to_double(K), microkf_test::to_double(ss.K())) <= 2 * bK);
    worst = std::max(worst, microkf_test::max_abs_diff(microkf_test::to_double(kf.x()),
                                                       microkf_test::to_double(ss.x())) / (2 * bx));
  }
  WARN("steady state vs KF: worst |x difference| / (2 x derived bound) " << worst);
  CHECK(worst <= 1.0);
}

TEST_CASE("a model without a steady state is reported") {
  // An unstable mode the measurement does not see: P grows without bound.
  Eigen::Matrix2d F;
  F << 2.0, 0.0, 0.0, 0.5;
  Eigen::Matrix<double, 1, 2> H(0.0, 1.0);
  Eigen::Matrix2d Q = Eigen::Matrix2d::Identity() * 0.01, P0 = Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 1, 1> R(1.0);
  microkf::SteadyStateKalmanFilter<double, 2, 1> ss;
  const Status s = ss.design(F, H, Q, R, P0, 200);
  CHECK(s == Status::invalid_input);
  CHECK_FALSE(ss.designed());
  CHECK(ss.predict() == Status::invalid_input);
  CHECK(ss.update(Eigen::Matrix<double, 1, 1>(0.0)).status == Status::invalid_input);
  // A convergent model with too few iterations allowed.
  Eigen::Matrix2d F2;
  F2 << 1.0, 1.0, 0.0, 1.0;
  Eigen::Matrix<double, 1, 2> H2(1.0, 0.0);
  CHECK(ss.design(F2, H2, Q, R, P0, 3) == Status::invalid_input);
  CHECK(ss.design(F2, H2, Q, R, P0) == Status::ok);
}
