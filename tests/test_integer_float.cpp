// IntegerFloat (include/microkf/scalar/integer_float.hpp): arithmetic, conversions, trig and
// Eigen matrices against references in long double (double where long double is not wider).
//
// Bounds, and why:
//   + - * / sqrt: the header rounds the exact result once to 31 significant bits (|mantissa| in
//   [2^30, 2^31)), to nearest. Half a unit in the last place over a mantissa of at least 2^30 is
//   a relative error of at most 2^-31 of the exact value; the test allows 2^-31 (1 + 2^-16), the
//   slack covering the reference's own rounding (2^-64 in x86 long double, 2^-53 in double).
//   Products of two 31-bit mantissas (62 bits) and sums aligned within 32 bits (63 bits) are
//   exact in long double, so there the check is exactly "at most half an ulp".
//   sin, cos: absolute error <= 2^-28 for |x| < 2^126 (binary angle within 7.3e-10 rad, kernel
//   and final rounding a few 2^-32); sin relative <= 2^-30 for |x| < 2^-10.
//   atan2: absolute error <= 2^-28 rad.
// The references: std::sin/cos/atan2 in double on arguments that are exact doubles (31-bit
// mantissas), accurate to about 1e-16 including glibc's reduction of huge arguments.
// The measured maxima are printed in the assertion messages (`test_integer_float -s`).
#include <microkf_test/catch.hpp>

#include "fixed_test_operands.hpp"
#include "microkf/scalar/counted.hpp"
#include "microkf/scalar/eigen.hpp"
#include "microkf/scalar/integer_float.hpp"
#include "microkf/scalar/overflow_flag.hpp"

#include <Eigen/Core>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

using microkf::IntegerFloat;
using microkf_test::SplitMix64;

namespace {

/// The reference type: x86's 64-bit long double holds every product and near-aligned sum exactly.
using Ref = std::conditional_t<(std::numeric_limits<long double>::digits >= 64), long double, double>;

constexpr int operands = 4000;
constexpr double pi = 3.14159265358979323846;
const double two_m31 = std::ldexp(1.0, -31);
const double two_m30 = std::ldexp(1.0, -30);
const double two_m28 = std::ldexp(1.0, -28);
/// 2^-31 of the exact value, plus the reference's own rounding.
const double rel_bound = two_m31 * (1.0 + std::ldexp(1.0, -16));

Ref exact(IntegerFloat x) { return std::ldexp(static_cast<Ref>(x.mantissa()), x.exponent()); }

/// The representation invariant: the one zero, or a normalised mantissa in the exponent range.
bool normalised(IntegerFloat x) {
  if (x.mantissa() == 0) return x.exponent() == 0;
  const std::uint32_t m = microkf::detail::magnitude32(x.mantissa());
  return m >= (1u << 30) && m < (1u << 31) && x.exponent() >= IntegerFloat::min_exponent &&
         x.exponent() <= IntegerFloat::max_exponent;
}

/// A random nonzero value with log2_floor in [lo, hi] (full 31-bit mantissas, half of the draws)
/// or a little below it (short words: few significant bits, so sums and differences are often
/// exact), random sign.
IntegerFloat random_value(SplitMix64& rng, int lo, int hi) {
  const std::uint64_t r = rng.next();
  std::uint32_t magnitude = static_cast<std::uint32_t>(r) | 0x40000000u;
  magnitude &= 0x7FFFFFFFu;
  if ((r >> 63) & 1u) magnitude >>= static_cast<unsigned>((r >> 32) % 31u);
  const int log2_floor = lo + static_cast<int>((r >> 40) % static_cast<std::uint64_t>(hi - lo + 1));
  const auto w = static_cast<std::int32_t>(magnitude);
  return IntegerFloat::from_word(((r >> 62) & 1u) ? -w : w, log2_floor - 30);
}

/// |r - x| / |x| for the exact x (0 when both are 0; 1 when only one is).
double relative_error(IntegerFloat r, Ref x) {
  if (x == 0) return r.is_zero() ? 0.0 : 1.0;
  return static_cast<double>(std::fabs((exact(r) - x) / x));
}

struct Worst {
  double error = 0;
  double at_a = 0, at_b = 0;
  long bad = 0;  // broken invariants or wrong exact results
  void add(double e, double a, double b = 0) {
    if (e > error) {
      error = e;
      at_a = a;
      at_b = b;
    }
  }
};

} // namespace

