// The tilt model header (examples/tilt): Jacobians against finite differences, the process
// model against F x + B u, and the per-scalar units (wrap, sin/cos, rotated frame, spread).
#include "tilt_model.hpp"

#include <microkf/scalar/eigen.hpp>

#include <microkf_test/catch.hpp>

#include <cmath>

using tilt::kPi;

namespace {
constexpr double kG = 9.81;
constexpr double kDt = 0.0035;

template <class T>
double d(const T& v) { return microkf::to_double(v); }

template <class T>
tilt::TiltState<T> state(double theta_stored, double bias_stored) {
  tilt::TiltState<T> x;
  x(0) = T(theta_stored);
  x(1) = T(bias_stored);
  return x;
}
} // namespace

TEST_CASE("gravity Jacobian equals central finite differences (double)") {
  const tilt::Units u = tilt::TiltUnits<double>::make(kDt, kG);
  tilt::GravityMeasurement<double> h(kG, u);
  for (double center : {0.0, 1.0, -2.5}) {
    h.center = center;
    for (double theta = -3.1; theta < 3.2; theta += 0.37) {
      const auto x = state<double>(theta, 0.01);
      const Eigen::Matrix2d J = h.jacobian(x);
      const double eps = 1e-6;
      const Eigen::Vector2d dh = (h.h(state<double>(theta + eps, 0.01)) - h.h(state<double>(theta - eps, 0.01))) / (2 * eps);
      // Central differences are exact to O(eps^2 g) = 1e-11; rounding adds ~1e-16 g / eps.
      CHECK(J(0, 0) == Approx(dh(0)).margin(1e-8));
      CHECK(J(1, 0) == Approx(dh(1)).margin(1e-8));
      // h does not depend on the bias.
      const Eigen::Vector2d db = (h.h(state<double>(theta, 0.01 + eps)) - h.h(state<double>(theta, 0.01 - eps))) / (2 * eps);
      CHECK(J(0, 1) == 0.0);
      CHECK(J(1, 1) == 0.0);
      CHECK(db.norm() == 0.0);
    }
  }
}

TEST_CASE("process model: f(x, u) = F x + B u and its Jacobian is F (double)") {
  const tilt::Units u = tilt::TiltUnits<double>::make(kDt, kG);
  tilt::TiltProcess<double> p;
  p.set_dt(2 * kDt, u);
  const auto x = state<double>(0.3, 0.004);
  Eigen::Matrix<double, 1, 1> in;
  in(0) = 1.5 * kDt; // 1.5 rad/s stored as rad per nominal step
  const tilt::TiltState<double> fx = p.f(x, in, 2 * kDt);
  const tilt::TiltState<double> lin = p.F() * x + p.B() * in;
  CHECK(fx(0) == Approx(lin(0)).epsilon(1e-15));
  CHECK(fx(1) == lin(1));
  // SI meaning: theta + dt (u - b) with dt = 2 * kDt.
  CHECK(fx(0) == Approx(0.3 + 2 * kDt * (1.5 - 0.004)).epsilon(1e-14));
  CHECK(p.jacobian(x, in, 2 * kDt) == p.F());
}

TEMPLATE_TEST_CASE("gravity Jacobian of the fixed-point units matches double", "", microkf::q16_16,
                   microkf::q1_31) {
  using T = TestType;
  const tilt::Units u = tilt::TiltUnits<T>::make(kDt, kG);
  tilt::GravityMeasurement<T> h(kG, u);
  tilt::GravityMeasurement<double> hd(kG, u); // double arithmetic, same stored units
  const double res = microkf::ScalarTraits<T>::resolution();
  for (double rad = -3.0; rad < 3.1; rad += 0.5) {
    const double stored = rad / u.angle;
    h.center = T(0);
    hd.center = 0.0;
    const auto J = h.jacobian(state<T>(stored, 0.0));
    const Eigen::Matrix2d Jd = hd.jacobian(state<double>(d(T(stored)), 0.0));
    // slope * cos: the slope is rounded once (0.5 ulp), sin/cos is within 2 ulp of exact
    // (scalar/fixed_trig.hpp), the product rounds once more; the argument is rounded to the
    // stored angle, whose own error (0.5 ulp of the angle) moves cos by at most that.
    const double tol = 8 * res;
    CHECK(d(J(0, 0)) == Approx(Jd(0, 0)).margin(tol));
    CHECK(d(J(1, 0)) == Approx(Jd(1, 0)).margin(tol));
    // Every Jacobian entry stays inside the format (q1_31: |slope| = 0.999).
    CHECK(std::fabs(Jd(0, 0)) < 1.0);
  }
}

