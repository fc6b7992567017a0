// ExtendedKalmanFilter<double> against FilterPy's ExtendedKalmanFilter on ekf_range.json, step
// by step, within the file's tolerance hint; with FilterPy's linear predict and with the
// equivalent model-based predict.
#include <microkf/extended_kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/ekf_replay.hpp>

using microkf::FilterOptions;
using microkf_test::EkfScaling;
using microkf_test::OracleCase;

TEST_CASE("EKF double matches FilterPy on ekf_range") {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  REQUIRE(c.n == 4);
  REQUIRE(c.m == 2);
  const auto tol = microkf_test::ReplayTolerance::from_hint(c, 1e-9);  // hint: 1e-9
  SECTION("default options, linear predict (FilterPy's EKF predict is linear)") {
    FilterOptions o;
    o.compute_log_likelihood = true;
    microkf_test::require_within(microkf_test::replay_ekf_range<double>(c, o, EkfScaling{}, tol),
                                 c, tol, true);
  }
  SECTION("model-based predict with f = F x, jacobian F") {
    FilterOptions o;
    microkf_test::require_within(
        microkf_test::replay_ekf_range<double>(c, o, EkfScaling{}, tol, true), c, tol, false);
  }
  SECTION("full products in FilterPy's association") {
    FilterOptions o;
    o.symmetrize = false;
    microkf_test::require_within(microkf_test::replay_ekf_range<double>(c, o, EkfScaling{}, tol),
                                 c, tol, false);
  }
  SECTION("sequential update (R is diagonal)") {
    FilterOptions o;
    o.sequential_update = true;
    o.compute_log_likelihood = true;
    microkf_test::require_within(microkf_test::replay_ekf_range<double>(c, o, EkfScaling{}, tol),
                                 c, tol, true);
  }
}
