// Fixed<I, F> arithmetic against exact references, over 10^6 random operand pairs per operation
// and all pairs of boundary words, for q16_16 and q1_31.
//
// References are exact integer statements of what the result must be (the raw words are
// integers, so each error bound is an integer inequality), cross-checked against double:
//   add/sub: r == a + b exactly, or the bound when a + b leaves the range;
//   mul:     |r * 2^F - a*b| <= 2^(F-1)            (0.5 ulp, ties away from zero);
//   div:     |r * b - a * 2^F| <= |b| / 2           (0.5 ulp; the issue asks for 1 ulp);
//   sqrt:    r^2 - r < a * 2^F <= r^2 + r            (0.5 ulp, correctly rounded);
// saturation: the result is the bound exactly when the exactly rounded value is out of range,
// and the overflow flag is raised for that operation if and only if it saturated.
#include <microkf_test/catch.hpp>

#include "fixed_test_operands.hpp"
#include "microkf/detail/fixed_divide.hpp"
#include "microkf/detail/fixed_multiply.hpp"
#include "microkf/detail/wide_multiply.hpp"
#include "microkf/scalar/fixed.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

using microkf_test::boundary_raws;
using microkf_test::SplitMix64;

namespace {

constexpr int random_pairs = 1000000;

/// Runs op on every boundary pair and on random_pairs random pairs.
template <class Op>
void for_operand_pairs(int frac_bits, std::uint64_t seed, Op op) {
  const std::vector<std::int32_t> edges = boundary_raws(frac_bits);
  for (std::int32_t a : edges)
    for (std::int32_t b : edges) op(a, b);
  SplitMix64 rng(seed);
  for (int i = 0; i < random_pairs; ++i) {
    const std::int32_t a = rng.raw();
    op(a, rng.raw());
  }
}

/// Counts mismatches instead of asserting per pair (10^6 REQUIREs would dominate the runtime).
struct Tally {
  long checked = 0;
  long wrong_value = 0;
  long wrong_flag = 0;
  long saturated = 0;
  double max_error_ulp = 0;
  void error(double ulp) { max_error_ulp = std::fabs(ulp) > max_error_ulp ? std::fabs(ulp) : max_error_ulp; }
};

/// Runs one Fixed operation with the flag cleared and reports whether it raised the flag.
template <class F>
bool raised_by(F&& f) {
  microkf::clear_overflow_flag();
  f();
  return microkf::overflow_flag();
}

} // namespace

TEMPLATE_TEST_CASE("Fixed add and subtract are exact or saturate exactly at the bounds", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  Tally t;
  for_operand_pairs(T::frac_bits, 1, [&](std::int32_t a, std::int32_t b) {
    for (int sub = 0; sub < 2; ++sub) {
      const std::int64_t exact = sub ? std::int64_t{a} - b : std::int64_t{a} + b;
      const bool out = exact > INT32_MAX || exact < INT32_MIN;
      const std::int64_t expected = exact > INT32_MAX ? INT32_MAX : exact < INT32_MIN ? INT32_MIN : exact;
      T r;
      const bool flag = raised_by([&] { r = sub ? T::from_raw(a) - T::from_raw(b) : T::from_raw(a) + T::from_raw(b); });
      ++t.checked;
      if (r.raw() != expected) ++t.wrong_value;
      if (flag != out) ++t.wrong_flag;
      if (out) ++t.saturated;
      // Double reference: both operands and their exact sum are doubles.
      const double ref = sub ? static_cast<double>(T::from_raw(a)) - static_cast<double>(T::from_raw(b))
                             : static_cast<double>(T::from_raw(a)) + static_cast<double>(T::from_raw(b));
      if (!out) t.error((static_cast<double>(r) - ref) / T::resolution());
    }
  });
  CHECK(t.wrong_value == 0);
  CHECK(t.wrong_flag == 0);
  CHECK(t.max_error_ulp == 0.0);
  CHECK(t.saturated > 1000);  // both saturating and exact cases were exercised
  CHECK(t.checked > 2 * random_pairs);
  // The bounds themselves: one ulp beyond saturates, reaching the bound does not.
  const T eps = T::epsilon();
  CHECK(!raised_by([&] { CHECK((T::max() - eps) + eps == T::max()); }));
  CHECK(raised_by([&] { CHECK(T::max() + eps == T::max()); }));
  CHECK(!raised_by([&] { CHECK((T::lowest() + eps) - eps == T::lowest()); }));
  CHECK(raised_by([&] { CHECK(T::lowest() - eps == T::lowest()); }));
}

