// Counted<T>: bit-identical to T, and counts exactly what was done.
//
// The expression mix is one step of the paper's 2-state tilt filter (angle, gyro bias; one
// angle measurement) written out by hand, so every operation is visible and the expected
// counts are derived line by line in the comments (one count per written operator or call).
#include <microkf_test/catch.hpp>

#include "microkf/scalar/counted.hpp"
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/math.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>

using microkf::Counted;
using microkf::CountingScope;
using microkf::OperationCounts;

namespace {

template <class T>
struct TiltState {
  T angle, bias;      // x
  T p00, p01, p11;    // symmetric P
  T nis, sigma, predicted_sin, predicted_cos;
  bool accepted;
};

/// One predict + update of the 2-state filter, on any scalar. Counts per line in comments:
/// (adds, muls, divs, sqrts, comparisons, negations, sins, coss, atan2s).
template <class T>
TiltState<T> tilt_step(TiltState<T> s, T rate, T dt, T q_angle, T q_bias, T r, T ay, T az, T gate) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  // Predict: x = F x + B u with F = [1 -dt; 0 1], B = [dt; 0].
  s.angle = s.angle + dt * (rate - s.bias);             // 2 adds, 1 mul
  // P = F P F^T + Q, expanded: p01' = p01 - dt p11, p00' = p00 - dt (p01 + p01') + q_angle.
  const T dt_p11 = dt * s.p11;                          // 1 mul
  const T p01 = s.p01 - dt_p11;                         // 1 add
  s.p00 = s.p00 - dt * (s.p01 + p01) + q_angle;         // 3 adds, 1 mul
  s.p01 = p01;
  s.p11 = s.p11 + q_bias;                               // 1 add
  // Measurement: the accelerometer angle, z = atan2(ay, az).
  const T z = atan2(ay, az);                            // 1 atan2
  // Update with H = [1 0]: y = z - angle, S = p00 + r, K = P H^T / S.
  const T y = z - s.angle;                              // 1 add
  const T S = s.p00 + r;                                // 1 add
  s.nis = y * y / S;                                    // 1 mul, 1 div
  s.accepted = s.nis < gate;                            // 1 comparison
  if (!s.accepted) return s;
  const T k0 = s.p00 / S;                               // 1 div
  const T k1 = s.p01 / S;                               // 1 div
  s.angle = s.angle + k0 * y;                           // 1 add, 1 mul
  s.bias = s.bias + k1 * y;                             // 1 add, 1 mul
  // P = (I - K H) P: p11 uses the old p01.
  s.p11 = s.p11 - k1 * s.p01;                           // 1 add, 1 mul
  s.p01 = s.p01 - k0 * s.p01;                           // 1 add, 1 mul
  s.p00 = s.p00 - k0 * s.p00;                           // 1 add, 1 mul
  s.sigma = sqrt(s.p00);                                // 1 sqrt
  // The predicted gravity direction of the new angle (the EKF's h(x) = g [sin, cos]),
  // and a sign flip as a rotation by -angle would need.
  s.predicted_sin = -sin(s.angle);                      // 1 sin, 1 negation
  s.predicted_cos = cos(s.angle);                       // 1 cos
  return s;
}

/// Expected counts of one accepted tilt_step, summed from the comments above.
OperationCounts tilt_step_counts() {
  OperationCounts c;
  c.adds = 2 + 1 + 3 + 1 + 1 + 1 + 1 + 1 + 1 + 1 + 1;  // 14
  c.muls = 1 + 1 + 1 + 1 + 1 + 1 + 1 + 1 + 1;          // 9
  c.divs = 1 + 1 + 1;                                  // 3
  c.sqrts = 1;
  c.comparisons = 1;
  c.negations = 1;
  c.sins = 1;
  c.coss = 1;
  c.atan2s = 1;
  return c;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

template <class T>
TiltState<T> initial_state(double p00) {
  return {T(0.1), T(0.01), T(p00), T(0.002), T(0.003), T(0), T(0), T(0), T(0), false};
}

} // namespace

static_assert(sizeof(Counted<double>) == sizeof(double), "no per-value storage");
static_assert(sizeof(Counted<microkf::q16_16>) == sizeof(microkf::q16_16), "no per-value storage");
static_assert(std::is_trivially_copyable_v<Counted<double>>);
static_assert(microkf::ScalarTraits<Counted<double>>::is_counted);
static_assert(microkf::ScalarTraits<Counted<double>>::is_floating_point);
static_assert(!microkf::ScalarTraits<Counted<double>>::is_fixed_point);
static_assert(microkf::ScalarTraits<Counted<microkf::q16_16>>::is_fixed_point);
static_assert(!microkf::ScalarTraits<Counted<microkf::q16_16>>::is_floating_point);
static_assert(std::is_same_v<microkf::ScalarTraits<Counted<float>>::underlying, float>);
static_assert(microkf::ScalarTraits<Counted<microkf::q1_31>>::resolution() ==
              microkf::ScalarTraits<microkf::q1_31>::resolution());
