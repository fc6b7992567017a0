// KalmanFilter on float, q16_16 and q1_31 against FilterPy's float64 runs, within tolerances
// derived from each format's resolution and the conditioning of each run
// (tests/support/microkf_test/derived_tolerance.hpp explains the derivation). Q1.31 holds only
// [-1, 1): it replays copies scaled by a power of two (x' = a x, P' = a^2 P, z' = a z), chosen
// so that |x|, |P| and |S| stay below 1 over the run.
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/derived_tolerance.hpp>
#include <microkf_test/kf_replay.hpp>

#include <string>
#include <vector>

using microkf::FilterOptions;
using microkf::q16_16;
using microkf::q1_31;
using microkf_test::OracleCase;

namespace {

template <class T>
double nis_max() {
  if constexpr (microkf::is_fixed_point_v<T>) {
    return microkf::to_double(T::from_raw(0x7fffffff));  // larger NIS values saturate
  } else {
    return INFINITY;
  }
}

template <class T, int N, int M, int Nu>
void replay_within_derived(const std::string& file, double a, const FilterOptions& o = {}) {
  const OracleCase c = microkf_test::load_oracle(file);
  REQUIRE((c.n == N && c.m == M && c.p == Nu));
  std::vector<Eigen::MatrixXd> H(c.steps.size(), *c.H);
  const Eigen::MatrixXd D = a * Eigen::MatrixXd::Identity(M, M);
  const auto bounds = microkf_test::derive_bounds<T>(c, H, a, D);
  microkf_test::ReplayTolerance t;
  t.per_step = &bounds.steps;
  // The NIS sums M terms y_i^2 / D_i, each with two roundings, the second divided by D_i.
  t.nis_abs = M * (2.0 + 1.0 / bounds.s_min) * bounds.rho_abs;
  t.nis_max = nis_max<T>();
  INFO(bounds.explain());
  WARN(file << " on " << (microkf::is_fixed_point_v<T> ? "fixed" : "float") << " (res "
            << microkf::ScalarTraits<T>::resolution() << ", scale " << a << "): " << bounds.explain());
  const auto r = microkf_test::replay_kf<T, N, M, Nu>(c, o, a, t);
  microkf_test::require_within(r, c, t, false);
}

} // namespace

TEST_CASE("KF float matches FilterPy within derived tolerances") {
  replay_within_derived<float, 2, 1, 0>("kf_cv1d.json", 1.0);
  replay_within_derived<float, 4, 2, 2>("kf_cv2d_ctrl.json", 1.0);
  replay_within_derived<float, 2, 1, 0>("edge_kf_missing_z.json", 1.0);
  replay_within_derived<float, 2, 1, 0>("edge_kf_outlier.json", 1.0);
}

TEST_CASE("KF q16_16 matches FilterPy within derived tolerances") {
  // Unscaled: |x| < 71, max|P| = 25 and max S = 33 fit the +-32768 range.
  replay_within_derived<q16_16, 2, 1, 0>("kf_cv1d.json", 1.0);
  replay_within_derived<q16_16, 4, 2, 2>("kf_cv2d_ctrl.json", 1.0);
  replay_within_derived<q16_16, 2, 1, 0>("edge_kf_missing_z.json", 1.0);
}

TEST_CASE("KF q1_31 matches FilterPy on scaled copies within derived tolerances") {
  // kf_cv1d: |x| < 71, S < 34: a = 1/128 gives |x'| < 0.56, S' < 0.0021.
  replay_within_derived<q1_31, 2, 1, 0>("kf_cv1d.json", 1.0 / 128);
  replay_within_derived<q1_31, 2, 1, 0>("edge_kf_missing_z.json", 1.0 / 128);
  // kf_cv2d_ctrl: |x| < 15.5, S < 4.4: a = 1/32.
  replay_within_derived<q1_31, 4, 2, 2>("kf_cv2d_ctrl.json", 1.0 / 32);
}
