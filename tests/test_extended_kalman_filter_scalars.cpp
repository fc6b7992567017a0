// ExtendedKalmanFilter on float, q16_16 and q1_31 against FilterPy's float64 run of
// ekf_range.json, within per-step bounds derived from each format's resolution and the run's
// conditioning (tests/support/microkf_test/derived_tolerance.hpp).
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/derived_tolerance.hpp>
#include <microkf_test/ekf_replay.hpp>

#include <cmath>

using microkf::FilterOptions;
using microkf::q16_16;
using microkf::q1_31;
using microkf_test::EkfScaling;
using microkf_test::OracleCase;

namespace {

constexpr double pi = 3.14159265358979323846;

/// ulps: the documented accuracy of the scalar's atan2 and sqrt in units of its resolution
/// (floating: relative, about 1 ulp in glibc; q16_16 atan2 0.51 ulp, q1_31 2 ulp, see
/// scalar/fixed_trig.hpp; sqrt is correctly rounded, 0.5 ulp).
template <class T>
void replay_ekf_within_derived(const EkfScaling& sc, double atan2_ulps, const FilterOptions& o = {}) {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  const auto H = microkf_test::range_bearing_jacobians(c);
  const double res = microkf::ScalarTraits<T>::resolution();
  const bool fixed = microkf::is_fixed_point_v<T>;
  // h = [sqrt(dx^2 + dy^2), b atan2(dy, dx)]: the range's two products and the square root,
  // and b times the atan2 error (in the native angle unit, rad or pi rad) plus one multiply.
  // Magnitudes: range a * 120 at most, bearing below 1.6 rad.
  const double native = microkf_test::angles_pi_scaled<T>::value ? pi : 1.0;
  const double range_max = sc.state * 120.0, bearing_max = 1.6 * sc.bearing_units_per_rad;
  const double h_error = fixed ? std::max(3.0 * 0.5 * res, (atan2_ulps * native *
                                                               sc.bearing_units_per_rad + 0.5) * res)
                               : std::max(3.0 * 0.5 * res * range_max,
                                          (atan2_ulps + 1.0) * res * bearing_max);
  // The Jacobian: two divisions and the multiply by b per entry, entries below ~1 in these units.
  const double H_error = 3.0 * 0.5 * res * (fixed ? 1.0 : 1.0);
  const auto bounds = microkf_test::derive_bounds<T>(c, H, sc.state, sc.D(), h_error, H_error);
  microkf_test::ReplayTolerance t;
  t.per_step = &bounds.steps;
  t.nis_abs = 2 * (2.0 + 1.0 / bounds.s_min) * bounds.rho_abs;
  if constexpr (microkf::is_fixed_point_v<T>) t.nis_max = microkf::to_double(T::from_raw(0x7fffffff));
  INFO(bounds.explain());
  WARN("ekf_range on res " << res << " (state scale " << sc.state << ", bearing units per rad "
                           << sc.bearing_units_per_rad << "): " << bounds.explain());
  microkf_test::require_within(microkf_test::replay_ekf_range<T>(c, o, sc, t), c, t, false);
}

} // namespace

TEST_CASE("EKF float matches FilterPy on ekf_range within derived bounds") {
  // Bearing in units of 1/64 rad as for q16_16: the bound is norm-wise, and in radians S would
  // mix 0.25 m^2 with 1e-4 rad^2 (s_min 1e-4) and make the bound meaningless. Floating-point
  // rounding itself is indifferent to the units.
  replay_ekf_within_derived<float>(EkfScaling{1.0, 64.0}, 1.0);
}

TEST_CASE("EKF q16_16 matches FilterPy on ekf_range within derived bounds") {
  // Positions up to 110 and max|P| = 25 fit; the bearing noise (0.5 deg)^2 = 7.6e-5 rad^2 would
  // be 5 LSB, so the bearing is measured in units of 1/64 rad (R' = 0.31, z' < 103).
  replay_ekf_within_derived<q16_16>(EkfScaling{1.0, 64.0}, 0.51);
}

TEST_CASE("EKF q1_31 matches FilterPy on ekf_range within derived bounds") {
  // The bearing in units of pi rad, q1_31's native atan2 output (z' < 0.5). The state scale is
  // pinned between two limits: the bearing Jacobian in filter units, b (dx/r^2) / a, reaches
  // b 0.0098 / a, and the bearing gain, a K / b, reaches a 92.7 / b (K in m/rad). Their product
  // (0.91) does not depend on the scaling, so both fit below 1 only near the balance point
  // a = 1/304 (Jacobian 0.95, gain 0.96; a = 1/256 saturates the gain, 1/320 the Jacobian).
  // This is Q1.31's real limit on this problem: a gain-times-sensitivity near 1.
  replay_ekf_within_derived<q1_31>(EkfScaling{1.0 / 304, 1.0 / pi}, 2.0);
}
