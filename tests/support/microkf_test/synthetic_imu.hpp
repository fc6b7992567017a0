// Synthetic IMU recordings (tilt::Recording, 285.7 Hz) that reproduce, one at a time, the
// conditions under which fixed-point tilt filters used to leave double: the rotation axis near
// vertical (in-plane accelerometer below 1 m/s^2), long rests (the bias variance shrinks for a
// minute), fast motion (7.5 rad/s), gyro saturation (clipped at 250 deg/s) and a cold start
// with a large gyro bias. Each starts with the 4 s rest the noise window needs. The sensor's
// x axis is the rotation axis, phi its angle out of the horizontal plane, theta the in-plane
// angle: a = g [sin phi, cos phi sin theta, cos phi cos theta] (tilt_input.hpp, (1)), and the
// gyro sees theta' on x and phi' across it. Noise from a fixed seed: gyro 0.004 rad/s,
// accelerometer 0.03 m/s^2 per sample.
#pragma once

#include "tilt_csv.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace microkf_test {

enum class ImuCondition { axis_near_vertical, long_rest, fast_motion, gyro_saturation, cold_start_bias };

inline const char* to_string(ImuCondition c) {
  switch (c) {
    case ImuCondition::axis_near_vertical: return "axis near vertical";
    case ImuCondition::long_rest: return "long rest";
    case ImuCondition::fast_motion: return "fast motion";
    case ImuCondition::gyro_saturation: return "gyro saturation";
    case ImuCondition::cold_start_bias: return "cold start, 0.2 rad/s bias";
  }
  return "?";
}

inline tilt::Recording synthetic_imu(ImuCondition condition, std::uint32_t seed = 2017) {
  constexpr double kPi = 3.14159265358979323846, g = 9.81, dt = 0.0035, rest = 4.0;
  const double duration = condition == ImuCondition::long_rest ? 120.0 : 60.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> gyro_noise(0.0, 0.004), acc_noise(0.0, 0.03);
  tilt::Recording r;
  double theta = 0.3, phi = 0.1;
  const double gyro_limit = 250.0 * kPi / 180.0;
  for (double t = 0.0; t < duration; t += dt) {
    const double s = t - rest;  // time into the motion
    double theta_rate = 0.0, phi_rate = 0.0;
    if (s > 0.0) {
      switch (condition) {
        case ImuCondition::axis_near_vertical:
          // phi up to 85 deg over 15 s, held 20 s with theta swinging, back down; the in-plane
          // accelerometer falls to g cos 85 deg = 0.85 m/s^2.
          theta_rate = 0.6 * std::cos(2 * kPi * 0.2 * s);
          phi_rate = s < 15 ? 1.4 / 15 : (s > 35 && s < 50 ? -1.4 / 15 : 0.0);
          break;
        case ImuCondition::long_rest:  // 10 s of swings, 90 s still, 10 s of swings
          theta_rate = (s < 10 || s > 100) ? 1.0 * std::sin(2 * kPi * 0.3 * s) : 0.0;
          break;
        case ImuCondition::fast_motion:  // +-1.2 rad at 1 Hz: 7.5 rad/s peaks
          theta_rate = 1.2 * 2 * kPi * std::cos(2 * kPi * 1.0 * s);
          break;
        case ImuCondition::gyro_saturation:  // 10 rad/s peaks, the gyro clips at 250 deg/s
          theta_rate = 1.6 * 2 * kPi * std::cos(2 * kPi * 1.0 * s);
          break;
        case ImuCondition::cold_start_bias:  // slow swings; the bias is injected by the caller
          theta_rate = 0.8 * std::sin(2 * kPi * 0.1 * s);
          break;
      }
    }
    theta += theta_rate * dt;
    phi += phi_rate * dt;
    auto clip = [&](double w) { return std::fmax(-gyro_limit, std::fmin(gyro_limit, w)); };
    r.t.push_back(t);
    r.gyr_x.push_back(clip(theta_rate + gyro_noise(rng)));
    r.gyr_y.push_back(clip(phi_rate * std::cos(theta) + gyro_noise(rng)));
    r.gyr_z.push_back(clip(-phi_rate * std::sin(theta) + gyro_noise(rng)));
    r.acc_x.push_back(g * std::sin(phi) + acc_noise(rng));
    r.acc_y.push_back(g * std::cos(phi) * std::sin(theta) + acc_noise(rng));
    r.acc_z.push_back(g * std::cos(phi) * std::cos(theta) + acc_noise(rng));
  }
  const std::size_t n = r.t.size();
  r.movement.assign(n, NAN);
  r.theta_ref_deg.assign(n, NAN);
  r.oop_deg.assign(n, NAN);
  return r;
}

} // namespace microkf_test
