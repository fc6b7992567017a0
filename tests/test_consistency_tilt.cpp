// Monte-Carlo NEES and NIS of the tilt filters (examples/tilt/tilt_model.hpp): KF (measurement
// (a), the accelerometer angle), EKF, UKF and hybrid (measurement (b), the gravity projection
// g [sin theta, cos theta]), double and float gated, Q16.16 and Q1.31 reported.
//
// State x = [theta, b] (angle, gyro bias), input u = gyro rate:
//   theta_k = theta_{k-1} + dt (u_k - b_{k-1}) + w_theta,  b_k = b_{k-1} + w_b,
//   Q = diag(N^2 dt, K^2 dt),  dt = 0.01 s,  N = 1e-3 rad/s/sqrt(Hz),  K = 1e-3 rad/s/sqrt(s);
//   (a) z = theta + v, var (sigma_a / g)^2;  (b) z = g [sin theta, cos theta] + v, var sigma_a^2
//   per axis, sigma_a = 0.05 m/s^2 (a consumer MEMS accelerometer at rest).
// N and K are ten to thirty times a good MEMS gyro's, so that Q is resolved by Q16.16 too
// (K^2 dt of a real gyro is 0.1 lsb there; the tilt runner accumulates it, this test drives the
// model directly). u_k = 0.02 + 0.5 sin(0.03 k) rad/s. The truth follows the model exactly, in
// double; the filters see it through the units of TiltUnits<T> (tilt_units.hpp), and NEES and
// NIS are formed in SI (covariances divided by the scale c, NIS multiplied by it).
// Gates as in test_consistency_linear.cpp.
#include <microkf_test/catch.hpp>

#include "test_consistency_common.hpp"

#include <tilt_model.hpp>
#include <tilt_units.hpp>
#include <tilt_units_fixed.hpp>

#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/merwe_sigma_points.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <cmath>

namespace {

using consistency::Random;
using consistency::StepStats;
using microkf::Status;

constexpr int kRuns = 500;
constexpr int kSteps = 200;
constexpr double kDt = 0.01;
constexpr double kGyroNoise = 1e-3, kBiasWalk = 1e-3, kAccelNoise = 0.05, kG = 9.80665;
constexpr double kTheta0 = 0.3, kThetaSigma0 = 0.05, kBias0 = 0.0, kBiasSigma0 = 0.02;

enum class Kind { kf, ekf, ukf, hybrid };

// TiltUnits<T>::make takes (dt_nominal, gravity) or, in older trees, (dt_nominal) only.
template <class U>
auto make_units(int) -> decltype(U::make(kDt, kG)) {
  return U::make(kDt, kG);
}
template <class U>
tilt::Units make_units(long) {
  return U::make(kDt);
}

template <Kind K, class T>
struct FilterOf {
  using type = microkf::KalmanFilter<T, 2, 1, 1>;
};
template <class T>
struct FilterOf<Kind::ekf, T> {
  using type = microkf::ExtendedKalmanFilter<T, 2, 2, 1>;
};
template <class T>
struct FilterOf<Kind::ukf, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 2, 1>;
};
template <class T>
struct FilterOf<Kind::hybrid, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 2, 1>;
};

template <Kind K, class T>
struct Scenario {
  using Filter = typename FilterOf<K, T>::type;
  const tilt::Units units = make_units<tilt::TiltUnits<T>>(0);
  const double A = units.angle, Bb = units.bias, G = units.accel, c = units.cov_scale;
  tilt::TiltProcess<T> process;
  tilt::GravityMeasurement<T> gravity{kG, units};
  Filter filter = make_filter();
  double theta = 0, bias = 0;  // truth, SI
  int k = 0;

  Filter make_filter() const {
    tilt::TiltState<T> x0;
    x0(0) = T(kTheta0 / A);
    x0(1) = T(kBias0 / Bb);
    tilt::TiltMatrix<T> p0 = tilt::TiltMatrix<T>::Zero();
    p0(0, 0) = T(c * kThetaSigma0 * kThetaSigma0 / (A * A));
    p0(1, 1) = T(c * kBiasSigma0 * kBiasSigma0 / (Bb * Bb));
    if constexpr (K == Kind::ukf || K == Kind::hybrid) {
      return Filter(x0, p0, microkf::MerweSigmaPoints<T>{1.0, 0.0, 1.0});
    } else {
      return Filter(x0, p0);
    }
  }

  explicit Scenario(Random& rng) {
    process.set_dt(kDt, units);
    process.q.setZero();
    process.q(0, 0) = T(c * kGyroNoise * kGyroNoise * kDt / (A * A));
    process.q(1, 1) = T(c * kBiasWalk * kBiasWalk * kDt / (Bb * Bb));
    gravity.r.setZero();
    gravity.r(0, 0) = T(c * kAccelNoise * kAccelNoise / (G * G));
    gravity.r(1, 1) = gravity.r(0, 0);
    theta = kTheta0 + kThetaSigma0 * rng.normal();
    bias = kBias0 + kBiasSigma0 * rng.normal();
  }