static_assert(!microkf::ScalarTraits<double>::is_counted);

TEST_CASE("Counted<double> equals double bit for bit on a filter step, with hand-derived counts",
          "[counted]") {
  using C = Counted<double>;
  auto plain = initial_state<double>(0.5);
  auto counted = initial_state<C>(0.5);
  OperationCounts total;
  for (int k = 0; k < 50; ++k) {
    const double rate = 0.3 * std::sin(0.1 * k), ay = std::sin(0.05 * k), az = std::cos(0.05 * k);
    plain = tilt_step<double>(plain, rate, 0.02, 1e-4, 1e-6, 0.03, ay, az, 1e9);
    CountingScope scope;
    counted = tilt_step<C>(counted, C(rate), C(0.02), C(1e-4), C(1e-6), C(0.03), C(ay), C(az), C(1e9));
    CHECK(scope.counts() == tilt_step_counts());
    total += scope.counts();
    // Bit identity of every output, not just equality (NaN or -0.0 would slip through ==).
    CHECK(same_bits(plain.angle, counted.angle.value()));
    CHECK(same_bits(plain.bias, counted.bias.value()));
    CHECK(same_bits(plain.p00, counted.p00.value()));
    CHECK(same_bits(plain.p01, counted.p01.value()));
    CHECK(same_bits(plain.p11, counted.p11.value()));
    CHECK(same_bits(plain.nis, counted.nis.value()));
    CHECK(same_bits(plain.sigma, counted.sigma.value()));
    CHECK(same_bits(plain.predicted_sin, counted.predicted_sin.value()));
    CHECK(same_bits(plain.predicted_cos, counted.predicted_cos.value()));
  }
  CHECK(total.muls == 50 * 9);
  CHECK(total.adds == 50 * 14);
  CHECK(total.transcendentals() == 50 * 3);
  // A rejected step stops after the gate: the predict and the innovation only.
  CountingScope scope;
  const auto rejected = tilt_step<C>(counted, C(0.0), C(0.02), C(1e-4), C(1e-6), C(0.03), C(0.0),
                                     C(-1.0), C(1e-12));
  CHECK(!rejected.accepted);
  CHECK(scope.counts().adds == 2 + 1 + 3 + 1 + 1 + 1);
  CHECK(scope.counts().muls == 1 + 1 + 1 + 1);
  CHECK(scope.counts().divs == 1);
  CHECK(scope.counts().comparisons == 1);
  CHECK(scope.counts().atan2s == 1);
  CHECK(scope.counts().sqrts == 0);
}

TEST_CASE("Counted<Fixed> equals Fixed bit for bit and propagates saturation exactly", "[counted]") {
  using F = microkf::q16_16;
  using C = Counted<F>;
  for (double p00 : {0.5, 20000.0}) {  // the second one saturates S = p00 + r and more
    auto plain = initial_state<F>(p00);
    auto counted = initial_state<C>(p00);
    int saturated_steps = 0;
    for (int k = 0; k < 20; ++k) {
      const double rate = 0.3 * std::sin(0.1 * k), ay = std::sin(0.05 * k), az = std::cos(0.05 * k);
      const double r = p00 > 1 ? 20000.0 : 0.03;
      microkf::clear_overflow_flag();
      plain = tilt_step<F>(plain, F(rate), F(0.02), F(1e-4), F(1e-6), F(r), F(ay), F(az), F(30000));
      const bool plain_flag = microkf::overflow_flag();
      microkf::clear_overflow_flag();
      CountingScope scope;
      counted = tilt_step<C>(counted, C(rate), C(0.02), C(1e-4), C(1e-6), C(r), C(ay), C(az), C(30000));
      const bool counted_flag = microkf::overflow_flag();
      CHECK(plain_flag == counted_flag);
      saturated_steps += plain_flag ? 1 : 0;
      CHECK(plain.angle == counted.angle.value());
      CHECK(plain.p00 == counted.p00.value());
      CHECK(plain.p01 == counted.p01.value());
      CHECK(plain.p11 == counted.p11.value());
      CHECK(plain.sigma == counted.sigma.value());
      CHECK(plain.predicted_cos == counted.predicted_cos.value());
      if (counted.accepted) CHECK(scope.counts() == tilt_step_counts());
    }
    // The test does exercise saturation, and only in the scenario built for it.
    if (p00 > 1) {
      CHECK(saturated_steps > 0);
    } else {
      CHECK(saturated_steps == 0);
    }
  }
}