TEST_CASE("IntegerFloat: construction, zero and the representation", "[integer_float]") {
  static_assert(IntegerFloat(3) + IntegerFloat(4) == IntegerFloat(7));
  static_assert(IntegerFloat(1) / IntegerFloat(4) == IntegerFloat::from_word(1, -2));
  static_assert(IntegerFloat::from_double(-0.375) == IntegerFloat::from_word(-3, -3));
  static_assert(IntegerFloat(-5) * IntegerFloat(7) == IntegerFloat(-35));
  static_assert(sqrt(IntegerFloat(49)) == IntegerFloat(7));
  static_assert(IntegerFloat(2) > IntegerFloat(-3) && IntegerFloat(-3) < IntegerFloat(0));

  const IntegerFloat zero;
  CHECK(zero.is_zero());
  CHECK(zero.mantissa() == 0);
  CHECK(zero.exponent() == 0);
  CHECK(IntegerFloat(0) == zero);
  CHECK(-zero == zero);
  CHECK(IntegerFloat::from_word(0, 77) == zero);
  CHECK(IntegerFloat::from_double(-0.0) == zero);

  // Every 32-bit integer is exact; wider ones are rounded half away from zero.
  CHECK(exact(IntegerFloat(INT32_MIN)) == -2147483648.0L);
  CHECK(exact(IntegerFloat(INT32_MAX)) == 2147483647.0L);
  CHECK(exact(IntegerFloat(123456789)) == 123456789.0L);
  CHECK(exact(IntegerFloat(std::uint32_t{0xFFFFFFFFu})) == 4294967296.0L);  // 32 bits: rounded
  CHECK(exact(IntegerFloat(INT64_MAX)) == std::ldexp(Ref{1}, 63));
  CHECK(exact(IntegerFloat(INT64_MIN)) == -std::ldexp(Ref{1}, 63));
  CHECK(exact(IntegerFloat(std::uint64_t{UINT64_MAX})) == std::ldexp(Ref{1}, 64));
  CHECK(exact(IntegerFloat((std::int64_t{1} << 40) + (std::int64_t{1} << 9))) ==
        std::ldexp(Ref{1}, 40) + std::ldexp(Ref{1}, 10));  // exactly half an ulp: away from zero
  CHECK(normalised(IntegerFloat(1)));
  CHECK(IntegerFloat(1).mantissa() == (1 << 30));
  CHECK(IntegerFloat(1).exponent() == -30);
  CHECK(IntegerFloat(1).log2_floor() == 0);
  CHECK(IntegerFloat(-7).log2_floor() == 2);
  CHECK(IntegerFloat::from_word(INT32_MIN, 5) == IntegerFloat::from_word(-(1 << 30), 6));

  // from_double: the same words as Normalised::from_double (the scaled filter's constants).
  SplitMix64 rng(1);
  long differ = 0;
  for (int i = 0; i < operands; ++i) {
    const double v = std::ldexp(static_cast<double>(rng.next() >> 11) * (rng.next() & 1 ? 1 : -1),
                                static_cast<int>(rng.next() % 2000) - 1060);
    const microkf::detail::Normalised n = microkf::detail::Normalised::from_double(v);
    const IntegerFloat x = IntegerFloat::from_double(v);
    if (x.mantissa() != n.mantissa || x.exponent() != n.exponent || !normalised(x)) ++differ;
    // to_normalised and from_normalised are exact inverses; to_double is exact.
    const microkf::detail::Normalised back = IntegerFloat::from_normalised(n).to_normalised();
    if (back.mantissa != n.mantissa || back.exponent != n.exponent) ++differ;
    if (x.to_double() != n.to_double()) ++differ;
  }
  CHECK(differ == 0);
  CHECK(IntegerFloat::from_double(std::ldexp(1.0, -1074)) == IntegerFloat::from_word(1, -1074));
  // DBL_MAX = (2^53 - 1) 2^971 rounds up to 2^1024 (no infinity here: just a larger exponent).
  CHECK(IntegerFloat::from_double(std::numeric_limits<double>::max()) == IntegerFloat::from_word(1 << 30, 994));
  // A Normalised that is not normalised is normalised exactly.
  microkf::detail::Normalised loose;
  loose.mantissa = 3;
  loose.exponent = -1;
  CHECK(IntegerFloat::from_normalised(loose) == IntegerFloat::from_word(3, -1));
  CHECK(exact(IntegerFloat::from_normalised(loose)) == 1.5L);
  // from_wide: a 64-bit word, rounded once.
  CHECK(exact(IntegerFloat::from_wide((std::int64_t{1} << 50) + 1, -50)) == 1.0L);
  CHECK(exact(IntegerFloat::from_wide(-((std::int64_t{3} << 40) + (std::int64_t{1} << 10)), -40)) ==
        -(3.0L + std::ldexp(Ref{1}, -29)));  // half an ulp of 3: away from zero
}