TEMPLATE_TEST_CASE("Fixed converts back to an integer by truncation toward zero, as double does",
                   "[fixed]", microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  static_assert(static_cast<int>(microkf::q16_16(-2.75)) == -2);
  static_assert(static_cast<long long>(microkf::q16_16(32767.99)) == 32767);
  static_assert(static_cast<int>(microkf::q1_31(-1.0)) == -1);
  static_assert(static_cast<int>(microkf::q1_31(-0.999)) == 0);
  long wrong = 0, checked = 0;
  for_operand_pairs(T::frac_bits, 3, [&](std::int32_t a, std::int32_t) {
    const double v = static_cast<double>(T::from_raw(a));  // exact
    ++checked;
    if (static_cast<std::int32_t>(T::from_raw(a)) != static_cast<std::int32_t>(v)) ++wrong;
  });
  CHECK(wrong == 0);
  CHECK(checked >= random_pairs);
}

TEMPLATE_TEST_CASE("Fixed negation and abs saturate only for the lowest value", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  long wrong = 0, checked = 0;
  for_operand_pairs(T::frac_bits, 2, [&](std::int32_t a, std::int32_t) {
    T n, m;
    const bool flag_n = raised_by([&] { n = -T::from_raw(a); });
    const bool flag_m = raised_by([&] { m = abs(T::from_raw(a)); });
    const bool lowest = a == INT32_MIN;
    const std::int64_t neg = lowest ? INT32_MAX : -std::int64_t{a};
    const std::int64_t mag = lowest ? INT32_MAX : (a < 0 ? -std::int64_t{a} : a);
    ++checked;
    if (n.raw() != neg || m.raw() != mag || flag_n != lowest || flag_m != lowest) ++wrong;
  });
  CHECK(wrong == 0);
  CHECK(checked >= random_pairs);
}

TEMPLATE_TEST_CASE("Fixed multiply rounds to nearest (0.5 ulp, ties away from zero)", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  constexpr int F = T::frac_bits;
  constexpr std::int64_t half = std::int64_t{1} << (F - 1);
  // Saturation thresholds on the exact product a*b (in units of 2^-2F): the rounded value
  // exceeds max() from max() + 1/2 on, and falls below lowest() beyond lowest() - 1/2.
  constexpr std::int64_t upper = (std::int64_t{INT32_MAX} << F) + half;    // product >= upper
  constexpr std::int64_t lower = -(std::int64_t{1} << (31 + F)) - half;    // product <= lower
  Tally t;
  long path_mismatch = 0, ties = 0;
  for_operand_pairs(F, 3, [&](std::int32_t a, std::int32_t b) {
    const std::int64_t p = std::int64_t{a} * b;
    const bool out = p >= upper || p <= lower;
    T r;
    const bool flag = raised_by([&] { r = T::from_raw(a) * T::from_raw(b); });
    ++t.checked;
    if (flag != out) ++t.wrong_flag;
    if (out) {
      ++t.saturated;
      if (r.raw() != (p > 0 ? INT32_MAX : INT32_MIN)) ++t.wrong_value;
    } else {
      const std::int64_t diff = std::int64_t{r.raw()} * (std::int64_t{1} << F) - p;  // units of 2^-2F
      if (diff > half || diff < -half) ++t.wrong_value;
      // A tie must go away from zero: the result's magnitude exceeds the exact one.
      if ((diff == half || diff == -half)) {
        ++ties;
        if ((p > 0 && diff < 0) || (p < 0 && diff > 0)) ++t.wrong_value;
      }
      t.error(static_cast<double>(diff) / static_cast<double>(std::int64_t{1} << F));
    }
    // The ARMv6-M partial-product path and the portable path agree bit for bit.
    const auto portable = microkf::detail::fixed_multiply_raw_portable<F>(a, b);
    const auto partial = microkf::detail::fixed_multiply_raw_partial16<F>(a, b);
    if (portable.raw != partial.raw || portable.saturated != partial.saturated || portable.raw != r.raw())
      ++path_mismatch;
  });
  WARN("multiply " << (F == 16 ? "q16_16" : "q1_31") << ": max error " << t.max_error_ulp
                   << " ulp over " << t.checked << " pairs, " << t.saturated << " saturated, " << ties << " ties");
  CHECK(t.wrong_value == 0);
  CHECK(t.wrong_flag == 0);
  CHECK(path_mismatch == 0);
  CHECK(t.max_error_ulp <= 0.5);
  CHECK(t.checked >= random_pairs);
  // q1_31 products stay in (-1, 1] in magnitude: only (-1) * (-1) = +1 saturates.
  CHECK(t.saturated >= (F == 31 ? 1 : 1000));
  CHECK(ties > 0);
  // Symmetric rounding: (-a) * b == -(a * b) when nothing saturates.
  CHECK((-T::from_raw(3)) * T::from_raw(std::int32_t{1} << (F - 1)) == -(T::from_raw(3) * T::from_raw(std::int32_t{1} << (F - 1))));
}

