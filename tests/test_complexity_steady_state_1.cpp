// SteadyStateKalmanFilter operation counts equal the closed forms: sweep points [0, 36).
#include "test_complexity_steady_state.hpp"

TEST_CASE("SteadyStateKalmanFilter operation counts equal the closed forms, sweep points 0-36",
          "[complexity][steady_state]") {
  complexity_test::SteadyStateCounts t;
  complexity_test::for_points<0, 36>(t);
  CHECK(t.points == 36 - 0);
}
