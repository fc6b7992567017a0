// Monte-Carlo NEES and NIS of the KF, EKF, UKF and hybrid filter on a linear model, double and
// float gated, Q16.16 reported; and the chi-square quantiles the bounds come from.
//
// Model (white-noise acceleration, Bar-Shalom et al. sec. 6.2.2), x = [position, velocity]:
//   x_k = F x_{k-1} + B u_k + w_k,  F = [[1, T], [0, 1]],  B = [[T^2/2], [T]],
//   Q = q [[T^3/3, T^2/2], [T^2/2, T]],  z_k = x_k(0) + v_k,  R = r,
// T = 0.1 s, q = 1, r = 1, u_k = sin(0.05 k) (a known acceleration). The truth is drawn from
// exactly this model (x_0 ~ N(x0_hat, P0)), in double, so a consistent filter's statistics are
// chi-square distributed (test_consistency_common.hpp).
//
// Gates (R = 500 runs, K = 200 steps, deterministic seeds):
//  - no step fails;
//  - the NIS averaged over runs and steps lies in the 95 % region of chi2(R K m) / (R K);
//  - the NEES run-average lies in the per-step 95 % region of chi2(R n) / R at >= 90 % of the
//    steps (95 % expected; the steps are correlated, so fewer is not rare), and its time
//    average lies in that same per-step region (conservative: averaging only narrows it).
#include <microkf_test/catch.hpp>

#include "test_consistency_common.hpp"

#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/merwe_sigma_points.hpp>
#include <microkf/scalar/eigen.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/math.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>

namespace {

using consistency::Random;
using consistency::StepStats;
using microkf::Status;

constexpr int kRuns = 500;
constexpr int kSteps = 200;
constexpr double kT = 0.1, kQ = 1.0, kR = 1.0;

enum class Kind { kf, ekf, ukf, hybrid };

template <class T>
struct Model {
  using V = Eigen::Matrix<T, 2, 1>;
  using M = Eigen::Matrix<T, 2, 2>;
  using U = Eigen::Matrix<T, 1, 1>;
  M F, Q;
  V B;
  Model() {
    F << T(1.0), T(kT), T(0.0), T(1.0);
    B << T(kT * kT / 2), T(kT);
    Q << T(kQ * kT * kT * kT / 3), T(kQ * kT * kT / 2), T(kQ * kT * kT / 2), T(kQ * kT);
  }
  V f(const V& x, const U& u, const T&) const {
    V out = F * x;
    out += B * u;
    return out;
  }
  M jacobian(const V&, const U&, const T&) const { return F; }
  M noise(const T&) const { return Q; }
};

template <class T>
struct Position {
  static constexpr int rows = 1;
  Eigen::Matrix<T, 1, 2> H{T(1.0), T(0.0)};
  Eigen::Matrix<T, 1, 1> R{T(kR)};
  Eigen::Matrix<T, 1, 1> h(const Eigen::Matrix<T, 2, 1>& x) const {
    Eigen::Matrix<T, 1, 1> z;
    z(0) = x(0);
    return z;
  }
  Eigen::Matrix<T, 1, 2> jacobian(const Eigen::Matrix<T, 2, 1>&) const { return H; }
  Eigen::Matrix<T, 1, 1> noise() const { return R; }
};

template <Kind K, class T>
struct FilterOf {
  using type = microkf::KalmanFilter<T, 2, 1, 1>;
};
template <class T>
struct FilterOf<Kind::ekf, T> {
  using type = microkf::ExtendedKalmanFilter<T, 2, 1, 1>;
};
template <class T>
struct FilterOf<Kind::ukf, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 1, 1>;
};
template <class T>
struct FilterOf<Kind::hybrid, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 1, 1>;
};

// Prior: x0_hat = [0, 1], P0 = diag(4, 1).
constexpr double kP00 = 4.0, kP11 = 1.0;

template <Kind K, class T>
typename FilterOf<K, T>::type make_filter() {
  Eigen::Matrix<T, 2, 1> x0(T(0.0), T(1.0));
  Eigen::Matrix<T, 2, 2> p0;
  p0 << T(kP00), T(0.0), T(0.0), T(kP11);
  if constexpr (K == Kind::ukf || K == Kind::hybrid) {
    return typename FilterOf<K, T>::type(x0, p0, microkf::MerweSigmaPoints<T>{1.0, 0.0, 1.0});
  } else {
    return typename FilterOf<K, T>::type(x0, p0);
  }
}

template <Kind K, class T>
struct Scenario {
  typename FilterOf<K, T>::type filter = make_filter<K, T>();
  Model<T> model;
  Position<T> sensor;
  double x = 0, v = 0;  // truth
  int k = 0;
  // Cholesky factor of Q (double) for the truth's process noise.
  const double l00 = std::sqrt(kQ * kT * kT * kT / 3);
  const double l10 = (kQ * kT * kT / 2) / l00;
  const double l11 = std::sqrt(kQ * kT - l10 * l10);

  explicit Scenario(Random& rng) {
    x = 0.0 + std::sqrt(kP00) * rng.normal();
    v = 1.0 + std::sqrt(kP11) * rng.normal();
  }

