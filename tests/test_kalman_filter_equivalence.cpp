// Equivalences on every scalar (one TEMPLATE_TEST_CASE per behaviour):
// - the Joseph and the short covariance form agree when the gain is the optimal one;
// - the sequential scalar-row update equals the batch update for a diagonal R.
// Each run is compared step by step with the other within twice the per-step bound derived for
// one run (derived_tolerance.hpp): both lie within that bound of the exact result.
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/derived_tolerance.hpp>
#include <microkf_test/ekf_replay.hpp>
#include <microkf_test/kf_replay.hpp>

#include <string>
#include <vector>

using microkf::CovarianceForm;
using microkf::FilterOptions;
using microkf::Status;
using microkf_test::OracleCase;

namespace {

template <class T>
double state_scale(double unscaled_max) {
  // q1_31 holds [-1, 1): the next power of two above the run's largest |x| and S.
  if constexpr (microkf::is_fixed_point_v<T> && microkf::ScalarTraits<T>::resolution() < 1e-9) {
    double a = 1.0;
    while (unscaled_max * a >= 0.6) a /= 2.0;
    return a;
  }
  (void)unscaled_max;
  return 1.0;
}

/// A reference run of the same problem in double (batch, Joseph), as an OracleCase, so the
/// bounds can be derived for a problem FilterPy was not run on (here: a diagonal R).
template <int N, int M, int Nu>
OracleCase double_reference(OracleCase c, const Eigen::MatrixXd& H_new, const Eigen::MatrixXd& R) {
  c.R = R;
  c.H = H_new;
  using KF = microkf::KalmanFilter<double, N, M, Nu>;
  KF kf(c.x0, c.P0);
  const Eigen::Matrix<double, N, N> F = *c.F, Q = c.Q;
  const Eigen::Matrix<double, M, N> H = *c.H;
  const Eigen::Matrix<double, M, M> Rm = R;
  Eigen::Matrix<double, N, Nu> B;
  if constexpr (Nu > 0) B = *c.B;
  for (auto& s : c.steps) {
    if constexpr (Nu > 0) {
      kf.predict(F, B, Eigen::Matrix<double, Nu, 1>(*s.u), Q);
    } else {
      kf.predict(F, Q);
    }
    s.x_prior = kf.x();
    s.P_prior = kf.P();
    if (s.z) {
      typename KF::template Gain<M> K;
      const auto r = kf.update(H, Rm, Eigen::Matrix<double, M, 1>(*s.z), K);
      s.y = r.innovation;
      s.S = r.S;
      s.K = K;
    }
    s.x_post = kf.x();
    s.P_post = kf.P();
  }
  return c;
}

/// Runs two KFs with options a and b in lockstep; |x_a - x_b| and |P_a - P_b| at every step
/// within 2 x the derived bound.
template <class T, int N, int M, int Nu>
void lockstep(const OracleCase& c, const FilterOptions& oa, const FilterOptions& ob) {
  double xmax = 0;
  for (const auto& s : c.steps) xmax = std::max({xmax, microkf_test::max_abs(s.x_post),
                                                 s.z ? microkf_test::max_abs(s.S) : 0.0});
  const double a = state_scale<T>(xmax);
  const std::vector<Eigen::MatrixXd> Hk(c.steps.size(), *c.H);
  const Eigen::MatrixXd D = a * Eigen::MatrixXd::Identity(M, M);
  const auto bounds = microkf_test::derive_bounds<T>(c, Hk, a, D);
  using KF = microkf::KalmanFilter<T, N, M, Nu>;
  const auto x0 = microkf_test::to_scalar<T, N, 1>(c.x0, a);
  const auto P0 = microkf_test::to_scalar<T, N, N>(c.P0, a * a);
  KF fa(x0, P0, oa), fb(x0, P0, ob);
  const auto F = microkf_test::to_scalar<T, N, N>(*c.F);
  const auto Q = microkf_test::to_scalar<T, N, N>(c.Q, a * a);
  const auto H = microkf_test::to_scalar<T, M, N>(*c.H);
  const auto R = microkf_test::to_scalar<T, M, M>(c.R, a * a);
  typename KF::InputMatrix B;
  if constexpr (Nu > 0) B = microkf_test::to_scalar<T, N, Nu>(*c.B, a);
  double worst_x = 0, worst_P = 0;
  bool differ = false;
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    const auto& s = c.steps[i];
    if constexpr (Nu > 0) {
      const auto u = microkf_test::to_scalar<T, Nu, 1>(*s.u);
      REQUIRE(fa.predict(F, B, u, Q) == Status::ok);
      REQUIRE(fb.predict(F, B, u, Q) == Status::ok);
    } else {
      REQUIRE(fa.predict(F, Q) == Status::ok);
      REQUIRE(fb.predict(F, Q) == Status::ok);
    }
    if (s.z) {
      const auto z = microkf_test::to_scalar<T, M, 1>(*s.z, a);
      REQUIRE(fa.update(H, R, z).status == Status::ok);
      REQUIRE(fb.update(H, R, z).status == Status::ok);
    }
    const auto& b = bounds.steps[i];
    const double dx = microkf_test::max_abs_diff(microkf_test::to_double(fa.x()), microkf_test::to_double(fb.x()));
    const double dP = microkf_test::max_abs_diff(microkf_test::to_double(fa.P()), microkf_test::to_double(fb.P()));
    differ = differ || dx > 0 || dP > 0;
    worst_x = std::max(worst_x, dx / (2 * b.x_post));
    worst_P = std::max(worst_P, dP / (2 * b.P_post));
  }
  WARN(c.name << " (scale " << a << "): worst |difference| / (2 x derived bound): x " << worst_x
              << ", P " << worst_P << (differ ? "" : " (bit-identical runs)"));
  CHECK(worst_x <= 1.0);
  CHECK(worst_P <= 1.0);
}

} // namespace