TEST_CASE("IntegerFloat: + and - are correctly rounded, cancellation exact", "[integer_float]") {
  SplitMix64 rng(2);
  Worst add, sub;
  long exact_misses = 0;
  for (int i = 0; i < operands; ++i) {
    // Exponent differences of 0..40 (beyond 32 the smaller operand only rounds away), in both
    // orders and all four sign combinations.
    IntegerFloat a = random_value(rng, -200, 200);
    const int d = static_cast<int>(rng.next() % 41);
    IntegerFloat b = random_value(rng, a.log2_floor() - d, a.log2_floor() - d);
    if (rng.next() & 1) std::swap(a, b);
    const IntegerFloat s = a + b, t = a - b;
    if (!normalised(s) || !normalised(t)) ++add.bad;
    add.add(relative_error(s, exact(a) + exact(b)), a.to_double(), b.to_double());
    sub.add(relative_error(t, exact(a) - exact(b)), a.to_double(), b.to_double());
    // a - b == -(b - a), a + b == b + a, bit for bit.
    if (!(t == -(b - a)) || !(s == b + a)) ++sub.bad;
    // Massive cancellation: b within a few ulps of a; the difference is exact.
    const auto k = static_cast<std::int32_t>(rng.next() % 9) - 4;
    const std::int64_t near_word = static_cast<std::int64_t>(a.mantissa()) + k;
    if (near_word > INT32_MIN && near_word < INT32_MAX) {
      const IntegerFloat c = IntegerFloat::from_word(static_cast<std::int32_t>(near_word), a.exponent());
      const IntegerFloat diff = a - c;
      if (exact(diff) != exact(a) - exact(c) || !normalised(diff)) ++exact_misses;
    }
    if (!(a - a).is_zero() || !((a + (-a)).is_zero())) ++exact_misses;
  }
  INFO("add: max relative error " << add.error / two_m31 << " * 2^-31 at " << add.at_a << " + " << add.at_b);
  INFO("sub: max relative error " << sub.error / two_m31 << " * 2^-31 at " << sub.at_a << " - " << sub.at_b);
  REQUIRE(add.error <= rel_bound);
  REQUIRE(sub.error <= rel_bound);
  REQUIRE(add.bad == 0);
  REQUIRE(sub.bad == 0);
  REQUIRE(exact_misses == 0);

  // (a + b) - a == b whenever a + b is representable, whatever the exponents.
  const IntegerFloat big = IntegerFloat::from_word(1 << 30, 0);
  const IntegerFloat five = IntegerFloat(5);
  CHECK((big + five) - big == five);
  CHECK(exact(IntegerFloat::from_word((1 << 30) + 3, 40) + IntegerFloat::from_word(-3, 40)) ==
        std::ldexp(Ref{1}, 70));
  // Exponents 100 apart: the small operand rounds away, and (a + b) - a is the correctly
  // rounded 0 (not b).
  const IntegerFloat one(1), tiny = IntegerFloat::from_word(1, -100);
  CHECK(one + tiny == one);
  CHECK((one + tiny) - one == IntegerFloat());
  CHECK(one - tiny == one);
  CHECK(IntegerFloat::from_word(1 << 30, 40) - IntegerFloat(1) == IntegerFloat::from_word(1 << 30, 40));
  // Ties are rounded away from zero: 2^30 + 1/2 -> 2^30 + 1, -(2^30 + 1/2) -> -(2^30 + 1).
  CHECK(big + IntegerFloat::from_word(1, -1) == IntegerFloat((1 << 30) + 1));
  CHECK(-big - IntegerFloat::from_word(1, -1) == IntegerFloat(-((1 << 30) + 1)));
  // A difference that loses the top bit: 2^31 - 1 is exact; 2^31 - 1/2 is a tie (away: 2^31).
  CHECK(exact(IntegerFloat::from_word(1 << 30, 1) - IntegerFloat(1)) == 2147483647.0L);
  CHECK(exact(IntegerFloat::from_word(1 << 30, 1) - IntegerFloat::from_word(1, -1)) == 2147483648.0L);
  // Exponents exactly 32 apart (the widest exact alignment), larger mantissa at 2^30, so the
  // result's ulp halves: 2^32 - 1 is a tie (away: 2^32), 2^32 - (2 - 2^-30) rounds to 2^32 - 2.
  CHECK(IntegerFloat::from_word(1 << 30, 2) - IntegerFloat(1) == IntegerFloat::from_word(1 << 30, 2));
  CHECK(exact(IntegerFloat::from_word(1 << 30, 2) - IntegerFloat::from_word(INT32_MAX, -30)) ==
        std::ldexp(Ref{1}, 32) - 2);
  // 62 apart: b is far below half an ulp, the result is a.
  CHECK(IntegerFloat::from_word(1 << 30, 32) - IntegerFloat(1) == IntegerFloat::from_word(1 << 30, 32));
  CHECK(exact(IntegerFloat::from_word(1 << 30, 1) - IntegerFloat::from_word(INT32_MAX, -31)) ==
        std::ldexp(Ref{1}, 31) - 1);  // 2^31 - (1 - 2^-31): the nearest 31-bit value is 2^31 - 1
  // Signs and zero.
  CHECK(IntegerFloat(3) - IntegerFloat(5) == IntegerFloat(-2));
  CHECK(IntegerFloat(-3) + IntegerFloat(3) == IntegerFloat());
  CHECK(IntegerFloat() - IntegerFloat(4) == IntegerFloat(-4));
  CHECK(abs(IntegerFloat(-4)) == IntegerFloat(4));
  CHECK(abs(IntegerFloat()) == IntegerFloat());
  IntegerFloat acc(1);
  acc += IntegerFloat(2);
  acc -= IntegerFloat(5);
  acc *= IntegerFloat(-3);
  acc /= IntegerFloat(4);
  CHECK(acc == IntegerFloat(3) / IntegerFloat(2));
}

