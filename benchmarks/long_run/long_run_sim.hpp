// Long-run simulation of the tilt filters (examples/tilt): a synthetic IMU with realistic noise
// and a drifting gyro bias, fed sample by sample to tilt::TiltRunner, with the error statistics
// of the estimate against the simulated truth. Shared by the long_run benchmark program
// (10^7 steps) and tests/test_long_run.cpp (10^5 steps in the suite).
//
// Truth (rotation about the sensor x axis, sample period dt = 1 / 285.7 s as in the BROAD
// recordings the tilt demo processes; Config changes the motion):
//   theta(t) = 2 pi t / 600 s + 1.0 sin(2 pi t / 40 s) + 0.3 sin(2 pi t / 7.3 s)  (rad)
// one full turn every 10 minutes (so the estimate crosses +-180 deg and the wrap is exercised),
// plus swings up to 0.5 rad/s. Gyro: gyr_x = dtheta/dt + b + n_g, n_g ~ N(0, N^2 / dt), gyr_y,z
// pure noise; bias b(0) = 0.5 deg/s, random walk b += K sqrt(dt) n (N, K from TiltParams:
// 1.2e-4 rad/s/sqrt(Hz), 3.5e-5 rad/s/sqrt(s), a consumer MEMS gyro). Accelerometer: g
// [0, sin theta, cos theta] plus N(0, sigma_a^2) per axis, sigma_a = 0.05 m/s^2. The noise is
// SplitMix64 + Box-Muller with a fixed seed: every run sees the same truth.
//
// Statistics after a 60 s warm-up: RMS and max |angle error| (deg), RMS bias error (deg/s),
// the worst RMS over blocks of 10^5 steps (drift would show as a growing block RMS), the
// filter's own final sigma, step statuses and the sticky overflow flag over the whole run.
#pragma once

#include <tilt_input.hpp>
#include <tilt_params.hpp>
#include <tilt_runner.hpp>

#include <microkf/scalar/overflow_flag.hpp>
#include <microkf/status.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>

namespace long_run {

/// SplitMix64 (Steele, Lea & Flood 2014) and Box-Muller: the same sequence everywhere.
class Random {
public:
  explicit Random(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double t = 6.283185307179586476925 * uniform();
    spare_ = r * std::sin(t);
    has_spare_ = true;
    return r * std::cos(t);
  }

private:
  std::uint64_t s_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

struct Config {
  long steps = 10000000;
  double dt = 1.0 / 285.7;
  std::uint64_t seed = 0x5EED2026u;
  double initial_bias = 0.5 / kDeg;   ///< rad/s
  double warmup = 60.0;               ///< s excluded from the statistics
  long block = 100000;                ///< steps per block RMS
  double divergence_deg = 5.0;        ///< |angle error| beyond this after warm-up: diverged
  // The motion: theta(t) = offset + turn_rate t + swing1 sin(2 pi t / 40 s) + swing2 sin(2 pi t / 7.3 s).
  double offset = 0.0;                ///< rad
  double turn_rate = 2 * kPi / 600.0; ///< rad/s: a full turn every 10 minutes
  double swing1 = 1.0, swing2 = 0.3;  ///< rad
};

struct Stats {
  long steps = 0;
  long ok = 0, saturated = 0, other_failures = 0;
  bool overflow_flag = false;         ///< the sticky flag after the run (any saturation at all)
  double rms_angle_deg = 0, max_angle_deg = 0, rms_bias_deg_s = 0, final_bias_error_deg_s = 0;
  double worst_block_rms_deg = 0, first_block_rms_deg = 0, last_block_rms_deg = 0;
  double final_angle_sigma_deg = 0;
  double seconds = 0;                 ///< wall time of the run
  double cpu_seconds = 0;             ///< processor time of the run (std::clock)
  bool diverged = false;
};

/// Wraps an angle difference to (-pi, pi].
inline double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

template <tilt::FilterKind K, class T>
Stats run(const Config& cfg, const tilt::TiltParams& params = tilt::TiltParams{}) {
  tilt::TiltRunner<K, T, double> runner(params, cfg.dt);
  Random rng(cfg.seed);
  const double g = params.gravity, sa = params.accel_noise;
  const double sg = params.gyro_noise_density / std::sqrt(cfg.dt);
  const double sb = params.bias_random_walk * std::sqrt(cfg.dt);
  const double w0 = cfg.turn_rate, w1 = 2 * kPi / 40.0, w2 = 2 * kPi / 7.3;
  const auto truth = [&](double t) {
    return cfg.offset + w0 * t + cfg.swing1 * std::sin(w1 * t) + cfg.swing2 * std::sin(w2 * t);
  };
  double bias = cfg.initial_bias;
  Stats st;
  const long warm = static_cast<long>(cfg.warmup / cfg.dt);
  double se = 0, sbe = 0, block_se = 0;
  long n = 0, block_n = 0, blocks = 0;
  microkf::clear_overflow_flag();
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (long k = 0; k < cfg.steps; ++k) {
    const double t = static_cast<double>(k) * cfg.dt;
    const double theta = truth(t);
    // Mean rate over the step (theta(t) - theta(t - dt)) / dt: what an integrating gyro reports.
    const double rate = (theta - truth(t - cfg.dt)) / cfg.dt;
    tilt::ImuSample<double> s;
    s.gyr_x = rate + bias + sg * rng.normal();
    s.gyr_y = sg * rng.normal();
    s.gyr_z = sg * rng.normal();
    s.acc_x = sa * rng.normal();
    s.acc_y = g * std::sin(theta) + sa * rng.normal();
    s.acc_z = g * std::cos(theta) + sa * rng.normal();
    // The filter estimates the bias that applied over this step; the walk moves it after.
    const double bias_now = bias;
    bias += sb * rng.normal();

    const microkf::Status status = runner.step(s, cfg.dt);
    if (status == microkf::Status::ok) ++st.ok;
    else if (status == microkf::Status::saturated) ++st.saturated;
    else ++st.other_failures;

    if (k < warm) continue;
    const double e = wrap(static_cast<double>(runner.angle()) - theta) * kDeg;
    const double eb = (static_cast<double>(runner.bias()) - bias_now) * kDeg;
    se += e * e;
    sbe += eb * eb;
    ++n;
    block_se += e * e;
    ++block_n;
    const double ae = std::abs(e);
    if (ae > st.max_angle_deg) st.max_angle_deg = ae;
    if (block_n == cfg.block || k == cfg.steps - 1) {
      const double rms = std::sqrt(block_se / static_cast<double>(block_n));
      if (blocks == 0) st.first_block_rms_deg = rms;
      st.last_block_rms_deg = rms;
      if (rms > st.worst_block_rms_deg) st.worst_block_rms_deg = rms;
      ++blocks;
      block_se = 0;
      block_n = 0;
    }
    if (k == cfg.steps - 1) st.final_bias_error_deg_s = eb;
  }
  const auto stop = std::chrono::steady_clock::now();
  st.seconds = std::chrono::duration<double>(stop - start).count();
  st.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  st.steps = cfg.steps;
  st.overflow_flag = microkf::overflow_flag();
  st.rms_angle_deg = n > 0 ? std::sqrt(se / static_cast<double>(n)) : 0.0;
  st.rms_bias_deg_s = n > 0 ? std::sqrt(sbe / static_cast<double>(n)) : 0.0;
  st.final_angle_sigma_deg = static_cast<double>(runner.angle_sigma()) * kDeg;
  st.diverged = !(st.max_angle_deg <= cfg.divergence_deg);
  return st;
}

} // namespace long_run