  StepStats step(Random& rng) {
    ++k;
    const double rate = 0.02 + 0.5 * std::sin(0.03 * k);
    theta = theta + kDt * (rate - bias) + kGyroNoise * std::sqrt(kDt) * rng.normal();
    bias = bias + kBiasWalk * std::sqrt(kDt) * rng.normal();

    Eigen::Matrix<T, 1, 1> u;
    u(0) = T(rate * units.dt_nominal / A);
    Status p;
    if constexpr (K == Kind::kf || K == Kind::hybrid) {
      p = filter.predict(process.F(), process.B(), u, process.q);
    } else {
      p = filter.predict(process, u, T(kDt));
    }
    StepStats s;
    if constexpr (K == Kind::kf) {
      const double sigma = kAccelNoise / kG;
      Eigen::Matrix<T, 1, 1> z, R;
      z(0) = T((theta + sigma * rng.normal()) / A);
      R(0) = T(c * sigma * sigma / (A * A));
      const auto r = filter.update(tilt::AngleMeasurement<T>::H(), R, z);
      s.ok = r.status == Status::ok;
      s.nis = microkf::to_double(r.nis) * c;
    } else {
      Eigen::Matrix<T, 2, 1> z;
      z(0) = T((kG * std::sin(theta) + kAccelNoise * rng.normal()) / G);
      z(1) = T((kG * std::cos(theta) + kAccelNoise * rng.normal()) / G);
      // The update's frame is turned by the predicted angle (GravityMeasurement): z likewise.
      gravity.center = filter.x()(0);
      const auto r = filter.update(gravity, gravity.rotate_measurement(z));
      s.ok = r.status == Status::ok;
      s.nis = microkf::to_double(r.nis) * c;
    }
    s.ok = s.ok && p == Status::ok;
    using microkf::to_double;
    const auto& x = filter.x();
    const auto& P = filter.P();
    s.nees = consistency::quadratic2(theta - to_double(x(0)) * A, bias - to_double(x(1)) * Bb,
                                     to_double(P(0, 0)) * A * A / c, to_double(P(1, 0)) * A * Bb / c,
                                     to_double(P(1, 1)) * Bb * Bb / c);
    return s;
  }
};

template <Kind K, class T>
consistency::Summary run(const char* label) {
  const int m = K == Kind::kf ? 1 : 2;
  const consistency::Summary s =
      consistency::monte_carlo<Scenario<K, T>>(kRuns, kSteps, 20261214u, 2, m);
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

TEST_CASE("consistency, tilt model: KF double and float", "[consistency][tilt][kf]") {
  require_consistent(run<Kind::kf, double>("tilt KF double"));
  require_consistent(run<Kind::kf, float>("tilt KF float"));
}

TEST_CASE("consistency, tilt model: EKF double and float", "[consistency][tilt][ekf]") {
  require_consistent(run<Kind::ekf, double>("tilt EKF double"));
  require_consistent(run<Kind::ekf, float>("tilt EKF float"));
}

TEST_CASE("consistency, tilt model: UKF and hybrid double and float", "[consistency][tilt][ukf]") {
  require_consistent(run<Kind::ukf, double>("tilt UKF double"));
  require_consistent(run<Kind::ukf, float>("tilt UKF float"));
  require_consistent(run<Kind::hybrid, double>("tilt hybrid double"));
  require_consistent(run<Kind::hybrid, float>("tilt hybrid float"));
}

TEST_CASE("consistency, tilt model: fixed-point figures (reported, not gated)",
          "[consistency][tilt][fixed]") {
  // Recorded in docs/reliability.md next to the floating-point figures. Only completion is
  // gated, for Q16.16: every step returns ok.
  const auto kf = run<Kind::kf, microkf::q16_16>("tilt KF q16_16");
  const auto ekf = run<Kind::ekf, microkf::q16_16>("tilt EKF q16_16");
  const auto ukf = run<Kind::ukf, microkf::q16_16>("tilt UKF q16_16");
  const auto hyb = run<Kind::hybrid, microkf::q16_16>("tilt hybrid q16_16");
  CHECK(kf.failed_steps == 0);
  CHECK(ekf.failed_steps == 0);
  CHECK(ukf.failed_steps == 0);
  CHECK(hyb.failed_steps == 0);
  run<Kind::kf, microkf::q1_31>("tilt KF q1_31");
  run<Kind::ekf, microkf::q1_31>("tilt EKF q1_31");
  run<Kind::ukf, microkf::q1_31>("tilt UKF q1_31");
  run<Kind::hybrid, microkf::q1_31>("tilt hybrid q1_31");
}
