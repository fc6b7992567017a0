// The tilt runners (examples/tilt/tilt_runner.hpp) on the library filters: the linear KF
// against an independent plain-double implementation, the filter kinds against each other,
// bias compensation on synthetic data, and every scalar on the shipped recording.
#include "tilt_csv.hpp"
#include "tilt_input.hpp"
#include "tilt_metrics.hpp"
#include "tilt_noise.hpp"
#include "tilt_run.hpp"
#include "tilt_runner.hpp"

#include <microkf_test/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

using tilt::FilterKind;
using tilt::kPi;

namespace {
constexpr double kDeg = 180.0 / kPi;

/// The 2-state KF of tilt_model.hpp written out by hand in SI units (Simon eqs. 5.19, short
/// form), with the runner's conventions: innovation wrapped, angle wrapped after the update,
/// Q = diag(q_angle, K^2 dt), R = angle_variance, variance ceiling on P_theta.
struct PlainKf {
  double th = 0, b = 0, P00 = 0, P01 = 0, P11 = 0;
  bool init = false;
  tilt::TiltParams p;
  void step(const tilt::StepInput<double>& in) {
    if (!init) {
      th = std::atan2(in.acc_y, in.acc_z);
      b = p.initial_bias;
      P00 = p.initial_angle_sigma * p.initial_angle_sigma;
      P11 = p.initial_bias_sigma * p.initial_bias_sigma;
      init = true;
      return;
    }
    const double dt = in.dt;
    double qa = in.q_angle;
    const double cap = p.max_angle_state_sigma * p.max_angle_state_sigma;
    if (qa > cap - P00) qa = cap - P00 > 0 ? cap - P00 : 0;
    th = th + dt * (in.rate - b);
    const double n00 = P00 - 2 * dt * P01 + dt * dt * P11 + qa;
    const double n01 = P01 - dt * P11;
    P00 = n00;
    P01 = n01;
    P11 += p.bias_random_walk * p.bias_random_walk * dt;
    double y = std::atan2(in.acc_y, in.acc_z) - th;
    while (y > kPi) y -= 2 * kPi;
    while (y <= -kPi) y += 2 * kPi;
    const double S = P00 + tilt::angle_variance(in, p);
    const double k0 = P00 / S, k1 = P01 / S;
    th += k0 * y;
    b += k1 * y;
    P11 -= k1 * P01;
    P01 -= k0 * P01;
    P00 -= k0 * P00;
    while (th > kPi) th -= 2 * kPi;
    while (th <= -kPi) th += 2 * kPi;
  }
};

const tilt::Recording& shipped() {
  static tilt::Recording rec;
  static bool loaded = false;
  if (!loaded) {
    std::string error;
    loaded = tilt::read_recording(std::string(TILT_DATA_DIR) + "/02_undisturbed_slow_rotation_B.csv", rec, error);
    REQUIRE(loaded);
  }
  return rec;
}

std::vector<tilt::StepInput<double>> inputs_of(const tilt::Recording& r, const tilt::TiltParams& p,
                                               std::size_t count) {
  std::vector<tilt::StepInput<double>> in;
  for (std::size_t i = 0; i < count && i < r.size(); ++i) {
    const tilt::ImuSample<double> s{r.gyr_x[i], r.gyr_y[i], r.gyr_z[i], r.acc_x[i], r.acc_y[i], r.acc_z[i]};
    in.push_back(tilt::make_step_input(s, 0.0035, p));
  }
  return in;
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b,
                      std::size_t count = static_cast<std::size_t>(-1)) {
  double s = 0;
  const std::size_t n = std::min(count, a.size());
  for (std::size_t i = 0; i < n; ++i) s += std::pow(tilt::wrap_deg(a[i] - b[i]), 2);
  return std::sqrt(s / static_cast<double>(n));
}

/// A synthetic IMU held still at angle theta (rad) with a constant gyro bias (rad/s), with white
/// noise as measured at rest on the recording (gyro 0.0017 rad/s, accelerometer 0.046 m/s^2 per
/// sample at 285.7 Hz). The braced sample is evaluated left to right: gyro, then y, then z.
struct StillImu {
  StillImu(double theta_rad, double bias_rad_s, unsigned seed)
      : theta(theta_rad), bias(bias_rad_s), rng(seed) {}
  /// Filter parameters for this sensor (its noise, g = 9.81).
  static tilt::TiltParams params() {
    tilt::TiltParams p;
    p.gravity = 9.81;
    p.gyro_noise_density = 0.0017 * std::sqrt(0.0035);
    p.accel_noise = 0.046;
    return p;
  }
  tilt::ImuSample<double> next() {
    return {bias + gyro(rng), 0, 0, 0, 9.81 * std::sin(theta) + accel(rng),
            9.81 * std::cos(theta) + accel(rng)};
  }
  double theta, bias;
  std::mt19937 rng;
  std::normal_distribution<double> gyro{0.0, 0.0017}, accel{0.0, 0.046};
};
} // namespace

