// Physical parameters of the tilt case study (SI units throughout).
//
// Every number here is a property of the sensor or of the motion model, not a tuning knob fitted
// to a recording: docs/tilt.md says where each value comes from. The defaults are typical of a
// consumer MEMS IMU; the host demo replaces the noise values by ones measured at rest in the
// first seconds of the recording it processes.
#pragma once

namespace tilt {

struct TiltParams {
  // --- gyroscope -------------------------------------------------------------------------
  /// White rate noise density N (rad/s/sqrt(Hz)), i.e. the angle random walk. Measured as the
  /// gyro standard deviation at rest times sqrt(sample period); it then already contains the
  /// gyro quantisation (step q adds q^2/12 per sample).
  double gyro_noise_density = 1.2e-4;
  /// Bias random walk K (rad/s/sqrt(s)): how fast the bias may drift (bias instability).
  double bias_random_walk = 3.5e-5;
  /// Variance floor of the bias (rad/s, 0: none): process noise keeps P_b at or above it.
  double min_bias_sigma = 0.0;

  // --- accelerometer ---------------------------------------------------------------------
  /// Magnitude of gravity the accelerometer reads at rest (m/s^2).
  double gravity = 9.80665;
  /// Per-axis accelerometer noise at rest (m/s^2, standard deviation of one delivered sample).
  double accel_noise = 0.05;
  /// Motion model error of the accelerometer as a gravity sensor: the angle error it causes is
  /// about |a_lin| / g, and | |a| - g | / g is the part of |a_lin| / g one can observe. The
  /// angle variance grows by (motion_gain * | |a| - g | / g)^2 (rad^2).
  double motion_gain = 1.0;
  /// Upper limit of the accelerometer angle standard deviation (rad). It keeps R inside the
  /// range of the fixed-point formats; its effect on double is below 0.01 deg RMSE.
  double max_angle_sigma = 5.0 * 3.14159265358979323846 / 180.0;

  /// Upper limit of the angle's own standard deviation in P (rad): process noise that would
  /// take P_theta beyond it is not added (a variance ceiling, as in PX4's EKF2). Beyond a few
  /// degrees the accelerometer (at most max_angle_sigma) re-anchors the angle within a few
  /// steps anyway; the ceiling keeps P, S and the UKF's sigma points inside the range of q1_31
  /// and q16_16.
  double max_angle_state_sigma = 5.0 * 3.14159265358979323846 / 180.0;

  // --- 2D kinematics ---------------------------------------------------------------------
  /// The in-plane angle rate is gyr_x - tan(phi) (gyr_y sin(theta) + gyr_z cos(theta)), phi the
  /// out-of-plane tilt of the sensor x axis (exact 2D kinematics). tan(phi) comes from the
  /// accelerometer, so it is clipped to this value (0 disables the correction: 1-axis model).
  double max_out_of_plane_tan = 0.57735026918962576; // tan(30 deg)
  /// Model error of that correction: tan(phi) from the accelerometer is off by about the same
  /// | |a| - g | / g, so the rate error is |omega_perp| * (gain * | |a| - g | / g + clipped part).
  double model_error_gain = 1.0;

  // --- start-up ----------------------------------------------------------------------------
  double initial_angle_sigma = 3.14159265358979323846 / 180.0;     ///< rad (1 deg)
  double initial_bias = 0.0;                                         ///< rad/s
  double initial_bias_sigma = 3.0 * 3.14159265358979323846 / 180.0; ///< rad/s: MEMS turn-on bias

  // --- accelerometer calibration in the plane (from calibration mode) ----------------------
  double acc_offset_y = 0.0;  ///< m/s^2, subtracted
  double acc_offset_z = 0.0;  ///< m/s^2, subtracted
  double acc_scale = 1.0;     ///< common in-plane scale, divided out
};

} // namespace tilt
