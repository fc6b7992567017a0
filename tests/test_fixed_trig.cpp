// sin, cos, atan2 of q16_16 (radians) and q1_31 (angles scaled by pi) over the whole domain,
// against <cmath> in double (its error, ~1e-16, is far below either format's resolution).
//
// Bounds (documented in docs/fixed_point.md): the integer kernels are accurate to a few 2^-32,
// so the result is the exactly rounded value plus that: q16_16 within 0.51 ulp (7.8e-6; the
// issue's limit is 1e-4 rad), q1_31 within 2 ulp (2 * 2^-31 = 9.3e-10; for atan2 that is
// 2 * 2^-31 * pi = 2.9e-9 rad). The overflow flag is never raised.
#include <microkf_test/catch.hpp>

#include "fixed_test_operands.hpp"
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/fixed_trig.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

using microkf_test::boundary_raws;
using microkf_test::SplitMix64;

namespace {

constexpr int random_operands = 1000000;
constexpr double pi = 3.14159265358979323846;

template <class T>
constexpr bool pi_scaled = microkf::ScalarTraits<T>::angles_pi_scaled;

template <class T>
double bound_ulp() {
  return pi_scaled<T> ? 2.0 : 0.51;
}

template <class T>
double angle_rad(T x) {
  return pi_scaled<T> ? static_cast<double>(x) * pi : static_cast<double>(x);
}

struct MaxError {
  double ulp = 0;
  double at = 0;
  long flags = 0;
  long count = 0;
  void add(double e_ulp, double where) {
    ++count;
    if (std::fabs(e_ulp) > ulp) {
      ulp = std::fabs(e_ulp);
      at = where;
    }
  }
};

template <class T>
const char* name() {
  return T::frac_bits == 16 ? "q16_16" : "q1_31";
}

} // namespace

TEMPLATE_TEST_CASE("Fixed sin and cos stay within the documented bound over the whole domain",
                   "[fixed][trig]", microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  const double ulp = T::resolution();
  MaxError es, ec;
  auto check = [&](std::int32_t raw) {
    const T x = T::from_raw(raw);
    microkf::clear_overflow_flag();
    const T s = sin(x), c = cos(x);
    if (microkf::overflow_flag()) ++es.flags;
    const double a = angle_rad(x);
    es.add((static_cast<double>(s) - std::sin(a)) / ulp, static_cast<double>(x));
    ec.add((static_cast<double>(c) - std::cos(a)) / ulp, static_cast<double>(x));
  };
  SplitMix64 rng(11);
  for (int i = 0; i < random_operands; ++i) check(static_cast<std::int32_t>(rng.word()));
  for (std::int32_t raw : boundary_raws(T::frac_bits)) check(raw);
  // A dense sweep over four turns around zero (q16_16: every 16th word of [-4 pi, 4 pi];
  // q1_31: every 4096th word of [-1, 1)): octant boundaries and the small-angle region.
  const std::int64_t span = pi_scaled<T> ? (std::int64_t{1} << 31) : static_cast<std::int64_t>(4 * pi * 65536);
  const std::int64_t stride = pi_scaled<T> ? 4096 : 16;
  for (std::int64_t r = -span; r < span; r += stride) check(static_cast<std::int32_t>(r));
  // Exact octant points of the binary angle (multiples of pi/4 in q1_31).
  for (int k = -8; k < 8; ++k)
    if (pi_scaled<T>) check(static_cast<std::int32_t>(k * (std::int64_t{1} << 28)));
  WARN(name<T>() << " sin: max error " << es.ulp << " ulp (" << es.ulp * ulp << ") at x = " << es.at
                 << "; cos: " << ec.ulp << " ulp (" << ec.ulp * ulp << ") at x = " << ec.at << "; "
                 << es.count << " angles");
  CHECK(es.ulp <= bound_ulp<T>());
  CHECK(ec.ulp <= bound_ulp<T>());
  CHECK(es.flags == 0);
  CHECK(es.count >= random_operands);
  CHECK(ec.count == es.count);
  if (!pi_scaled<T>) {
    CHECK(es.ulp * ulp <= 1e-4);
    CHECK(ec.ulp * ulp <= 1e-4);
  }
}

