// The hybrid filter (the UKF's linear predict with its unscented update) equals the KF when h
// is linear, on every scalar type, to the derived rounding
// tolerance of test_unscented_kalman_filter_linear.hpp.
#include <microkf_test/catch.hpp>

#include "test_unscented_kalman_filter_linear.hpp"
#include "test_unscented_kalman_filter_models.hpp"

#include <microkf/microkf.hpp>

#include <cstdio>

TEMPLATE_TEST_CASE("Hybrid filter (linear predict, unscented update) equals the KF when h is linear", "[hybrid][equivalence]", double, float,
                   microkf::q16_16, microkf::q1_31, microkf::Counted<double>) {
  using T = TestType;
  using namespace ukf_linear;
  const Model m = model();
  microkf::KalmanFilter<T, 2, 2, 1> kf(v2<T>(m.x0), m2<T>(m.P0));
  microkf::UnscentedKalmanFilter<T, 2, 2, 1> ukf(v2<T>(m.x0), m2<T>(m.P0),
                                                 microkf::MerweSigmaPoints<T>{alpha, beta, kappa});
  const ukf_models::LinearProcess<T, 2, 1> process{m2<T>(m.F), v2<T>(m.B), m2<T>(m.Q)};
  const ukf_models::LinearMeasurement<T, 2, 2> sensor{m2<T>(m.H), m2<T>(m.R)};
  const double tol = tolerance<T>();
  double worst = 0;
  for (std::size_t k = 0; k < m.z.size(); ++k) {
    INFO("step " << k + 1);
    const Eigen::Matrix<T, 1, 1> u(T(m.u[k]));
    REQUIRE(kf.predict(process.F, process.B, u, process.q) == microkf::Status::ok);
    REQUIRE(ukf.predict(process.F, process.B, u, process.q) == microkf::Status::ok);  // linear predict
    const double dp = std::max(max_abs_diff(kf.x(), ukf.x()), max_abs_diff(kf.P(), ukf.P()));
    CHECK(dp <= tol);
    const auto rk = kf.update(sensor.H, sensor.r, v2<T>(m.z[k]));
    const auto ru = ukf.update(sensor, v2<T>(m.z[k]));
    REQUIRE(rk.ok());
    REQUIRE(ru.ok());
    const double du = std::max({max_abs_diff(kf.x(), ukf.x()), max_abs_diff(kf.P(), ukf.P()),
                                max_abs_diff(rk.innovation, ru.innovation), max_abs_diff(rk.S, ru.S)});
    CHECK(du <= tol);
    worst = std::max({worst, dp, du});
  }
  std::printf("hybrid == KF (linear h), %s: max abs diff %.3g, derived tolerance %.3g\n",
              ukf_linear::type_name<T>(), worst, tol);
}