TEST_CASE("IntegerFloat: *, / and sqrt are correctly rounded", "[integer_float]") {
  SplitMix64 rng(3);
  Worst mul, div, root;
  long symmetric_misses = 0;
  for (int i = 0; i < operands; ++i) {
    const IntegerFloat a = random_value(rng, -300, 300), b = random_value(rng, -300, 300);
    const IntegerFloat p = a * b, q = a / b, r = sqrt(abs(a));
    if (!normalised(p) || !normalised(q)) ++mul.bad;
    if (!normalised(r)) ++root.bad;
    mul.add(relative_error(p, exact(a) * exact(b)), a.to_double(), b.to_double());
    div.add(relative_error(q, exact(a) / exact(b)), a.to_double(), b.to_double());
    root.add(relative_error(r, std::sqrt(std::fabs(exact(a)))), a.to_double());
    // The rounding is odd-symmetric.
    if (!((-a) * b == -(a * b)) || !((-a) / b == -(a / b)) || !(a / (-b) == -(a / b))) ++symmetric_misses;
  }
  INFO("mul: max relative error " << mul.error / two_m31 << " * 2^-31 at " << mul.at_a << " * " << mul.at_b);
  INFO("div: max relative error " << div.error / two_m31 << " * 2^-31 at " << div.at_a << " / " << div.at_b);
  INFO("sqrt: max relative error " << root.error / two_m31 << " * 2^-31 at " << root.at_a);
  REQUIRE(mul.error <= rel_bound);
  REQUIRE(div.error <= rel_bound);
  REQUIRE(root.error <= rel_bound);
  REQUIRE(mul.bad == 0);
  REQUIRE(root.bad == 0);
  REQUIRE(symmetric_misses == 0);

  // Exact results stay exact; ties round away from zero.
  CHECK(IntegerFloat(6) / IntegerFloat(-4) == IntegerFloat::from_word(-3, -1));
  CHECK(IntegerFloat(1) / IntegerFloat(3) * IntegerFloat(3) == IntegerFloat(1));
  CHECK(sqrt(IntegerFloat::from_word(1, -60)) == IntegerFloat::from_word(1, -30));
  CHECK(sqrt(IntegerFloat::from_word(1, 61)) == IntegerFloat::from_double(std::sqrt(2.0) * 1073741824.0));
  CHECK(sqrt(IntegerFloat::from_word(9, -4)) == IntegerFloat::from_word(3, -2));
  // (2^31 - 1)^2 = 2^62 - 2^32 + 1 rounds down to 2^62 - 2^32 (its ulp is 2^31).
  CHECK(exact(IntegerFloat(INT32_MAX) * IntegerFloat(INT32_MAX)) == std::ldexp(Ref{1}, 62) - std::ldexp(Ref{1}, 32));
  CHECK(IntegerFloat() * IntegerFloat(5) == IntegerFloat());
  CHECK(IntegerFloat() / IntegerFloat(5) == IntegerFloat());
  CHECK(sqrt(IntegerFloat()) == IntegerFloat());
}

TEST_CASE("IntegerFloat: comparisons order like the exact values", "[integer_float]") {
  SplitMix64 rng(4);
  long wrong = 0;
  for (int i = 0; i < operands; ++i) {
    IntegerFloat a = random_value(rng, -40, 40), b = random_value(rng, -40, 40);
    if (i % 7 == 0) b = a;
    if (i % 11 == 0) b = -a;
    if (i % 13 == 0) a = IntegerFloat();
    const Ref x = exact(a), y = exact(b);
    if ((a < b) != (x < y) || (a <= b) != (x <= y) || (a > b) != (x > y) || (a >= b) != (x >= y) ||
        (a == b) != (x == y) || (a != b) != (x != y)) {
      ++wrong;
    }
  }
  REQUIRE(wrong == 0);
}

