// KalmanFilter and ExtendedKalmanFilter operation counts equal the closed forms: sweep points
// [24, 48). One translation unit for both: they share the update and covariance kernels, so
// the EKF adds few instantiations to the build.
#include "test_complexity_filters.hpp"
#include "test_complexity_kf.hpp"

TEST_CASE("KalmanFilter operation counts equal the closed forms, sweep points 24-48",
          "[complexity][kf]") {
  complexity_test::KalmanFilterCounts t;
  complexity_test::for_points<24, 48>(t);
  CHECK(t.points == 48 - 24);
}

TEST_CASE("ExtendedKalmanFilter operation counts equal the closed forms, sweep points 24-48",
          "[complexity][ekf]") {
  complexity_test::ExtendedKalmanFilterCounts t;
  complexity_test::for_points<24, 48>(t);
  CHECK(t.points == 48 - 24);
}
