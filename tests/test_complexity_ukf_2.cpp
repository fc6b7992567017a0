// UnscentedKalmanFilter (unscented predict and update) and the hybrid filter (linear predict,
// unscented update) operation counts equal the closed forms: sweep points [36, 71).
#include "test_complexity_filters.hpp"

TEST_CASE("UnscentedKalmanFilter and hybrid operation counts equal the closed forms, sweep points 36-71",
          "[complexity][ukf][hybrid]") {
  complexity_test::UnscentedCounts t;
  complexity_test::for_points<36, 71>(t);
  CHECK(t.points == 71 - 36);
}
