// SteadyStateKalmanFilter operation counts equal the closed forms: sweep points [36, 71).
#include "test_complexity_steady_state.hpp"

TEST_CASE("SteadyStateKalmanFilter operation counts equal the closed forms, sweep points 36-71",
          "[complexity][steady_state]") {
  complexity_test::SteadyStateCounts t;
  complexity_test::for_points<36, 71>(t);
  CHECK(t.points == 71 - 36);
}
