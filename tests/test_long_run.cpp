// The long run of the fixed-point tilt filters, shortened for the suite: 10^5 steps (5.8 min of
// 285.7 Hz data) of every tilt filter on q16_16 and q1_31, on the synthetic IMU of
// benchmarks/long_run/long_run_sim.hpp (realistic gyro and accelerometer noise, drifting bias,
// a full turn every 10 min). The 10^7-step figures come from the long_run benchmark program
// (docs/reliability.md).
//
// Gates: every step ok, the sticky overflow flag clear after the run (nothing saturated,
// neither in the filter nor in the runner's conversions), no divergence (|angle error| <= 5 deg
// after the 60 s warm-up), and an angle RMS error below 0.5 deg (the accelerometer alone gives
// 0.29 deg per sample; the filters reach a few hundredths: a regression of an order of
// magnitude still passes, a filter that stops tracking does not).
#include <microkf_test/catch.hpp>

#include "long_run_sim.hpp"

#include <microkf/scalar/fixed.hpp>

#include <cmath>
#include <cstdio>

namespace {

template <tilt::FilterKind K, class T>
void long_run_check(const char* label) {
  long_run::Config cfg;
  cfg.steps = 100000;
  cfg.block = 10000;
  const long_run::Stats s = long_run::run<K, T>(cfg);
  std::printf("%-14s angle RMS %.4f deg, max %.3f deg, worst block %.4f deg, bias RMS %.5f deg/s, "
              "%ld ok, %ld saturated, %ld failed, flag %s, %.2f s\n",
              label, s.rms_angle_deg, s.max_angle_deg, s.worst_block_rms_deg, s.rms_bias_deg_s,
              s.ok, s.saturated, s.other_failures, s.overflow_flag ? "raised" : "clear", s.seconds);
  CHECK(s.ok == cfg.steps);
  CHECK(s.saturated == 0);
  CHECK(s.other_failures == 0);
  CHECK_FALSE(s.overflow_flag);
  CHECK_FALSE(s.diverged);
  CHECK(s.rms_angle_deg < 0.5);
}

} // namespace

TEST_CASE("long run, 10^5 steps: KF on q16_16 and q1_31", "[long_run][kf]") {
  long_run_check<tilt::FilterKind::kf, microkf::q16_16>("kf q16_16");
  long_run_check<tilt::FilterKind::kf, microkf::q1_31>("kf q1_31");
}

#ifdef TILT_HAVE_EKF
TEST_CASE("long run, 10^5 steps: EKF on q16_16 and q1_31", "[long_run][ekf]") {
  long_run_check<tilt::FilterKind::ekf, microkf::q16_16>("ekf q16_16");
  long_run_check<tilt::FilterKind::ekf, microkf::q1_31>("ekf q1_31");
}
#endif

TEST_CASE("long run, 10^5 steps: UKF on q16_16 and q1_31", "[long_run][ukf]") {
  long_run_check<tilt::FilterKind::ukf, microkf::q16_16>("ukf q16_16");
  long_run_check<tilt::FilterKind::ukf, microkf::q1_31>("ukf q1_31");
}

TEST_CASE("long run, 10^5 steps: hybrid on q16_16 and q1_31", "[long_run][hybrid]") {
  long_run_check<tilt::FilterKind::hybrid, microkf::q16_16>("hybrid q16_16");
  long_run_check<tilt::FilterKind::hybrid, microkf::q1_31>("hybrid q1_31");
}

// At 180 deg: the prediction lies just beyond half a turn while the accelerometer angle is just
// inside -half a turn. The 10^7-step run found the KF runner's innovation saturating there on
// q1_31 (20 times: measured - prior = -1.0001 turn; fixed in tilt_runner.hpp); this is that
// step, made deterministic, for every filter kind and fixed-point scalar.
template <tilt::FilterKind K, class T>
void across_180(const char* label) {
  const double dt = 1.0 / 285.7, g = 9.80665, eps = 1e-4;
  tilt::TiltRunner<K, T, double> runner(tilt::TiltParams{}, dt);
  tilt::ImuSample<double> s{};
  s.acc_y = g * std::sin(long_run::kPi - eps);  // 180 deg - 0.006 deg
  s.acc_z = g * std::cos(long_run::kPi - eps);
  microkf::clear_overflow_flag();
  REQUIRE(runner.step(s, dt) == microkf::Status::ok);  // initialises at 180 - 0.006 deg
  s.gyr_x = 0.5;                                      // +0.1 deg over the step: beyond 180
  s.acc_y = g * std::sin(-long_run::kPi + eps);       // -180 + 0.006 deg
  s.acc_z = g * std::cos(-long_run::kPi + eps);
  const microkf::Status st = runner.step(s, dt);
  INFO(label);
  CHECK(st == microkf::Status::ok);
  CHECK_FALSE(microkf::overflow_flag());
  // The estimate stays at 180 deg (within 0.2 deg), on either side of the wrap.
  CHECK(std::abs(long_run::wrap(static_cast<double>(runner.angle()) - long_run::kPi)) < 0.2 / long_run::kDeg);
}

TEST_CASE("long run: one step across 180 deg, every tilt filter on q16_16 and q1_31", "[long_run][wrap]") {
  across_180<tilt::FilterKind::kf, microkf::q16_16>("kf q16_16");
  across_180<tilt::FilterKind::kf, microkf::q1_31>("kf q1_31");
#ifdef TILT_HAVE_EKF
  across_180<tilt::FilterKind::ekf, microkf::q16_16>("ekf q16_16");
  across_180<tilt::FilterKind::ekf, microkf::q1_31>("ekf q1_31");
#endif
  across_180<tilt::FilterKind::ukf, microkf::q16_16>("ukf q16_16");
  across_180<tilt::FilterKind::ukf, microkf::q1_31>("ukf q1_31");
  across_180<tilt::FilterKind::hybrid, microkf::q16_16>("hybrid q16_16");
  across_180<tilt::FilterKind::hybrid, microkf::q1_31>("hybrid q1_31");
}