TEST_CASE("q1_31 angles: wrap to half a turn and sin/cos past the wrap are exact integer ops") {
  using T = microkf::q1_31;
  const tilt::Units u = tilt::TiltUnits<T>::make(kDt, kG);
  CHECK(u.angle == Approx(2 * kPi));
  // 0.75 turn wraps to -0.25 turn exactly.
  CHECK(tilt::TiltUnits<T>::wrap(T(0.75), u) == T(-0.25));
  CHECK(tilt::TiltUnits<T>::wrap(T(-0.625), u) == T(0.375));
  CHECK(tilt::TiltUnits<T>::wrap(T(0.5), u) == T(0.5)); // (-1/2, 1/2]
  // sin/cos of 0.6 turn (beyond the wrap, as an unwrapped sigma point may be) equal those of
  // -0.4 turn, and the double values within the trig bound.
  T s1, c1, s2, c2;
  tilt::TiltUnits<T>::sin_cos(T(0.6), u, s1, c1);
  tilt::TiltUnits<T>::sin_cos(T(-0.4), u, s2, c2);
  CHECK(s1 == s2);
  CHECK(c1 == c2);
  CHECK(d(s1) == Approx(std::sin(0.6 * 2 * kPi)).margin(4e-9));
  CHECK(d(c1) == Approx(std::cos(0.6 * 2 * kPi)).margin(4e-9));
  // 1 is not a q1_31 value: the model's unit entries are 1 - 2^-31 without raising the flag.
  microkf::clear_overflow_flag();
  tilt::TiltProcess<T> p;
  p.set_dt(kDt, u);
  CHECK_FALSE(microkf::overflow_flag());
  CHECK(d(p.F()(0, 0)) == Approx(1.0).margin(1e-9));
}

TEST_CASE("the rotated frame: Rot(-center) g [sin t, cos t] = g [sin(t - c), cos(t - c)]") {
  const tilt::Units u = tilt::TiltUnits<double>::make(kDt, kG);
  tilt::GravityMeasurement<double> h(kG, u);
  for (double c : {-3.0, -0.4, 0.0, 1.2, 3.1}) {
    for (double t : {-2.9, -1.0, 0.2, 2.0}) {
      h.center = c;
      Eigen::Vector2d z(kG * std::sin(t), kG * std::cos(t));
      const Eigen::Vector2d zr = h.rotate_measurement(z);
      const Eigen::Vector2d hx = h.h(state<double>(t, 0.0));
      CHECK(zr(0) == Approx(hx(0)).margin(1e-12));
      CHECK(zr(1) == Approx(hx(1)).margin(1e-12));
    }
  }
}

TEST_CASE("q1_31 spread pull-back: h' equals h at the centre and follows the linearisation") {
  using T = microkf::q1_31;
  const tilt::Units u = tilt::TiltUnits<T>::make(kDt, kG);
  REQUIRE(u.spread_shift == 4);
  tilt::GravityMeasurement<T> h(kG, u);
  h.center = T(0.1);
  const auto at = h.h(state<T>(0.1, 0.0));
  CHECK(d(at(0)) == Approx(0.0).margin(1e-9));
  CHECK(d(at(1)) == Approx(d(h.g)).margin(1e-9));
  // A sigma point 0.05 turn from the centre stands for a physical 0.05 / 16 turn: h' - h(x_c)
  // is 16 times the physical deviation g sin(2 pi 0.05 / 16), not g sin(2 pi 0.05).
  const auto off = h.h(state<T>(0.15, 0.0));
  const double physical = d(h.g) * std::sin(2 * kPi * 0.05 / 16.0);
  CHECK(d(off(0)) == Approx(16 * physical).margin(16 * 8 * microkf::ScalarTraits<T>::resolution()));
}

TEST_CASE("q16_16 and q1_31 units hold the model's quantities at the stated sizes") {
  // Units are powers of two (q16_16) or turns (q1_31): checks of the table in tilt_units.hpp.
  const tilt::Units a = tilt::TiltUnits<microkf::q16_16>::make(kDt, kG);
  CHECK(kPi / a.angle < 32768.0);                         // +-pi fits
  CHECK(a.cov_scale * std::pow(5.0 * kPi / 180 / a.angle, 2) * 2 < 32768.0); // R cap + P cap fit
  const tilt::Units b = tilt::TiltUnits<microkf::q1_31>::make(kDt, kG);
  // Sigma points at the 5 deg variance ceiling stay inside [-1, 1) from any wrapped angle.
  const double p_cap = b.cov_scale * std::pow(5.0 / 360.0, 2);
  CHECK(0.5 + std::sqrt(3 * p_cap) < 1.0);
  // The gravity slope is 0.999 for the gravity the units were made for.
  CHECK(kG * b.angle / b.accel == Approx(0.999));
}
