// Monte-Carlo consistency of the filters (Bar-Shalom, Li & Kirubarajan, "Estimation with
// Applications to Tracking and Navigation", 2001, sec. 5.4.2): the statistics, the chi-square
// bounds, a deterministic random generator, and the run loop shared by
// test_consistency_linear.cpp and test_consistency_tilt.cpp.
//
// For a consistent filter of an n-state system with m-row measurements, at every step k
//   NEES_k = e_k^T P_k^-1 e_k ~ chi2(n),  e_k = x_true - x_hat (the posterior error),
//   NIS_k  = y_k^T S_k^-1 y_k ~ chi2(m),
// so over R independent runs the run average at step k satisfies R * avg ~ chi2(R n): the
// two-sided 95 % region of avg is [chi2_0.025(R n) / R, chi2_0.975(R n) / R] (eq. 5.4.2-6).
// Innovations of an optimal filter are also white in time (sec. 5.4.2, "test for whiteness"),
// so the NIS averaged over R runs and all K steps is chi2(R K m) / (R K) and gets the much
// tighter bounds of R K m degrees of freedom. Estimation errors are correlated in time, so no
// such time-averaged bound exists for the NEES; it is tested per step.
#pragma once

#include <microkf/scalar/traits.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace consistency {

// ---- chi-square quantile ---------------------------------------------------------------------

/// Lower regularised incomplete gamma P(a, x) by its power series (Abramowitz & Stegun 6.5.29):
///   P(a, x) = x^a e^-x / Gamma(a + 1) * sum_{n >= 0} x^n / ((a + 1) ... (a + n)).
/// The series converges for every x (terms decrease once a + n > x); for the degrees of freedom
/// here (a up to 1e5, x within 10 sqrt(a) of a) it needs a few thousand terms, its largest term
/// is below e^50 and its relative error is a few ulp per term, ~1e-12 in all.
inline double regularized_gamma_p(double a, double x) {
  if (!(x > 0.0)) return 0.0;
  double term = 1.0, sum = 1.0;
  for (int n = 1; n < 1000000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * 1e-17) break;
  }
  return std::exp(a * std::log(x) - x - std::lgamma(a + 1.0) + std::log(sum));
}

/// Chi-square distribution function with k degrees of freedom.
inline double chi_square_cdf(double x, double k) { return regularized_gamma_p(0.5 * k, 0.5 * x); }

/// Standard normal quantile by bisection of 0.5 erfc(-z / sqrt 2) (to ~1e-15; no table).
inline double normal_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

/// Wilson & Hilferty (1931): (X / k)^(1/3) is nearly normal with mean 1 - 2/(9k) and variance
/// 2/(9k), so chi2_p(k) ~ k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3. Its relative error at the 2.5 %
/// and 97.5 % points is below 1e-2 for k >= 10 and below 2e-6 for k >= 1000 (measured against
/// chi_square_quantile in test_consistency_linear.cpp).
inline double wilson_hilferty_quantile(double p, double k) {
  const double v = 2.0 / (9.0 * k);
  const double c = 1.0 - v + normal_quantile(p) * std::sqrt(v);
  return k * c * c * c;
}