TEST_CASE("IntegerFloat: the range saturates with the flag and flushes to zero without it",
          "[integer_float]") {
  const IntegerFloat max = IntegerFloat::max(), lowest = IntegerFloat::lowest();
  const IntegerFloat smallest = IntegerFloat::min_positive();
  REQUIRE(max.mantissa() == INT32_MAX);
  REQUIRE(max.exponent() == IntegerFloat::max_exponent);
  REQUIRE(lowest == -max);
  REQUIRE(smallest.mantissa() == (1 << 30));
  REQUIRE(smallest.exponent() == IntegerFloat::min_exponent);

  auto saturates = [](IntegerFloat result, IntegerFloat expected) {
    const bool raised = microkf::overflow_flag();
    microkf::clear_overflow_flag();
    return raised && result == expected;
  };
  auto quiet = [](IntegerFloat result, IntegerFloat expected) {
    const bool raised = microkf::overflow_flag();
    microkf::clear_overflow_flag();
    return !raised && result == expected;
  };
  microkf::clear_overflow_flag();
  CHECK(saturates(max * IntegerFloat(2), max));
  CHECK(saturates(lowest * IntegerFloat(2), lowest));
  CHECK(saturates(max + max, max));
  CHECK(saturates(lowest - max, lowest));
  CHECK(saturates(max / smallest, max));
  CHECK(saturates(IntegerFloat::from_word(1, IntegerFloat::max_exponent + 31), max));
  CHECK(saturates(IntegerFloat::from_word(-1, INT_MAX), lowest));
  CHECK(saturates(IntegerFloat::from_word(INT32_MIN, IntegerFloat::max_exponent), lowest));  // -2^31: one binade up
  CHECK(saturates(ldexp(IntegerFloat(3), INT_MAX), max));
  // The largest exponent itself is in range; a sum that rounds up past max saturates.
  CHECK(quiet(IntegerFloat::from_word(INT32_MAX, IntegerFloat::max_exponent), max));
  CHECK(quiet(max - IntegerFloat(1), max));
  CHECK(saturates(max + IntegerFloat::from_word(1, IntegerFloat::max_exponent - 1), max));
  // Division by zero, square root of a negative number.
  CHECK(saturates(IntegerFloat(1) / IntegerFloat(), max));
  CHECK(saturates(IntegerFloat(-1) / IntegerFloat(), lowest));
  CHECK(saturates(IntegerFloat() / IntegerFloat(), IntegerFloat()));
  CHECK(saturates(sqrt(IntegerFloat(-1)), IntegerFloat()));
  CHECK(saturates(sqrt(-smallest), IntegerFloat()));
  // from_double outside the representable values.
  CHECK(saturates(IntegerFloat::from_double(std::numeric_limits<double>::infinity()), max));
  CHECK(saturates(IntegerFloat::from_double(-std::numeric_limits<double>::infinity()), lowest));
  CHECK(saturates(IntegerFloat::from_double(std::numeric_limits<double>::quiet_NaN()), IntegerFloat()));
  // Underflow: zero, no flag.
  CHECK(quiet(smallest * IntegerFloat::from_word(1, -1), IntegerFloat()));
  CHECK(quiet(smallest * smallest, IntegerFloat()));
  CHECK(quiet(smallest / max, IntegerFloat()));
  CHECK(quiet(IntegerFloat::from_word(1, IntegerFloat::min_exponent - 1), IntegerFloat()));
  CHECK(quiet(IntegerFloat::from_word(7, INT_MIN), IntegerFloat()));
  CHECK(quiet(ldexp(IntegerFloat(3), INT_MIN), IntegerFloat()));
  CHECK(quiet(smallest - smallest, IntegerFloat()));
  // Near the edges the arithmetic still rounds correctly.
  CHECK(quiet(smallest * IntegerFloat(3) / IntegerFloat(3), smallest));
  CHECK(quiet(sqrt(smallest), IntegerFloat::from_word(1 << 30, IntegerFloat::min_exponent / 2 - 15)));
  CHECK(quiet(ldexp(smallest, 1), IntegerFloat::from_word(1 << 30, IntegerFloat::min_exponent + 1)));
  CHECK(std::numeric_limits<IntegerFloat>::max() == max);
  CHECK(std::numeric_limits<IntegerFloat>::min() == smallest);
  CHECK(std::numeric_limits<IntegerFloat>::epsilon() + IntegerFloat(1) != IntegerFloat(1));
  CHECK(IntegerFloat(1) + IntegerFloat::from_word(1, -32) == IntegerFloat(1));
}