TEST_CASE("The 16 x 16 partial-product multiply equals the native 64-bit product", "[fixed]") {
  SplitMix64 rng(4);
  long mismatches = 0;
  const std::uint32_t edges[] = {0u, 1u, 0xFFFFu, 0x10000u, 0x8000u, 0x7FFFFFFFu, 0x80000000u,
                                 0xFFFF0000u, 0x0000FFFFu, 0xFFFFFFFFu, 0xFFFFFFFEu, 0x12345678u};
  for (std::uint32_t a : edges)
    for (std::uint32_t b : edges)
      if (microkf::detail::umul32_wide_partial16(a, b) != microkf::detail::umul32_wide_native(a, b)) ++mismatches;
  for (int i = 0; i < random_pairs; ++i) {
    const std::uint32_t a = rng.word(), b = rng.word();
    if (microkf::detail::umul32_wide_partial16(a, b) != microkf::detail::umul32_wide_native(a, b)) ++mismatches;
  }
  CHECK(mismatches == 0);
  static_assert(microkf::detail::umul32_wide_partial16(0xFFFFFFFFu, 0xFFFFFFFFu) == 0xFFFFFFFE00000001u);
}

TEMPLATE_TEST_CASE("Fixed divide is correctly rounded; division by zero saturates by sign", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  constexpr int F = T::frac_bits;
  Tally t;
  long path_mismatch = 0;
  for_operand_pairs(F, 5, [&](std::int32_t a, std::int32_t b) {
    T r;
    const bool flag = raised_by([&] { r = T::from_raw(a) / T::from_raw(b); });
    ++t.checked;
    const auto portable = microkf::detail::fixed_divide_raw_portable<F>(a, b);
    const auto shift_subtract = microkf::detail::fixed_divide_raw_shift_subtract<F>(a, b);
    if (portable.raw != shift_subtract.raw || portable.saturated != shift_subtract.saturated ||
        portable.raw != r.raw())
      ++path_mismatch;
    if (b == 0) {
      const std::int32_t expected = a > 0 ? INT32_MAX : a < 0 ? INT32_MIN : 0;
      if (r.raw() != expected) ++t.wrong_value;
      if (!flag) ++t.wrong_flag;
      return;
    }
    // Quotient magnitude Q = |a| 2^F / |b|; it saturates when the rounded magnitude passes
    // 2^31 - 1 (positive: Q >= 2^31 - 1/2) or 2^31 (negative: Q >= 2^31 + 1/2).
    const bool negative = (a < 0) != (b < 0) && a != 0;
    const std::uint64_t num = static_cast<std::uint64_t>(microkf::detail::magnitude32(a)) << F;
    const std::uint64_t den = microkf::detail::magnitude32(b);
    const bool out = negative ? 2 * num >= ((std::uint64_t{1} << 32) + 1) * den
                              : 2 * num >= ((std::uint64_t{1} << 32) - 1) * den;
    if (flag != out) ++t.wrong_flag;
    if (out) {
      ++t.saturated;
      if (r.raw() != (negative ? INT32_MIN : INT32_MAX)) ++t.wrong_value;
      return;
    }
    // |r b - a 2^F| <= |b| / 2, all exact in int64 (each term is at most 2^62).
    const std::int64_t diff = std::int64_t{r.raw()} * b - (std::int64_t{a} * (std::int64_t{1} << F));
    const std::int64_t mag = diff < 0 ? -diff : diff;
    if (2 * mag > static_cast<std::int64_t>(den)) ++t.wrong_value;
    t.error(static_cast<double>(diff) / static_cast<double>(b));
  });
  WARN("divide " << (F == 16 ? "q16_16" : "q1_31") << ": max error " << t.max_error_ulp << " ulp over "
                 << t.checked << " pairs, " << t.saturated << " saturated");
  CHECK(t.wrong_value == 0);
  CHECK(t.wrong_flag == 0);
  CHECK(path_mismatch == 0);
  CHECK(t.max_error_ulp <= 0.5);
  CHECK(t.saturated > 1000);
  CHECK(t.checked >= random_pairs);
}

