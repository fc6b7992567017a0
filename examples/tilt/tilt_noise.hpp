// Sensor noise measured at rest (host only): the physical inputs of the filter parameters.
//
// Over a window where the sensor is known to be still (by default the first 4 s of a
// recording, before any reference is even available) it measures
//   - the gyro x standard deviation sigma_g (-> noise density N = sigma_g sqrt(dt)), which
//     includes the gyro quantisation (a step q contributes q^2 / 12);
//   - the gyro quantum q (the smallest non-zero difference of gyro x values);
//   - the standard deviation of the accelerometer angle atan2(a_y, a_z), times g: the noise
//     of the accelerometer in the direction that moves the angle (the radial direction does
//     not affect theta in any of the filters);
//   - the mean |a| (the gravity the accelerometer reads) and the gyro means (reported only:
//     estimation mode must find the bias itself).
#pragma once

#include "tilt_csv.hpp"
#include "tilt_params.hpp"

#include <cmath>
#include <cstddef>

namespace tilt {

struct RestNoise {
  double begin = 0, end = 0;   ///< s
  std::size_t samples = 0;
  double dt = 0;               ///< s, mean sample period
  double gyro_mean[3] = {0, 0, 0};
  double gyro_std_x = 0;       ///< rad/s
  double gyro_quantum = 0;     ///< rad/s
  double acc_std_y = 0, acc_std_z = 0; ///< m/s^2
  double acc_angle_std = 0;    ///< rad
  double acc_norm_mean = 0;    ///< m/s^2
};

inline RestNoise measure_rest_noise(const Recording& r, double begin, double end) {
  RestNoise n;
  n.begin = begin;
  n.end = end;
  double s_g[3] = {0, 0, 0}, s_gx2 = 0, s_ay = 0, s_ay2 = 0, s_az = 0, s_az2 = 0, s_a = 0, s_a2 = 0,
         s_norm = 0;
  double quantum = 0;
  std::size_t first = 0, last = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (r.t[i] < begin || !(r.t[i] < end)) continue;
    if (n.samples == 0) first = i;
    last = i;
    ++n.samples;
    s_g[0] += r.gyr_x[i];
    s_g[1] += r.gyr_y[i];
    s_g[2] += r.gyr_z[i];
    s_gx2 += r.gyr_x[i] * r.gyr_x[i];
    s_ay += r.acc_y[i];
    s_ay2 += r.acc_y[i] * r.acc_y[i];
    s_az += r.acc_z[i];
    s_az2 += r.acc_z[i] * r.acc_z[i];
    const double a = std::atan2(r.acc_y[i], r.acc_z[i]);
    s_a += a;
    s_a2 += a * a;
    s_norm += std::sqrt(r.acc_x[i] * r.acc_x[i] + r.acc_y[i] * r.acc_y[i] + r.acc_z[i] * r.acc_z[i]);
    if (i > first) {
      const double d = std::fabs(r.gyr_x[i] - r.gyr_x[i - 1]);
      if (d > 1e-9 && (quantum == 0 || d < quantum)) quantum = d;
    }
  }
  if (n.samples < 2) return n;
  const double k = static_cast<double>(n.samples);
  auto sd = [k](double s, double s2) {
    const double v = s2 / k - (s / k) * (s / k);
    return v > 0 ? std::sqrt(v) : 0.0;
  };
  for (int a = 0; a < 3; ++a) n.gyro_mean[a] = s_g[a] / k;
  n.gyro_std_x = sd(s_g[0], s_gx2);
  n.gyro_quantum = quantum;
  n.acc_std_y = sd(s_ay, s_ay2);
  n.acc_std_z = sd(s_az, s_az2);
  n.acc_angle_std = sd(s_a, s_a2);
  n.acc_norm_mean = s_norm / k;
  n.dt = (r.t[last] - r.t[first]) / (k - 1.0);
  return n;
}

/// The noise parameters that follow from a rest measurement (the rest keep their defaults).
inline TiltParams params_from_rest_noise(const RestNoise& n, TiltParams p = TiltParams{}) {
  p.gyro_noise_density = n.gyro_std_x * std::sqrt(n.dt);
  p.gravity = n.acc_norm_mean;
  p.accel_noise = n.acc_angle_std * n.acc_norm_mean;
  return p;
}

} // namespace tilt