TEST_CASE("IntegerFloat: from_word and to_raw round-trip fixed-point words", "[integer_float]") {
  using microkf::detail::RawResult;
  SplitMix64 rng(5);
  const int units[] = {-40, -20, -4, 0, 1, 3, 16, 40};
  long misses = 0;
  for (int i = 0; i < operands; ++i) {
    const std::int32_t w = rng.raw();
    for (int u : units) {
      // A Q16.16 word and a Q1.31 word in unit 2^u: exact both ways, exact as doubles.
      const IntegerFloat x16 = IntegerFloat::from_word(w, u - 16);
      const IntegerFloat x31 = IntegerFloat::from_word(w, u - 31);
      const RawResult r16 = x16.to_raw<16>(u), r31 = x31.to_raw<31>(u);
      if (r16.raw != w || r16.saturated || r31.raw != w || r31.saturated) ++misses;
      if (x16.to_double() != std::ldexp(static_cast<double>(w), u - 16)) ++misses;
      if (!normalised(x16) || !normalised(x31)) ++misses;
      // Through the Normalised of the same words: the same contract, bit for bit.
      const RawResult n16 = x16.to_normalised().to_raw<16>(u + 2);
      const RawResult m16 = x16.to_raw<16>(u + 2);
      if (n16.raw != m16.raw || n16.saturated != m16.saturated) ++misses;
    }
    // Another unit: the word shifted by the library's own kernel (rounded half away when
    // coarsening, saturated when refining past the range).
    for (int k = -3; k <= 3; ++k) {
      RawResult expected = microkf::detail::shift_raw(w, -k);
      // Exactly 2^31 is Normalised::to_raw's quiet clamp, not a saturation.
      if (k < 0 && w == (std::int32_t{1} << (31 + k))) expected = {INT32_MAX, false};
      const RawResult got = IntegerFloat::from_word(w, -16).to_raw<16>(k);
      if (got.raw != expected.raw || got.saturated != expected.saturated) ++misses;
    }
  }
  REQUIRE(misses == 0);

  microkf::clear_overflow_flag();
  // Q1.31: +1 is one ulp beyond the bound, stored as the bound quietly (Normalised's rule);
  // -1 is exact; anything beyond saturates and says so (without the sticky flag).
  const RawResult one = IntegerFloat(1).to_raw<31>(0);
  CHECK(one.raw == INT32_MAX);
  CHECK_FALSE(one.saturated);
  const RawResult minus_one = IntegerFloat(-1).to_raw<31>(0);
  CHECK(minus_one.raw == INT32_MIN);
  CHECK_FALSE(minus_one.saturated);
  const RawResult above = (IntegerFloat(1) + IntegerFloat::from_word(1, -30)).to_raw<31>(0);
  CHECK(above.raw == INT32_MAX);
  CHECK(above.saturated);
  const RawResult two = IntegerFloat(-2).to_raw<31>(0);
  CHECK(two.raw == INT32_MIN);
  CHECK(two.saturated);
  const RawResult big = IntegerFloat(40000).to_raw<16>(0);
  CHECK(big.raw == INT32_MAX);
  CHECK(big.saturated);
  const RawResult big_coarse = IntegerFloat(40000).to_raw<16>(1);  // 20000 in unit 2
  CHECK(big_coarse.raw == 20000 * 65536);
  CHECK_FALSE(big_coarse.saturated);
  CHECK_FALSE(microkf::overflow_flag());
  // Units far outside the range: zero (quiet) or saturation, no overflow of the shift.
  const RawResult far_coarse = IntegerFloat(3).to_raw<16>(INT_MAX);
  CHECK(far_coarse.raw == 0);
  CHECK_FALSE(far_coarse.saturated);
  const RawResult far_fine = IntegerFloat(-3).to_raw<16>(INT_MIN);
  CHECK(far_fine.raw == INT32_MIN);
  CHECK(far_fine.saturated);
  CHECK(IntegerFloat().to_raw<16>(INT_MIN).raw == 0);
  CHECK_FALSE(IntegerFloat().to_raw<16>(INT_MIN).saturated);
  // Rounding into a word: 1/3 in Q16.16 is round(65536 / 3) = 21845.
  CHECK((IntegerFloat(1) / IntegerFloat(3)).to_raw<16>(0).raw == 21845);
  CHECK((IntegerFloat(-1) / IntegerFloat(3)).to_raw<16>(0).raw == -21845);
  CHECK(IntegerFloat::from_word(3, -17).to_raw<16>(0).raw == 2);  // 1.5 ulp: away from zero
  CHECK(IntegerFloat::from_word(-3, -17).to_raw<16>(0).raw == -2);
}