TEST_CASE("tilt KF on the library equals a hand-written 2-state KF (double, real data)") {
  const tilt::Recording& rec = shipped();
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  // 0..70 s: rest, bias convergence and a minute of rotations with +-180 deg wraps.
  const auto in = inputs_of(rec, p, 20000);
  tilt::TiltRunner<FilterKind::kf, double> runner(p, 0.0035);
  PlainKf plain;
  plain.p = p;
  double worst_theta = 0, worst_bias = 0;
  for (const auto& s : in) {
    REQUIRE(runner.step(s) == microkf::Status::ok);
    plain.step(s);
    worst_theta = std::max(worst_theta, std::fabs(tilt::wrap_deg((runner.angle() - plain.th) * kDeg)));
    worst_bias = std::max(worst_bias, std::fabs(runner.bias() - plain.b) * kDeg);
  }
  // Joseph form and symmetrised P against the short form: equal for the optimal gain up to
  // round-off, which 20,000 steps of a well-conditioned 2x2 problem keep far below 1e-9.
  CHECK(worst_theta < 1e-9);
  CHECK(worst_bias < 1e-9);
}

TEST_CASE("UKF and hybrid agree (the process model is linear) and are close to the EKF") {
  const tilt::Recording& rec = shipped();
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  const auto in = inputs_of(rec, p, 20000);
  tilt::RateConfig rate;
  rate.dt_nominal = 0.0035;
  const auto ukf = tilt::run_filter<FilterKind::ukf, double>(in, p, rate);
  const auto hyb = tilt::run_filter<FilterKind::hybrid, double>(in, p, rate);
  const auto ekf = tilt::run_filter<FilterKind::ekf, double>(in, p, rate);
  const auto kf = tilt::run_filter<FilterKind::kf, double>(in, p, rate);
  CHECK(ukf.failed + ukf.saturated + hyb.failed + ekf.failed + kf.failed == 0);
  // Unscented predict through a linear f equals the linear predict up to round-off.
  CHECK(rms_difference(ukf.theta_deg, hyb.theta_deg) < 1e-9);
  // The gravity projection is the accelerometer angle linearised; over the spread of a few
  // hundredths of a degree the linearisation error is ~(sigma)^2 / 2: far below 1e-3 deg.
  CHECK(rms_difference(ekf.theta_deg, hyb.theta_deg) < 1e-3);
  CHECK(rms_difference(ekf.theta_deg, kf.theta_deg) < 1e-2);
}

TEMPLATE_TEST_CASE("a constant gyro bias is found from a still start (synthetic)", "", double, float,
                   microkf::q16_16, microkf::q1_31) {
  // Still at 20 deg with a 2.5 deg/s gyro bias, white noise as in the recording.
  const tilt::TiltParams p = StillImu::params();
  const double theta = 20.0 / kDeg, bias = 2.5 / kDeg;
  StillImu imu(theta, bias, 5);
  tilt::TiltRunner<FilterKind::ekf, TestType> runner(p, 0.0035);
  double last_far = 0;
  for (int i = 0; i < 285 * 10; ++i) {
    const tilt::ImuSample<double> s = imu.next();
    REQUIRE(runner.step(s, 0.0035) == microkf::Status::ok);
    if (std::fabs(runner.bias() - bias) * kDeg > 0.1) last_far = 0.0035 * i;
  }
  CHECK(runner.bias() * kDeg == Approx(2.5).margin(0.05));
  CHECK(runner.angle() * kDeg == Approx(20.0).margin(0.1));
  // The bias variance 3 deg/s and the accelerometer's 0.27 deg: sqrt(12 sigma^2 / (f T^3))
  // falls below 0.1 deg/s after ~0.5 s; allow four times that.
  CHECK(last_far < 2.0);
}