TEMPLATE_TEST_CASE("Fixed multiply and divide saturate exactly at the bounds", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  // For each dividend/factor a, the partner word at which the result starts to saturate,
  // computed exactly in integers: at it the result is the bound and the flag is up, one word
  // inside it the result is in range and the flag stays down. Both signs of the result.
  using T = TestType;
  constexpr int F = T::frac_bits;
  constexpr std::uint64_t half = std::uint64_t{1} << (F - 1);
  // Product magnitudes (units of 2^-2F) from which the rounded product saturates.
  constexpr std::uint64_t mul_positive = (std::uint64_t{INT32_MAX} << F) + half;
  constexpr std::uint64_t mul_negative = (std::uint64_t{1} << (31 + F)) + half;
  constexpr std::uint64_t max_magnitude[2] = {0x7FFFFFFFu, 0x80000000u};  // b > 0, b < 0
  long mul_edges = 0, div_edges = 0, wrong = 0;
  auto word = [](std::uint64_t magnitude, bool negative) {
    return static_cast<std::int32_t>(negative ? 0u - static_cast<std::uint32_t>(magnitude)
                                              : static_cast<std::uint32_t>(magnitude));
  };
  // Checks that (a, b_in) does not saturate and (a, b_out) does, for op in {*, /}.
  auto check_pair = [&](bool divide, std::int32_t a, std::int32_t b_in, std::int32_t b_out,
                        bool negative) {
    const T bound = negative ? T::lowest() : T::max();
    T in, out;
    const bool flag_in = raised_by([&] {
      in = divide ? T::from_raw(a) / T::from_raw(b_in) : T::from_raw(a) * T::from_raw(b_in);
    });
    const bool flag_out = raised_by([&] {
      out = divide ? T::from_raw(a) / T::from_raw(b_out) : T::from_raw(a) * T::from_raw(b_out);
    });
    if (flag_in || !flag_out || out != bound) ++wrong;
  };
  auto edges_of = [&](std::int32_t a) {
    if (a == 0) return;
    const std::uint64_t ma = microkf::detail::magnitude32(a);
    for (int b_negative = 0; b_negative < 2; ++b_negative) {
      const bool negative = (a < 0) != (b_negative != 0);
      const std::uint64_t b_max = max_magnitude[b_negative];
      // Multiply: the smallest |b| with |a b| >= threshold saturates, |b| - 1 does not.
      const std::uint64_t threshold = negative ? mul_negative : mul_positive;
      const std::uint64_t m = (threshold + ma - 1) / ma;
      if (m >= 2 && m <= b_max) {
        ++mul_edges;
        check_pair(false, a, word(m - 1, b_negative), word(m, b_negative), negative);
      }
      // Divide: Q = |a| 2^F / |b| saturates when 2 |a| 2^F >= (2^32 -+ 1) |b| (see above), so the
      // largest saturating |b| is d, and d + 1 does not saturate.
      const std::uint64_t num2 = ma << (F + 1);
      const std::uint64_t d = num2 / (negative ? (std::uint64_t{1} << 32) + 1 : (std::uint64_t{1} << 32) - 1);
      if (d >= 1 && d + 1 <= b_max) {
        ++div_edges;
        check_pair(true, a, word(d + 1, b_negative), word(d, b_negative), negative);
      }
    }
  };
  for (std::int32_t a : boundary_raws(F)) edges_of(a);
  SplitMix64 rng(10);
  for (int i = 0; i < random_pairs; ++i) edges_of(rng.raw());
  WARN((F == 16 ? "q16_16" : "q1_31") << ": " << mul_edges << " multiply and " << div_edges
                                      << " divide saturation edges");
  CHECK(wrong == 0);
  CHECK(div_edges >= random_pairs);
  // q1_31 products reach the range only at (-1) * (-1): that edge is checked directly.
  CHECK(mul_edges >= (F == 31 ? 0 : random_pairs));
  if (F == 31) {
    CHECK(!raised_by([] { CHECK(T::lowest() * (T::lowest() + T::epsilon()) == T::max()); }));
    CHECK(raised_by([] { CHECK(T::lowest() * T::lowest() == T::max()); }));
  }
}