TEST_CASE("Counted counts each operation class into its own counter", "[counted]") {
  using C = Counted<double>;
  C a(3.0), b(-2.0), r;
  CountingScope scope;
  auto delta = [&](auto f) {
    const OperationCounts before = scope.counts();
    f();
    OperationCounts d = scope.counts();
    d.adds -= before.adds;
    d.muls -= before.muls;
    d.divs -= before.divs;
    d.sqrts -= before.sqrts;
    d.comparisons -= before.comparisons;
    d.negations -= before.negations;
    d.sins -= before.sins;
    d.coss -= before.coss;
    d.atan2s -= before.atan2s;
    d.exps -= before.exps;
    d.logs -= before.logs;
    return d;
  };
  auto only = [](std::uint64_t OperationCounts::*field) {
    OperationCounts c;
    c.*field = 1;
    return c;
  };
  CHECK(delta([&] { r = a + b; }) == only(&OperationCounts::adds));
  CHECK(delta([&] { r = a - b; }) == only(&OperationCounts::adds));
  CHECK(delta([&] { r += a; }) == only(&OperationCounts::adds));
  CHECK(delta([&] { r -= a; }) == only(&OperationCounts::adds));
  CHECK(delta([&] { r = a * b; }) == only(&OperationCounts::muls));
  CHECK(delta([&] { r *= a; }) == only(&OperationCounts::muls));
  CHECK(delta([&] { r = a / b; }) == only(&OperationCounts::divs));
  CHECK(delta([&] { r /= a; }) == only(&OperationCounts::divs));
  CHECK(delta([&] { r = reciprocal(a); }) == only(&OperationCounts::divs));
  CHECK(delta([&] { r = sqrt(a); }) == only(&OperationCounts::sqrts));
  CHECK(delta([&] { r = -a; }) == only(&OperationCounts::negations));
  CHECK(delta([&] { r = abs(b); }) == only(&OperationCounts::negations));
  CHECK(delta([&] { r = sin(a); }) == only(&OperationCounts::sins));
  CHECK(delta([&] { r = cos(a); }) == only(&OperationCounts::coss));
  CHECK(delta([&] { r = atan2(a, b); }) == only(&OperationCounts::atan2s));
  CHECK(delta([&] { r = exp(a); }) == only(&OperationCounts::exps));
  CHECK(delta([&] { r = log(a); }) == only(&OperationCounts::logs));
  bool t = false;
  CHECK(delta([&] { t = a < b; }) == only(&OperationCounts::comparisons));
  CHECK(delta([&] { t = a <= b; }) == only(&OperationCounts::comparisons));
  CHECK(delta([&] { t = a > b; }) == only(&OperationCounts::comparisons));
  CHECK(delta([&] { t = a >= b; }) == only(&OperationCounts::comparisons));
  CHECK(delta([&] { t = a == b; }) == only(&OperationCounts::comparisons));
  CHECK(delta([&] { t = a != b; }) == only(&OperationCounts::comparisons));
  // Free: construction, copies, conversion, classification, unary plus.
  CHECK(delta([&] {
          r = C(1.5);
          C copy = r;
          r = +copy;
          t = isfinite(r) && !isnan(r) && !isinf(r) && microkf::ScalarTraits<C>::is_finite(r);
          (void)static_cast<double>(r);
        }) == OperationCounts{});
  CHECK(t);
  CHECK(r.value() == 1.5);
  CHECK(sqrt(C(2.0)).value() == std::sqrt(2.0));
  CHECK(reciprocal(C(4.0)).value() == 0.25);
  CHECK(reciprocal(Counted<microkf::q16_16>(microkf::q16_16(4))).value() == microkf::q16_16(0.25));
}

TEST_CASE("CountingScope counts only while alive and nests", "[counted]") {
  using C = Counted<float>;
  C a(1.0f), b(2.0f);
  (void)(a + b);  // no scope: not counted anywhere (and must not crash)
  CountingScope outer;
  (void)(a + b);
  {
    CountingScope inner;
    (void)(a * b);
    (void)(a * b);
    CHECK(inner.counts().muls == 2);
    CHECK(inner.counts().adds == 0);
    CHECK(outer.counts().muls == 0);  // the inner scope has the counts while it lives
  }
  CHECK(outer.counts().muls == 2);  // ... and hands them to the outer one when it ends
  CHECK(outer.counts().adds == 1);
  outer.reset();
  CHECK(outer.counts() == OperationCounts{});
  (void)(a / b);
  CHECK(outer.counts().divs == 1);
}