/// Chi-square quantile, "exact": bisection of chi_square_cdf to double precision.
inline double chi_square_quantile(double p, double k) {
  double lo = 0.0, hi = k + 40.0 * std::sqrt(2.0 * k) + 100.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (chi_square_cdf(mid, k) < p) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

/// Two-sided 95 % region of the average of `samples` independent chi2(dof) variables.
struct Bounds {
  double lo, hi;
};
inline Bounds average_bounds(double dof, double samples) {
  return {chi_square_quantile(0.025, dof * samples) / samples,
          chi_square_quantile(0.975, dof * samples) / samples};
}

// ---- deterministic random numbers (same sequence on every compiler and library) --------------

/// SplitMix64 (Steele, Lea & Flood 2014): 64-bit output, passes BigCrush, one state word.
class Random {
public:
  explicit Random(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in (0, 1): 53 random bits, never 0.
  double uniform() { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  /// Standard normal, Box-Muller (both values used).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double t = 6.283185307179586476925 * uniform();
    spare_ = r * std::sin(t);
    has_spare_ = true;
    return r * std::cos(t);
  }

private:
  std::uint64_t s_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// x^T P^-1 x for 2-vectors in double (P symmetric positive definite).
inline double quadratic2(double e0, double e1, double p00, double p01, double p11) {
  const double det = p00 * p11 - p01 * p01;
  return (p11 * e0 * e0 - 2.0 * p01 * e0 * e1 + p00 * e1 * e1) / det;
}

// ---- the Monte-Carlo loop ---------------------------------------------------------------------

/// What a run reports per step.
struct StepStats {
  double nees = 0;
  double nis = 0;
  bool ok = true;  ///< predict and update both returned Status::ok
};

struct Summary {
  int runs = 0, steps = 0, n = 0, m = 0;
  std::vector<double> nees;  ///< per step, averaged over the runs
  std::vector<double> nis;
  long failed_steps = 0;
  double nees_time_average = 0, nis_time_average = 0;
  Bounds nees_step{0, 0};    ///< per-step region of the run average (R n dof)
  Bounds nis_step{0, 0};
  Bounds nis_time{0, 0};     ///< region of the NIS averaged over runs and steps (R K m dof)
  int nees_steps_inside = 0, nis_steps_inside = 0;

  double nees_fraction_inside() const { return static_cast<double>(nees_steps_inside) / steps; }
  double nis_fraction_inside() const { return static_cast<double>(nis_steps_inside) / steps; }
};

/// Runs `runs` independent Monte-Carlo runs of `steps` steps. Scenario: constructible from a
/// Random& (draws the truth's initial state from the filter's prior), with
/// `StepStats step(Random&)` (one truth step, one filter predict + update).
template <class Scenario>
Summary monte_carlo(int runs, int steps, std::uint64_t seed, int n, int m) {
  Summary s;
  s.runs = runs;
  s.steps = steps;
  s.n = n;
  s.m = m;
  s.nees.assign(static_cast<std::size_t>(steps), 0.0);
  s.nis.assign(static_cast<std::size_t>(steps), 0.0);
  for (int r = 0; r < runs; ++r) {
    Random rng(seed + 0x1000003ull * static_cast<std::uint64_t>(r));
    Scenario sc(rng);
    for (int k = 0; k < steps; ++k) {
      const StepStats st = sc.step(rng);
      if (!st.ok) ++s.failed_steps;
      s.nees[static_cast<std::size_t>(k)] += st.nees;
      s.nis[static_cast<std::size_t>(k)] += st.nis;
    }
  }
  s.nees_step = average_bounds(n, runs);
  s.nis_step = average_bounds(m, runs);
  s.nis_time = average_bounds(m, static_cast<double>(runs) * steps);
  double ne = 0, ni = 0;
  for (int k = 0; k < steps; ++k) {
    double& a = s.nees[static_cast<std::size_t>(k)];
    double& b = s.nis[static_cast<std::size_t>(k)];
    a /= runs;
    b /= runs;
    ne += a;
    ni += b;
    if (a >= s.nees_step.lo && a <= s.nees_step.hi) ++s.nees_steps_inside;
    if (b >= s.nis_step.lo && b <= s.nis_step.hi) ++s.nis_steps_inside;
  }
  s.nees_time_average = ne / steps;
  s.nis_time_average = ni / steps;
  return s;
}

/// One line per configuration, the figures docs/reliability.md records.
inline void print(const char* label, const Summary& s) {
  std::printf(
      "%-28s NEES avg %.4f (per-step 95%% [%.4f, %.4f], %5.1f%% of steps inside)  "
      "NIS avg %.4f (time 95%% [%.4f, %.4f]; per-step %5.1f%% inside)  failed steps %ld\n",
      label, s.nees_time_average, s.nees_step.lo, s.nees_step.hi, 100.0 * s.nees_fraction_inside(),
      s.nis_time_average, s.nis_time.lo, s.nis_time.hi, 100.0 * s.nis_fraction_inside(),
      s.failed_steps);
}

} // namespace consistency