TEST_CASE("IntegerFloat: sin, cos and sin_cos within 2^-28 absolute", "[integer_float][trig]") {
  SplitMix64 rng(6);
  Worst ws, wc, ws_small_rel, ws_large, wc_large;
  long misses = 0;
  microkf::clear_overflow_flag();
  auto check = [&](IntegerFloat x, Worst& s_worst, Worst& c_worst) {
    IntegerFloat s, c;
    sin_cos(x, s, c);
    if (!(s == sin(x)) || !(c == cos(x))) ++misses;
    if (!(sin(-x) == -s) || !(cos(-x) == c)) ++misses;
    if (!normalised(s) || !normalised(c)) ++misses;
    const double a = x.to_double();
    s_worst.add(std::fabs(s.to_double() - std::sin(a)), a);
    c_worst.add(std::fabs(c.to_double() - std::cos(a)), a);
  };
  // Log-uniform over |x| in [2^-40, 2^21) rad (the stated domain is |x| <= 2^20).
  for (int i = 0; i < operands; ++i) check(random_value(rng, -40, 20), ws, wc);
  // Quadrant edges: k pi/4 and its neighbours to a few ulps, for k up to 2^14.
  for (int k = -(1 << 14); k <= (1 << 14); k += (k > -64 && k < 64) ? 1 : 61) {
    const IntegerFloat e = IntegerFloat::from_double(k * (pi / 4));
    if (e.is_zero()) continue;
    for (int j = -2; j <= 2; ++j) check(IntegerFloat::from_wide(std::int64_t{e.mantissa()} + j, e.exponent()), ws, wc);
  }
  // Beyond 2^20, to the end of the stored 1/(2 pi) (|x| < 2^126).
  for (int i = 0; i < operands / 4; ++i) check(random_value(rng, 20, 125), ws_large, wc_large);
  // Small angles use the Taylor polynomials: sin keeps its relative accuracy.
  for (int i = 0; i < operands / 4; ++i) {
    const IntegerFloat x = random_value(rng, -120, -11);
    ws_small_rel.add(relative_error(sin(x), std::sin(static_cast<double>(exact(x)))), x.to_double());
    check(x, ws, wc);
  }
  const bool raised = microkf::overflow_flag();
  INFO("sin: max abs error " << ws.error << " (2^" << std::log2(ws.error) << ") at " << ws.at_a);
  INFO("cos: max abs error " << wc.error << " (2^" << std::log2(wc.error) << ") at " << wc.at_a);
  INFO("|x| in [2^20, 2^126): sin " << ws_large.error << ", cos " << wc_large.error);
  INFO("sin, |x| < 2^-10: max relative error 2^" << std::log2(ws_small_rel.error));
  REQUIRE(ws.error <= two_m28);
  REQUIRE(wc.error <= two_m28);
  REQUIRE(ws_large.error <= two_m28);
  REQUIRE(wc_large.error <= two_m28);
  REQUIRE(ws_small_rel.error <= two_m30);
  REQUIRE(misses == 0);
  REQUIRE_FALSE(raised);

  // Exact points.
  CHECK(sin(IntegerFloat()) == IntegerFloat());
  CHECK(cos(IntegerFloat()) == IntegerFloat(1));
  CHECK(cos(IntegerFloat::from_word(1, -40)) == IntegerFloat(1));
  // Beyond the table: 0 and 1, with the flag.
  const IntegerFloat huge = IntegerFloat::from_word(1 << 30, 96);
  IntegerFloat s, c;
  microkf::clear_overflow_flag();
  sin_cos(huge, s, c);
  CHECK(s == IntegerFloat());
  CHECK(c == IntegerFloat(1));
  CHECK(microkf::overflow_flag());
  microkf::clear_overflow_flag();
  CHECK(sin(-huge) == IntegerFloat());
  CHECK(microkf::overflow_flag());
  microkf::clear_overflow_flag();
  CHECK(cos(huge) == IntegerFloat(1));
  CHECK(microkf::overflow_flag());
  microkf::clear_overflow_flag();
}