TEMPLATE_TEST_CASE("Joseph and short form agree at the optimal gain", "[equivalence]", double,
                   float, microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  FilterOptions joseph, short_form;
  short_form.covariance_form = CovarianceForm::short_form;
  lockstep<T, 2, 1, 0>(microkf_test::load_oracle("kf_cv1d.json"), joseph, short_form);
  lockstep<T, 4, 2, 2>(microkf_test::load_oracle("kf_cv2d_ctrl.json"), joseph, short_form);
  // The full (unsymmetrised) evaluations too.
  joseph.symmetrize = short_form.symmetrize = false;
  lockstep<T, 4, 2, 2>(microkf_test::load_oracle("kf_cv2d_ctrl.json"), joseph, short_form);
}

TEMPLATE_TEST_CASE("sequential and batch updates agree for a diagonal R", "[equivalence]", double,
                   float, microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  // kf_cv2d_ctrl with its correlated R replaced by the diagonal diag(0.25, 0.36), and the
  // first row measuring px + py/2: with the file's H the two rows see independent blocks of P,
  // the first row's update leaves the second row's quantities untouched, and the two paths
  // would agree bit for bit without testing the sequential recursion.
  const OracleCase base = microkf_test::load_oracle("kf_cv2d_ctrl.json");
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
  R(0, 0) = 0.25;
  R(1, 1) = 0.36;
  Eigen::MatrixXd H = *base.H;
  H(0, 2) = 0.5;
  const OracleCase c = double_reference<4, 2, 2>(base, H, R);
  FilterOptions batch, sequential;
  sequential.sequential_update = true;
  lockstep<T, 4, 2, 2>(c, batch, sequential);
  sequential.covariance_form = batch.covariance_form = CovarianceForm::short_form;
  lockstep<T, 4, 2, 2>(c, batch, sequential);
}

TEMPLATE_TEST_CASE("sequential EKF update matches FilterPy's batch EKF on ekf_range",
                   "[equivalence]", double, float, microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  // The scalings of test_extended_kalman_filter_scalars.cpp (see there); double unscaled.
  microkf_test::EkfScaling sc{1.0, 64.0};
  if constexpr (std::is_same_v<T, double>) sc = microkf_test::EkfScaling{1.0, 1.0};
  if constexpr (std::is_same_v<T, microkf::q1_31>) sc = microkf_test::EkfScaling{1.0 / 304, 0.31830988618379067};
  FilterOptions sequential;
  sequential.sequential_update = true;
  const auto H = microkf_test::range_bearing_jacobians(c);
  const double res = microkf::ScalarTraits<T>::resolution();
  // h and Jacobian evaluation errors as in test_extended_kalman_filter_scalars.cpp.
  const bool fixed = microkf::is_fixed_point_v<T>;
  const double h_error = fixed ? (2.0 * 3.14159265358979 * sc.bearing_units_per_rad + 2.0) * res
                               : 3.0 * res * std::max(120.0 * sc.state, 1.6 * sc.bearing_units_per_rad);
  const auto bounds = microkf_test::derive_bounds<T>(c, H, sc.state, sc.D(), h_error, 1.5 * res);
  microkf_test::ReplayTolerance t;
  if constexpr (std::is_same_v<T, double>) {
    t = microkf_test::ReplayTolerance::from_hint(c, 1e-9);
  } else {
    t.per_step = &bounds.steps;
    t.nis_abs = 2 * (2.0 + 1.0 / bounds.s_min) * bounds.rho_abs;
    if constexpr (fixed) t.nis_max = microkf::to_double(T::from_raw(0x7fffffff));
  }
  microkf_test::require_within(microkf_test::replay_ekf_range<T>(c, sequential, sc, t), c, t, false);
}
