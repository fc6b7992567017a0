// The tilt EKF (gravity measurement) on the library's scaling (examples/tilt/tilt_scaled_ekf.hpp)
// on the whole of both shipped recordings (BROAD trials 02 and 05, CC BY 4.0; examples/tilt/data/README.md): q16_16
// and q1_31 against the same code on double, at 285.7 Hz and 26 Hz, with and without an
// injected gyro bias (tests/support/microkf_test/tilt_tracking.hpp).
#include "tilt_scaled_ekf.hpp"

#include <microkf_test/synthetic_imu.hpp>
#include <microkf_test/tilt_tracking.hpp>

#include <string>

TEST_CASE("Scaled tilt EKF: q16_16 and q1_31 track double over the whole recording") {
  // Trial 02 (slow rotations about one axis) and trial 05 (rests between mostly 3D motions:
  // the rotation axis comes near vertical, the in-plane accelerometer vanishes).
  const std::string file = GENERATE(as<std::string>{}, "02_undisturbed_slow_rotation_B.csv",
                                    "05_undisturbed_slow_rotation_with_breaks_B.csv");
  microkf_test::check_tilt_tracks_double<tilt::ScaledTiltEkf>(file);
}

TEST_CASE("Scaled tilt EKF: q16_16 and q1_31 track double on synthetic stress") {
  using microkf_test::ImuCondition;
  const ImuCondition c = GENERATE(ImuCondition::axis_near_vertical, ImuCondition::long_rest,
                                  ImuCondition::fast_motion, ImuCondition::gyro_saturation,
                                  ImuCondition::cold_start_bias);
  const double bias_deg_s = c == ImuCondition::cold_start_bias ? 11.5 : 2.0;  // 0.2 rad/s
  microkf_test::check_tilt_tracks_double<tilt::ScaledTiltEkf>(microkf_test::synthetic_imu(c),
                                                             microkf_test::to_string(c), {0.0, bias_deg_s});
}
