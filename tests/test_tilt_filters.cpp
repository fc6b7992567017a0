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
  tilt::TiltParams p;
  p.gravity = 9.81;
  p.gyro_noise_density = 0.0017 * std::sqrt(0.0035);
  p.accel_noise = 0.046;
  std::mt19937 rng(5);
  std::normal_distribution<double> gn(0.0, 0.0017), an(0.0, 0.046);
  const double theta = 20.0 / kDeg, bias = 2.5 / kDeg;
  tilt::TiltRunner<FilterKind::ekf, TestType> runner(p, 0.0035);
  double last_far = 0;
  for (int i = 0; i < 285 * 10; ++i) {
    const tilt::ImuSample<double> s{bias + gn(rng), 0, 0, 0, 9.81 * std::sin(theta) + an(rng),
                                    9.81 * std::cos(theta) + an(rng)};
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
    // q16_16: the stored angle resolves 1.4e-5 deg but P_theta ~ 4,000 LSB at rest (0.02%
    // gain error), measured 0.013 deg. q1_31: the bias variance at rest is a few LSB and
    // stalls (docs/tilt.md), measured 0.045 deg (KF, EKF: c = 2^11) and 0.12 deg (hybrid:
    // c = 2^8); the bounds are about twice the largest.
    const double bound = std::is_same<TestType, float>::value ? 1e-3
                         : std::is_same<TestType, microkf::q16_16>::value ? 0.03 : 0.3;
    const std::size_t first_100_s = static_cast<std::size_t>(100.0 / rate.dt_nominal);
    CHECK(rms_difference(t.theta_deg, d.theta_deg, first_100_s) < bound);
  }
}