TEST_CASE("IntegerFloat: atan2 within 2^-28 rad", "[integer_float][trig]") {
  SplitMix64 rng(7);
  Worst w;
  long misses = 0;
  microkf::clear_overflow_flag();
  auto check = [&](IntegerFloat y, IntegerFloat x) {
    const IntegerFloat a = atan2(y, x);
    if (!normalised(a) || !(atan2(-y, x) == -a || y.is_zero())) ++misses;
    w.add(std::fabs(a.to_double() - std::atan2(y.to_double(), x.to_double())), y.to_double(), x.to_double());
  };
  for (int i = 0; i < operands; ++i) {
    const IntegerFloat x = random_value(rng, -40, 40);
    const int shift = static_cast<int>(rng.next() % 81) - 40;
    const IntegerFloat y = random_value(rng, x.log2_floor() + shift, x.log2_floor() + shift);
    check(y, x);
  }
  // The axes, the diagonals, and coordinates far apart on either side of every axis.
  const IntegerFloat one(1), tiny = IntegerFloat::from_word(1, -50), huge = IntegerFloat::from_word(1, 50);
  for (const IntegerFloat& y : {one, -one, tiny, -tiny, huge, -huge, IntegerFloat()}) {
    for (const IntegerFloat& x : {one, -one, tiny, -tiny, huge, -huge, IntegerFloat()}) check(y, x);
  }
  INFO("atan2: max abs error " << w.error << " (2^" << std::log2(w.error) << ") at y = " << w.at_a
                               << ", x = " << w.at_b);
  REQUIRE(w.error <= two_m28);
  REQUIRE(misses == 0);
  REQUIRE_FALSE(microkf::overflow_flag());

  CHECK(atan2(IntegerFloat(), IntegerFloat()) == IntegerFloat());
  CHECK(atan2(IntegerFloat(), IntegerFloat(5)) == IntegerFloat());
  CHECK(atan2(IntegerFloat(), IntegerFloat(-5)) == IntegerFloat::from_double(pi));
  CHECK(atan2(IntegerFloat(3), IntegerFloat()) == IntegerFloat::from_double(pi / 2));
  CHECK(atan2(IntegerFloat(-3), IntegerFloat()) == IntegerFloat::from_double(-pi / 2));
  // A y far below x keeps its sign: atan2(-tiny, -1) is near -pi, not +pi.
  CHECK(atan2(-tiny, -one).to_double() < -3.14159);
  CHECK(atan2(tiny, -one).to_double() > 3.14159);
}

TEST_CASE("IntegerFloat: Eigen matrices against double", "[integer_float][eigen]") {
  SplitMix64 rng(8);
  Eigen::Matrix<IntegerFloat, 3, 4> a;
  Eigen::Matrix<IntegerFloat, 4, 2> b;
  Eigen::Matrix<double, 3, 4> ad;
  Eigen::Matrix<double, 4, 2> bd;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      a(i, j) = random_value(rng, -12, 6);
      ad(i, j) = a(i, j).to_double();
    }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) {
      b(i, j) = random_value(rng, -12, 6);
      bd(i, j) = b(i, j).to_double();
    }
  const Eigen::Matrix<IntegerFloat, 3, 2> c = a * b;
  const Eigen::Matrix<double, 3, 2> cd = ad * bd;
  const Eigen::Matrix<double, 3, 2> scale = ad.cwiseAbs() * bd.cwiseAbs();
  // Four products and three sums, each rounded by at most 2^-31 relative: the error is below
  // 7 * 2^-31 of the sum of the magnitudes (standard dot-product bound), 2^-28 with slack.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      INFO("c(" << i << "," << j << ")");
      CHECK(std::fabs(c(i, j).to_double() - cd(i, j)) <= two_m28 * scale(i, j));
    }
  // Transposes, sums, eval, identity and zero.
  const Eigen::Matrix<IntegerFloat, 4, 4> ata = (a.transpose() * a).eval();
  const Eigen::Matrix<double, 4, 4> atad = ad.transpose() * ad;
  const Eigen::Matrix<double, 4, 4> ata_scale = ad.cwiseAbs().transpose() * ad.cwiseAbs();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      CHECK(std::fabs(ata(i, j).to_double() - atad(i, j)) <= two_m28 * ata_scale(i, j));
      CHECK(ata(i, j) == ata(j, i));  // the same products in the same order
    }
  const Eigen::Matrix<IntegerFloat, 3, 4> twice = a + a;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) CHECK(twice(i, j) == a(i, j) * IntegerFloat(2));
  CHECK(std::fabs(a.sum().to_double() - ad.sum()) <= two_m28 * ad.cwiseAbs().sum());
  using M2 = Eigen::Matrix<IntegerFloat, 2, 2>;
  const M2 eye = M2::Identity();
  const M2 block = a.topLeftCorner<2, 2>();
  const bool identity_product = eye * block == block;  // (Catch cannot print IntegerFloat)
  CHECK(identity_product);
  CHECK((block - block).isZero());
  CHECK(block.isApprox(block * (eye + M2::Zero())));
  // Counted<IntegerFloat> forwards and counts (ScalarTraits<IntegerFloat> serves it).
  using C = microkf::Counted<IntegerFloat>;
  microkf::CountingScope scope;
  const C product = C(IntegerFloat(3)) * C(IntegerFloat(5));
  const C angle = sin(product);
  CHECK(product.value() == IntegerFloat(15));
  CHECK(angle.value() == sin(IntegerFloat(15)));
  CHECK(microkf::to_double(product) == 15.0);
  CHECK(scope.counts().muls == 1);
  CHECK(scope.counts().sins == 1);
}
