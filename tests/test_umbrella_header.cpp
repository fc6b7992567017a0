// The umbrella header compiles on its own, under the project's strict warnings, and exposes the
// public names users' firmware builds on.
#include <microkf/microkf.hpp>

#include <microkf_test/catch.hpp>

TEST_CASE("umbrella header exposes the version") {
  STATIC_REQUIRE(microkf::version_major == MICROKF_VERSION_MAJOR);
  CHECK(microkf::version_minor >= 0);
}

TEST_CASE("overflow scope keeps the caller's sticky flag") {
  microkf::clear_overflow_flag();
  {
    microkf::OverflowScope scope;
    CHECK_FALSE(scope.saturated());
    microkf::raise_overflow_flag();
    CHECK(scope.saturated());
  }
  CHECK(microkf::overflow_flag()); // raised inside, stays raised for the caller
  microkf::set_overflow_flag(true);
  {
    microkf::OverflowScope scope;
    CHECK_FALSE(scope.saturated()); // the step starts clean
  }
  CHECK(microkf::overflow_flag()); // the earlier raise survives
  microkf::clear_overflow_flag();
}