TEMPLATE_TEST_CASE("every scalar runs the whole recording at 26 Hz without saturating", "", float,
                   microkf::q16_16, microkf::q1_31) {
  const tilt::Recording& rec = shipped();
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  const auto in = inputs_of(rec, p, rec.size());
  tilt::RateConfig rate;
  rate.factor = 11;
  rate.dt_nominal = 11 * 0.0035;
  for (FilterKind k : {FilterKind::kf, FilterKind::ekf, FilterKind::hybrid}) {
    const auto d = tilt::run_filter_kind<double>(k, in, p, rate);
    const auto t = tilt::run_filter_kind<TestType>(k, in, p, rate);
    CAPTURE(tilt::to_string(k));
    CHECK(t.saturated == 0);
    CHECK(t.failed == 0);
    // Distance to double over the first 100 s (rest and planar rotations; in the 3D motion
    // after it the 2D model does not hold and any difference grows). float: round-off only.
    // With the bias unit schedule (tilt_runner.hpp) every entry of P is resolved: measured
    // q16_16 0.0001 (KF), 0.0000 (EKF), 0.0004 deg (hybrid), q1_31 below 1e-4 deg. Without it
    // the bias variance at rest stalls at a few dozen (q16_16) or a few (q1_31) LSB: 0.012 and
    // 0.045-0.12 deg. float's bound applies to all three (2.5 times q16_16's largest).
    const double bound = 1e-3;
    const std::size_t first_100_s = static_cast<std::size_t>(100.0 / rate.dt_nominal);
    CHECK(rms_difference(t.theta_deg, d.theta_deg, first_100_s) < bound);
  }
}

// ---- q1_31 bias unit schedule (tilt_runner.hpp, "Bias unit schedule") ---------------------

namespace {
using SmallBias = std::integral_constant<int, 0>;
using LargeBias = std::integral_constant<int, 1>;
template <FilterKind K>
using Kind = std::integral_constant<FilterKind, K>;
using KindKf = Kind<FilterKind::kf>;
using KindEkf = Kind<FilterKind::ekf>;
using KindUkf = Kind<FilterKind::ukf>;
using KindHybrid = Kind<FilterKind::hybrid>;
} // namespace

TEST_CASE("q1_31 bias unit: a change of unit keeps the estimate (refining exactly)") {
  const tilt::Recording& rec = shipped();
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  const auto in = inputs_of(rec, p, 11000);  // the start rest (0-38.5 s): the bias has converged
  tilt::TiltRunner<FilterKind::kf, microkf::q1_31> runner(p, 0.0035);
  for (const auto& s : in) REQUIRE(runner.step(s) == microkf::Status::ok);
  const int k = runner.bias_unit_shift();
  REQUIRE(k > 0);  // refined at rest
  const double angle = runner.angle(), angle_sigma = runner.angle_sigma();
  const double bias = runner.bias(), bias_sigma = runner.bias_sigma();
  const double fine_unit = runner.units().bias;

  // Coarsening to the start-up unit rounds b' and P's bias entries once (to 2^-31 there).
  runner.set_bias_unit_shift(0);
  CHECK(runner.bias_unit_shift() == 0);
  CHECK(runner.units().bias == fine_unit * static_cast<double>(1 << k));
  CHECK(runner.angle() == angle);  // the angle and P_theta are not touched
  CHECK(runner.angle_sigma() == angle_sigma);
  CHECK(std::fabs(runner.bias() - bias) <= 0.5 * std::ldexp(runner.units().bias, -31));
  const double fine_pb = std::pow(bias_sigma / fine_unit, 2) * runner.units().cov_scale;
  const double coarse_pb = microkf::to_double(runner.filter().P()(1, 1));
  CHECK(std::fabs(coarse_pb - std::ldexp(fine_pb, -2 * k)) <= 0.5 * std::ldexp(1.0, -31) + 1e-24);
  // Why the schedule exists: in the start-up unit the converged P_b is a few LSB (measured 12
  // at the KF's c = 2^11; 1.5 at the hybrid's 2^8), in the refined one 4^k times more.
  CHECK(coarse_pb < std::ldexp(16.0, -31));
  CHECK(fine_pb > std::ldexp(1.0, 2 * k - 31));

  // Refining is exact: doublings of the stored words, the unit halved.
  const double coarse_bias = runner.bias(), coarse_sigma = runner.bias_sigma();
  const auto coarse_P = runner.filter().P();
  runner.set_bias_unit_shift(k);
  CHECK(runner.bias_unit_shift() == k);
  CHECK(runner.bias() == coarse_bias);
  CHECK(runner.bias_sigma() == Approx(coarse_sigma).epsilon(1e-15));
  const auto fine_P = runner.filter().P();
  CHECK(fine_P(0, 0) == coarse_P(0, 0));
  CHECK(microkf::to_double(fine_P(0, 1)) == std::ldexp(microkf::to_double(coarse_P(0, 1)), k));
  CHECK(microkf::to_double(fine_P(1, 0)) == std::ldexp(microkf::to_double(coarse_P(1, 0)), k));
  CHECK(microkf::to_double(fine_P(1, 1)) == std::ldexp(microkf::to_double(coarse_P(1, 1)), 2 * k));

  // Out-of-range requests are clamped; IEEE types never change unit.
  runner.set_bias_unit_shift(99);
  CHECK(runner.bias_unit_shift() == runner.units().bias_shift_max);
  tilt::TiltRunner<FilterKind::kf, double> ieee(p, 0.0035);
  for (const auto& s : in) REQUIRE(ieee.step(s) == microkf::Status::ok);
  CHECK(ieee.bias_unit_shift() == 0);
}