  StepStats step(Random& rng) {
    ++k;
    const double u = std::sin(0.05 * k);
    const double w0 = rng.normal(), w1 = rng.normal();
    x = x + kT * v + kT * kT / 2 * u + l00 * w0;
    v = v + kT * u + l10 * w0 + l11 * w1;
    const double z = x + std::sqrt(kR) * rng.normal();

    Eigen::Matrix<T, 1, 1> uu, zz;
    uu(0) = T(u);
    zz(0) = T(z);
    Status p;
    if constexpr (K == Kind::kf || K == Kind::hybrid) {
      p = filter.predict(model.F, model.B, uu, model.Q);
    } else {
      p = filter.predict(model, uu, T(kT));
    }
    microkf::UpdateResult<T, 1> r;
    if constexpr (K == Kind::kf) {
      r = filter.update(sensor.H, sensor.R, zz);
    } else {
      r = filter.update(sensor, zz);
    }
    StepStats s;
    s.ok = p == Status::ok && r.status == Status::ok;
    const auto& xh = filter.x();
    const auto& P = filter.P();
    using microkf::to_double;
    s.nees = consistency::quadratic2(x - to_double(xh(0)), v - to_double(xh(1)), to_double(P(0, 0)),
                                     to_double(P(1, 0)), to_double(P(1, 1)));
    s.nis = to_double(r.nis);
    return s;
  }
};

template <Kind K, class T>
consistency::Summary run(const char* label) {
  const consistency::Summary s =
      consistency::monte_carlo<Scenario<K, T>>(kRuns, kSteps, 20260101u, 2, 1);
  consistency::print(label, s);
  return s;
}

void require_consistent(const consistency::Summary& s) {
  CHECK(s.failed_steps == 0);
  CHECK(s.nis_time_average >= s.nis_time.lo);
  CHECK(s.nis_time_average <= s.nis_time.hi);
  CHECK(s.nees_time_average >= s.nees_step.lo);
  CHECK(s.nees_time_average <= s.nees_step.hi);
  CHECK(s.nees_fraction_inside() >= 0.90);
}

} // namespace

TEST_CASE("chi-square quantiles: exact by bisection, Wilson-Hilferty within its stated error",
          "[consistency]") {
  using consistency::chi_square_quantile;
  using consistency::wilson_hilferty_quantile;
  // Against the published 95 % table the gate uses (6 decimals) for 1..10 dof.
  const double table[11] = {0.0,       3.841459,  5.991465,  7.814728,  9.487729, 11.070498,
                            12.591587, 14.067140, 15.507313, 16.918978, 18.307038};
  for (int k = 1; k <= 10; ++k) {
    CAPTURE(k);
    CHECK(std::abs(chi_square_quantile(0.95, k) - table[k]) < 1e-6);
  }
  // Published two-sided 95 % points for 1000 dof (NIST/SEMATECH e-Handbook table 1.3.6.7.4
  // lists 914.257 and 1089.531).
  CHECK(std::abs(chi_square_quantile(0.025, 1000) - 914.257) < 1e-3);
  CHECK(std::abs(chi_square_quantile(0.975, 1000) - 1089.531) < 1e-3);
  // The quantile inverts the distribution function.
  for (double k : {1.0, 2.0, 1000.0, 100000.0, 200000.0}) {
    for (double p : {0.025, 0.975}) {
      CAPTURE(k, p);
      CHECK(std::abs(consistency::chi_square_cdf(chi_square_quantile(p, k), k) - p) < 1e-10);
    }
  }
  // Wilson-Hilferty's relative error, as stated in test_consistency_common.hpp.
  double worst10 = 0, worst1000 = 0;
  for (double k = 10; k <= 200000; k *= 1.5) {
    for (double p : {0.025, 0.975}) {
      const double e = std::abs(wilson_hilferty_quantile(p, k) / chi_square_quantile(p, k) - 1);
      worst10 = std::max(worst10, e);
      if (k >= 1000) worst1000 = std::max(worst1000, e);
    }
  }
  std::printf("Wilson-Hilferty relative error at 2.5/97.5 %%: %.2e (k >= 10), %.2e (k >= 1000)\n",
              worst10, worst1000);
  CHECK(worst10 < 1e-2);
  CHECK(worst1000 < 2e-6);
}

TEST_CASE("consistency, linear model: KF double and float", "[consistency][kf]") {
  require_consistent(run<Kind::kf, double>("linear KF double"));
  require_consistent(run<Kind::kf, float>("linear KF float"));
}

TEST_CASE("consistency, linear model: EKF double and float", "[consistency][ekf]") {
  require_consistent(run<Kind::ekf, double>("linear EKF double"));
  require_consistent(run<Kind::ekf, float>("linear EKF float"));
}

TEST_CASE("consistency, linear model: UKF and hybrid double and float", "[consistency][ukf]") {
  require_consistent(run<Kind::ukf, double>("linear UKF double"));
  require_consistent(run<Kind::ukf, float>("linear UKF float"));
  require_consistent(run<Kind::hybrid, double>("linear hybrid double"));
  require_consistent(run<Kind::hybrid, float>("linear hybrid float"));
}

TEST_CASE("consistency, linear model: Q16.16 figures (reported, not gated)", "[consistency][q16_16]") {
  // Q16.16 holds Q's T^3/3 = 3.3e-4 as 22 lsb, and P converges to ~0.5 with 2^-16 resolution,
  // so its statistics are a measurement of the format, recorded in docs/reliability.md.
  const auto kf = run<Kind::kf, microkf::q16_16>("linear KF q16_16");
  const auto ekf = run<Kind::ekf, microkf::q16_16>("linear EKF q16_16");
  const auto ukf = run<Kind::ukf, microkf::q16_16>("linear UKF q16_16");
  const auto hyb = run<Kind::hybrid, microkf::q16_16>("linear hybrid q16_16");
  // The one property that is gated: the runs complete (no step fails, nothing saturates).
  CHECK(kf.failed_steps == 0);
  CHECK(ekf.failed_steps == 0);
  CHECK(ukf.failed_steps == 0);
  CHECK(hyb.failed_steps == 0);
}
