// From one IMU sample to the quantities one filter step consumes (in the sensor's own real type:
// double on the host, float on the MCU).
//
// Axis conventions: sensor frame, rotation about the sensor x axis; at rest the specific force
// points up and theta = atan2(acc_y, acc_z) (so z = g [sin theta, cos theta]).
//
// Three things happen here, each a piece of physics the filter would otherwise get wrong:
//  1. In-plane rate (exact 2D kinematics). With u the up vector in the sensor frame,
//     d theta/dt = gyr_x - u_x (gyr_y u_y + gyr_z u_z) / (u_y^2 + u_z^2). With u from the
//     accelerometer, u_x / |u_yz| = tan(phi) (phi: out-of-plane tilt of the x axis) and
//     u_y / |u_yz| = sin(theta), u_z / |u_yz| = cos(theta), so
//         rate = gyr_x - tan(phi) (gyr_y sin(theta) + gyr_z cos(theta)).          (1)
//     A 1-axis model (rate = gyr_x) drifts by several degrees over a minute of rotations
//     with only 2-5 deg of out-of-plane tilt; (1) removes that error.
//  2. Process noise (rad^2 per step):
//         q = N^2 dt + (dt |omega_perp| e)^2,  e = model_error_gain * d + clip,       (2)
//     N the gyro noise density, d = | |a| - g | / g, omega_perp = |(gyr_y, gyr_z)|. tan(phi)
//     from the accelerometer is wrong by about d under linear acceleration, and by the clipped
//     part when |tan(phi)| exceeds the limit (the 2D model is then not valid).
//  3. Accelerometer angle variance (rad^2), white part and motion part:
//         r = (sigma_a^2 + (motion_gain | |a| - g |)^2) / |a_yz|^2,
//     at most max_angle_sigma^2.                                                      (3)
//     An error e perpendicular to the in-plane vector a_yz turns its angle by e / |a_yz|:
//     sigma_a is the noise at rest, and linear acceleration a_lin adds up to |a_lin|, of which
//     | |a| - g | is the observable lower bound. |a_yz| = g cos(phi) at rest, so the angle
//     gets noisier as the x axis tilts out of the plane, and undefined at phi = 90 deg.
//     The gravity-projection measurement (b) uses a_yz scaled to magnitude g (its magnitude
//     says nothing about theta, and is g cos(phi), not g, under out-of-plane tilt), so the
//     same variance times g^2 is its per-axis variance.
#pragma once

#include "tilt_params.hpp"

#include <cmath>

namespace tilt {

/// One raw IMU sample: gyro in rad/s, accelerometer (specific force) in m/s^2, sensor frame.
template <class Real>
struct ImuSample {
  Real gyr_x, gyr_y, gyr_z;
  Real acc_x, acc_y, acc_z;
};

/// What one filter step consumes; also the unit the decimator (tilt_decimation.hpp) sums.
template <class Real>
struct StepInput {
  Real dt = 0;          ///< s, the step's duration
  Real rate = 0;        ///< rad/s, mean in-plane rate over the step: theta grows by rate * dt
  Real acc_y = 0;       ///< m/s^2, calibrated, at the END of the step
  Real acc_z = 0;       ///< m/s^2
  Real q_angle = 0;     ///< rad^2, angle process noise over the step, equation (2)
  Real r_white = 0;     ///< rad^2, white part of the accelerometer angle variance, (3)
  Real r_motion = 0;    ///< rad^2, motion part of (3) (correlated in time: averaging keeps it)
};

/// Accelerometer angle variance (3) with its upper limit.
template <class Real>
Real angle_variance(const StepInput<Real>& in, const TiltParams& p) {
  const Real r = in.r_white + in.r_motion;
  const Real cap = Real(p.max_angle_sigma * p.max_angle_sigma);
  return r < cap ? r : cap;
}

/// Equations (1)-(3) for one sample of duration dt.
template <class Real>
StepInput<Real> make_step_input(const ImuSample<Real>& s, Real dt, const TiltParams& p) {
  using std::sqrt;
  StepInput<Real> in;
  in.dt = dt;
  // Calibrated in-plane accelerometer (offset and common scale from calibration mode).
  const Real inv_scale = Real(1.0 / p.acc_scale);
  in.acc_y = (s.acc_y - Real(p.acc_offset_y)) * inv_scale;
  in.acc_z = (s.acc_z - Real(p.acc_offset_z)) * inv_scale;
  const Real acc_x = s.acc_x;

  const Real g = Real(p.gravity);
  const Real norm_yz = sqrt(in.acc_y * in.acc_y + in.acc_z * in.acc_z);
  const Real norm = sqrt(norm_yz * norm_yz + acc_x * acc_x);
  const Real dev = (norm > g ? norm - g : g - norm) / g;

  // (1): tan(phi) clipped without dividing by a small |a_yz| (x axis near vertical).
  const Real limit = Real(p.max_out_of_plane_tan);
  Real tan_phi = 0, clipped = 0, sin_t = 0, cos_t = 1;
  if (norm_yz > Real(0)) {
    const Real abs_x = acc_x < Real(0) ? -acc_x : acc_x;
    if (abs_x <= limit * norm_yz) {
      tan_phi = acc_x / norm_yz;
    } else {
      tan_phi = acc_x < Real(0) ? -limit : limit;
      clipped = abs_x / norm_yz - limit;
    }
    sin_t = in.acc_y / norm_yz;
    cos_t = in.acc_z / norm_yz;
  } else if (limit > Real(0)) {
    clipped = Real(1); // x axis vertical: the in-plane angle is undefined; distrust the model
  }
  if (!(limit > Real(0))) {
    tan_phi = 0;
    clipped = 0;
  }
  in.rate = s.gyr_x - tan_phi * (s.gyr_y * sin_t + s.gyr_z * cos_t);

  // (2)
  const Real n2 = Real(p.gyro_noise_density * p.gyro_noise_density);
  const Real omega_perp = sqrt(s.gyr_y * s.gyr_y + s.gyr_z * s.gyr_z);
  const Real e = Real(p.model_error_gain) * dev + clipped;
  const Real m = dt * omega_perp * e;
  in.q_angle = n2 * dt + m * m;

  // (3): accel_noise is the noise of one delivered sample (the decimator lowers it when it
  // averages several).
  const Real yz2 = norm_yz * norm_yz > Real(1e-12) ? norm_yz * norm_yz : Real(1e-12);
  const Real sigma_a = Real(p.accel_noise);
  in.r_white = sigma_a * sigma_a / yz2;
  const Real mg = Real(p.motion_gain) * dev * g;
  in.r_motion = mg * mg / yz2;
  return in;
}

} // namespace tilt