TEMPLATE_TEST_CASE("Fixed reciprocal is a correctly rounded 1 / x", "[fixed]", microkf::q16_16,
                   microkf::q1_31) {
  using T = TestType;
  constexpr int F = T::frac_bits;
  Tally t;
  long path_mismatch = 0;
  for_operand_pairs(F, 6, [&](std::int32_t b, std::int32_t) {
    T r;
    const bool flag = raised_by([&] { r = reciprocal(T::from_raw(b)); });
    ++t.checked;
    const auto portable = microkf::detail::fixed_reciprocal_raw_portable<F>(b);
    const auto shift_subtract = microkf::detail::fixed_reciprocal_raw_shift_subtract<F>(b);
    if (portable.raw != shift_subtract.raw || portable.saturated != shift_subtract.saturated ||
        portable.raw != r.raw())
      ++path_mismatch;
    if (b == 0) {
      if (r.raw() != INT32_MAX || !flag) ++t.wrong_value;
      return;
    }
    const bool negative = b < 0;
    const std::uint64_t num = std::uint64_t{1} << (2 * F);
    const std::uint64_t den = microkf::detail::magnitude32(b);
    const bool out = negative ? 2 * num >= ((std::uint64_t{1} << 32) + 1) * den
                              : 2 * num >= ((std::uint64_t{1} << 32) - 1) * den;
    if (flag != out) ++t.wrong_flag;
    if (out) {
      ++t.saturated;
      if (r.raw() != (negative ? INT32_MIN : INT32_MAX)) ++t.wrong_value;
      return;
    }
    const std::int64_t diff = std::int64_t{r.raw()} * b - static_cast<std::int64_t>(num);
    const std::int64_t mag = diff < 0 ? -diff : diff;
    if (2 * mag > static_cast<std::int64_t>(den)) ++t.wrong_value;
    t.error(static_cast<double>(diff) / static_cast<double>(b));
  });
  CHECK(t.wrong_value == 0);
  CHECK(t.wrong_flag == 0);
  CHECK(path_mismatch == 0);
  CHECK(t.max_error_ulp <= 0.5);
  CHECK(t.checked >= random_pairs);
  // q1_31: only -1 has a reciprocal in range.
  if (F == 31) {
    CHECK(!raised_by([&] { CHECK(reciprocal(T::lowest()) == T::lowest()); }));
  }
}