TEMPLATE_TEST_CASE("Fixed atan2 stays within the documented bound over the whole domain",
                   "[fixed][trig]", microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  const double ulp = T::resolution();
  MaxError e, e_inside;  // e_inside: without the results that only +pi clamping explains
  auto check = [&](std::int32_t y, std::int32_t x) {
    const T fy = T::from_raw(y), fx = T::from_raw(x);
    microkf::clear_overflow_flag();
    const T r = atan2(fy, fx);
    if (microkf::overflow_flag()) ++e.flags;
    double ref = std::atan2(static_cast<double>(fy), static_cast<double>(fx));
    if (pi_scaled<T>) ref /= pi;
    const double err = (static_cast<double>(r) - ref) / ulp;
    e.add(err, ref);
    if (!(pi_scaled<T> && r == T::max() && ref > 1 - 2 * ulp)) e_inside.add(err, ref);
  };
  SplitMix64 rng(12);
  for (int i = 0; i < random_operands; ++i) {
    const std::int32_t y = rng.raw();
    check(y, rng.raw());
  }
  const std::vector<std::int32_t> edges = boundary_raws(T::frac_bits);
  for (std::int32_t y : edges)
    for (std::int32_t x : edges) check(y, x);
  // Around the unit circle at every 2^-16 turn.
  for (int k = 0; k < 65536; ++k) {
    const double a = 2 * pi * k / 65536.0;
    const double radius = pi_scaled<T> ? 0.75 : 1000.0;
    check(T(radius * std::sin(a)).raw(), T(radius * std::cos(a)).raw());
  }
  WARN(name<T>() << " atan2: max error " << e.ulp << " ulp (" << e.ulp * ulp << (pi_scaled<T> ? " * pi rad" : " rad")
                 << ") at " << e.at << "; without the +pi clamp " << e_inside.ulp << " ulp; "
                 << e.count << " pairs");
  CHECK(e.ulp <= bound_ulp<T>());
  CHECK(e.flags == 0);
  CHECK(e.count >= random_operands);
  if (!pi_scaled<T>) CHECK(e.ulp * ulp <= 1e-4);
  // Conventions: atan2(0, 0) = 0; the axes.
  CHECK(atan2(T(0), T(0)).raw() == 0);
  CHECK(atan2(T(0), T(0.5)).raw() == 0);
  if (pi_scaled<T>) {
    CHECK(atan2(T(0.5), T(0)) == T(0.5));
    CHECK(atan2(T(-0.5), T(0)) == T(-0.5));
    CHECK(atan2(T(0), T(-0.5)) == T::max());  // +pi, returned as 1 - 2^-31
  }
}

TEST_CASE("Fixed trig identities hold at exact angles", "[fixed][trig]") {
  using microkf::q1_31;
  using microkf::q16_16;
  CHECK(sin(q16_16(0)).raw() == 0);
  CHECK(cos(q16_16(0)) == q16_16(1));
  CHECK(sin(q1_31(0)).raw() == 0);
  CHECK(cos(q1_31(0)) == q1_31::max());   // 1 is not in q1_31
  CHECK(sin(q1_31(0.5)) == q1_31::max()); // sin(pi/2)
  CHECK(cos(q1_31(-1)) == q1_31::lowest()); // cos(-pi) = -1 exactly
  CHECK(sin(q1_31(-0.5)) == q1_31::lowest());
  // Odd and even symmetry hold exactly in the pi-scaled format (negation is exact there),
  // except where sin rounds to +1, which is returned as max() while -1 is exact.
  SplitMix64 rng(13);
  long asymmetric = 0;
  for (int i = 0; i < 10000; ++i) {
    const q1_31 x = q1_31::from_raw(static_cast<std::int32_t>(rng.word() | 1u));
    if ((sin(x) != q1_31::max() && sin(-x) != -sin(x)) || cos(-x) != cos(x)) ++asymmetric;
  }
  CHECK(asymmetric == 0);
  constexpr q16_16 c = cos(q16_16(0.5));  // constexpr evaluation
  static_assert(c.raw() > 57500 && c.raw() < 57520);
}
