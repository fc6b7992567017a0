// KalmanFilter<double> against FilterPy, step by step, on every KF reference file: x_prior,
// P_prior, x_post, P_post, y, S, K, NIS and the log-likelihood within the file's tolerance
// hint (norm-wise relative, 1e-9), for each covariance evaluation the library offers.
#include <microkf/kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/kf_replay.hpp>

#include <cstring>
#include <string>

using microkf::FilterOptions;
using microkf::Status;
using microkf_test::OracleCase;
using microkf_test::ReplayReport;

namespace {

template <int N, int M, int Nu>
void run_all_forms(const std::string& file) {
  const OracleCase c = microkf_test::load_oracle(file);
  REQUIRE(c.n == N);
  REQUIRE(c.m == M);
  REQUIRE(c.p == Nu);
  const auto tol = microkf_test::ReplayTolerance::from_hint(c, 1e-9);  // hint: 1e-9
  SECTION("default: Joseph form, symmetric kernels") {
    FilterOptions o;
    o.compute_log_likelihood = true;
    microkf_test::require_within(microkf_test::replay_kf<double, N, M, Nu>(c, o, 1.0, tol), c, tol, true);
  }
  SECTION("Joseph form, full products in FilterPy's association") {
    FilterOptions o;
    o.symmetrize = false;
    microkf_test::require_within(microkf_test::replay_kf<double, N, M, Nu>(c, o, 1.0, tol), c, tol, false);
  }
  SECTION("short form") {
    FilterOptions o;
    o.covariance_form = microkf::CovarianceForm::short_form;
    microkf_test::require_within(microkf_test::replay_kf<double, N, M, Nu>(c, o, 1.0, tol), c, tol, false);
  }
  SECTION("sequential option") {
    FilterOptions o;
    o.sequential_update = true;
    microkf_test::require_within(microkf_test::replay_kf<double, N, M, Nu>(c, o, 1.0, tol), c, tol, false);
  }
}

} // namespace

TEST_CASE("KF double matches FilterPy on kf_cv1d") { run_all_forms<2, 1, 0>("kf_cv1d.json"); }
TEST_CASE("KF double matches FilterPy on kf_cv2d_ctrl") { run_all_forms<4, 2, 2>("kf_cv2d_ctrl.json"); }
TEST_CASE("KF double matches FilterPy on edge_kf_missing_z") {
  run_all_forms<2, 1, 0>("edge_kf_missing_z.json");
}
TEST_CASE("KF double without a gate matches FilterPy on edge_kf_outlier") {
  run_all_forms<2, 1, 0>("edge_kf_outlier.json");
}