TEMPLATE_TEST_CASE("Fixed sqrt is correctly rounded; a negative argument gives 0 and the flag", "[fixed]",
                   microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  constexpr int F = T::frac_bits;
  Tally t;
  double max_vs_double = 0;
  long rooted = 0;  // non-negative operands, whose rounding is checked
  auto check = [&](std::int32_t a) {
    T r;
    const bool flag = raised_by([&] { r = sqrt(T::from_raw(a)); });
    ++t.checked;
    if (a < 0) {
      if (r.raw() != 0) ++t.wrong_value;
      if (!flag) ++t.wrong_flag;
      return;
    }
    if (flag) ++t.wrong_flag;
    ++rooted;
    const std::uint64_t n = static_cast<std::uint64_t>(a) << F;
    const std::uint64_t root = static_cast<std::uint64_t>(r.raw());
    // (root - 1/2)^2 < n <= (root + 1/2)^2, in integers: root^2 - root < n <= root^2 + root.
    if (!(root * root - root < n || root == 0) || n > root * root + root) ++t.wrong_value;
    const long double exact = std::sqrt(static_cast<long double>(n));
    const double e = static_cast<double>(static_cast<long double>(root) - exact);
    max_vs_double = std::fabs(e) > max_vs_double ? std::fabs(e) : max_vs_double;
  };
  for_operand_pairs(F, 7, [&](std::int32_t a, std::int32_t) {
    check(a);
    // Half the random words are negative, which only tests the flag: their magnitudes are
    // rooted too, so that at least 10^6 operands test the rounding.
    if (a < 0 && a != INT32_MIN) check(-a);
  });
  WARN("sqrt " << (F == 16 ? "q16_16" : "q1_31") << ": max error " << max_vs_double << " ulp over "
               << rooted << " non-negative operands (" << t.checked << " in all)");
  CHECK(t.wrong_value == 0);
  CHECK(t.wrong_flag == 0);
  CHECK(max_vs_double <= 0.5);
  CHECK(rooted >= random_pairs);
}

TEMPLATE_TEST_CASE("Fixed construction from double rounds to nearest and saturates at the bounds",
                   "[fixed]", microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  constexpr int F = T::frac_bits;
  const double scale = std::ldexp(1.0, F);
  const double top = std::ldexp(1.0, 31 - F);  // 2^(IntBits-1): just beyond max()
  SplitMix64 rng(8);
  long wrong = 0;
  auto check = [&](double v) {
    T r;
    const bool flag = raised_by([&] { r = T(v); });
    const long double scaled = static_cast<long double>(v) * scale;
    const long double rounded = scaled >= 0 ? std::floor(scaled + 0.5L) : std::ceil(scaled - 0.5L);
    const bool out = rounded > INT32_MAX || rounded < INT32_MIN;
    if (flag != out) ++wrong;
    const long double expected = out ? (rounded > 0 ? INT32_MAX : INT32_MIN) : rounded;
    if (static_cast<long double>(r.raw()) != expected) ++wrong;
  };
  for (int i = 0; i < random_pairs; ++i) {
    // Uniform over [-1.5, 1.5) times the range, and values one rounding step from each bound.
    const double u = static_cast<double>(rng.next() >> 11) / 9007199254740992.0;
    check((3.0 * u - 1.5) * top);
  }
  for (double v : {0.0, -0.0, 0.5 / scale, -0.5 / scale, 1.5 / scale, -1.5 / scale, top, -top,
                   top - 0.5 / scale, top - 0.25 / scale, -top - 0.5 / scale, -top - 0.25 / scale,
                   -top + 0.5 / scale, 1e300, -1e300, std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::denorm_min()})
    check(v);
  CHECK(wrong == 0);
  // Ties go away from zero; NaN gives 0 and raises the flag.
  CHECK(T(0.5 / scale).raw() == 1);
  CHECK(T(-0.5 / scale).raw() == -1);
  CHECK(T(2.5 / scale).raw() == 3);
  T nan_result;
  CHECK(raised_by([&] { nan_result = T(std::numeric_limits<double>::quiet_NaN()); }));
  CHECK(nan_result.raw() == 0);
  // Float and integer construction; conversion back is exact.
  CHECK(T(0.25f).raw() == (std::int32_t{1} << (F - 2)));
  CHECK(static_cast<double>(T::from_raw(-12345)) == -12345.0 / scale);
  CHECK(microkf::to_double(T::from_raw(7)) == 7.0 / scale);
  CHECK(T(0).raw() == 0);
  CHECK(!raised_by([&] { CHECK(T(-1).raw() == -(std::int64_t{1} << F)); }));
  if (F == 16) {
    CHECK(!raised_by([&] { CHECK(T(32767).raw() == std::int32_t{32767} * 65536); }));
    CHECK(raised_by([&] { CHECK(T(32768) == T::max()); }));
    CHECK(raised_by([&] { CHECK(T(-32769L) == T::lowest()); }));
    CHECK(raised_by([&] { CHECK(T(100000u) == T::max()); }));
  } else {
    CHECK(raised_by([&] { CHECK(T(1) == T::max()); }));  // q1_31 holds [-1, 1)
  }
}