TEMPLATE_TEST_CASE("q1_31 bias unit follows the bias gain and value bounds (synthetic)", "",
                   SmallBias, LargeBias) {
  // Still at -30 deg; a 0.5 or a 4 deg/s gyro bias. The finest unit, 2880 / 2^8 = 11.25 deg/s,
  // holds 0.5 deg/s at b' = 0.044 but 4 deg/s only at 0.36 > 1/4 (condition (ii)): there the
  // schedule must stop one level coarser.
  const double bias_deg = TestType::value == 0 ? 0.5 : 4.0;
  const tilt::TiltParams p = StillImu::params();
  const double theta = -30.0 / kDeg, bias = bias_deg / kDeg;
  StillImu imu(theta, bias, 11);
  tilt::TiltRunner<FilterKind::hybrid, microkf::q1_31> runner(p, 0.0035);
  tilt::TiltRunner<FilterKind::hybrid, double> reference(p, 0.0035);
  int max_shift = 0;
  double worst = 0, sum2 = 0;
  int n = 0;
  for (int i = 0; i < 285 * 20; ++i) {
    const tilt::ImuSample<double> s = imu.next();
    REQUIRE(runner.step(s, 0.0035) == microkf::Status::ok);
    REQUIRE(reference.step(s, 0.0035) == microkf::Status::ok);
    max_shift = std::max(max_shift, runner.bias_unit_shift());
    // (ii) with its margin: the stored bias never exceeds 3/8 after a step's schedule.
    CHECK(std::fabs(microkf::to_double(runner.filter().x()(1))) < 0.5);
    if (i > 285 * 2) {
      const double e = (runner.angle() - reference.angle()) * kDeg;
      worst = std::max(worst, std::fabs(e));
      sum2 += e * e;
      ++n;
    }
  }
  CHECK(max_shift == (TestType::value == 0 ? 8 : 7));
  CHECK(runner.bias() * kDeg == Approx(bias_deg).margin(0.02));
  // Against double after start-up. What remains is the resolution of P_theta and P_tb at the
  // hybrid's c = 2^8 (P'_t ~ 1,000 LSB at rest, its per-step changes a few LSB): measured max
  // 0.0046 deg, RMS 0.0013 deg (both bias sizes); the bounds are about twice that.
  CHECK(worst < 0.01);
  CHECK(std::sqrt(sum2 / n) < 0.003);
}

TEMPLATE_TEST_CASE("q16_16 and q1_31 follow double on the recording at 285.7 Hz (first 100 s)", "",
                   KindKf, KindEkf, KindUkf, KindHybrid) {
  const tilt::Recording& rec = shipped();
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  const auto in = inputs_of(rec, p, static_cast<std::size_t>(100.0 / 0.0035));
  tilt::RateConfig rate;
  rate.dt_nominal = 0.0035;
  const auto d = tilt::run_filter<TestType::value, double>(in, p, rate);
  const auto q16 = tilt::run_filter<TestType::value, microkf::q16_16>(in, p, rate);
  const auto q31 = tilt::run_filter<TestType::value, microkf::q1_31>(in, p, rate);
  CHECK(q16.saturated + q16.failed + q31.saturated + q31.failed == 0);
  const double diff16 = rms_difference(q16.theta_deg, d.theta_deg);
  const double diff31 = rms_difference(q31.theta_deg, d.theta_deg);
  CAPTURE(diff16, diff31);
  // Measured with the bias unit schedule (every step of the 100 s): q16_16 0.0015 deg (KF, EKF,
  // hybrid), 0.007 (UKF); q1_31 0.0001 (KF, EKF), 0.0007 (UKF), 0.0019 (hybrid). Without it
  // (the demo's mask): q16_16 0.022-0.067, q1_31 0.038-0.12 deg (the stalled bias variance). The bound is the 0.02 deg goal
  // for the RMSE difference, here on the stricter RMS difference.
  CHECK(diff16 < 0.02);
  CHECK(diff31 < 0.02);
}