TEST_CASE("Fixed converts between formats with rounding and saturation", "[fixed]") {
  using microkf::q1_31;
  using microkf::q16_16;
  CHECK(!raised_by([] { CHECK(q1_31(q16_16(0.5)) == q1_31(0.5)); }));
  CHECK(!raised_by([] { CHECK(q16_16(q1_31(-0.75)) == q16_16(-0.75)); }));
  CHECK(raised_by([] { CHECK(q1_31(q16_16(1.0)) == q1_31::max()); }));
  CHECK(!raised_by([] { CHECK(q1_31(q16_16(-1.0)) == q1_31::lowest()); }));
  // q1_31 -> q16_16 drops 15 bits, ties away from zero: 2^14 rounds to 1, 2^14 - 1 to 0.
  CHECK(q16_16(q1_31::from_raw(1 << 14)).raw() == 1);
  CHECK(q16_16(q1_31::from_raw((1 << 14) - 1)).raw() == 0);
  CHECK(q16_16(q1_31::from_raw(-(1 << 14))).raw() == -1);
}

TEMPLATE_TEST_CASE("Fixed comparisons order values like their doubles", "[fixed]", microkf::q16_16,
                   microkf::q1_31) {
  using T = TestType;
  long wrong = 0;
  for_operand_pairs(T::frac_bits, 9, [&](std::int32_t a, std::int32_t b) {
    const T x = T::from_raw(a), y = T::from_raw(b);
    const double dx = static_cast<double>(x), dy = static_cast<double>(y);
    if ((x < y) != (dx < dy) || (x <= y) != (dx <= dy) || (x > y) != (dx > dy) ||
        (x >= y) != (dx >= dy) || (x == y) != (dx == dy) || (x != y) != (dx != dy))
      ++wrong;
  });
  CHECK(wrong == 0);
}

TEST_CASE("Fixed arithmetic is usable in constant expressions", "[fixed]") {
  using microkf::q16_16;
  constexpr q16_16 a(1.5), b(-0.25);
  static_assert((a * b).raw() == q16_16(-0.375).raw());
  static_assert((a / b).raw() == q16_16(-6).raw());
  static_assert(sqrt(q16_16(2.25)).raw() == q16_16(1.5).raw());
  static_assert((a + b).raw() == q16_16(1.25).raw());
  static_assert(q16_16::from_raw(5).raw() == 5);
  static_assert(sizeof(q16_16) == 4 && std::is_trivially_copyable_v<q16_16>);
  static_assert(microkf::is_fixed_point_v<q16_16> && !microkf::is_floating_point_v<q16_16>);
  static_assert(microkf::ScalarTraits<microkf::q1_31>::resolution() == 1.0 / 2147483648.0);
  SUCCEED("compile-time checks above");
}
