// Shared pieces of the complexity tests: the (n, m, p) sweep, deterministic well-conditioned
// inputs, model structs whose own arithmetic is not counted, and the comparison of what
// Counted<double> counted with what microkf/complexity.hpp predicts.
//
// Each test_complexity_*.cpp runs one filter family over a slice of the sweep (the slices are
// separate translation units so the sweep's Eigen instantiations build in parallel).
#pragma once

#include <microkf/complexity.hpp>
#include <microkf/filter_options.hpp>
#include <microkf/scalar/counted.hpp>
#include <microkf/scalar/eigen.hpp>
#include <microkf/status.hpp>

#include <microkf_test/catch.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <utility>

namespace complexity_test {

using C = microkf::Counted<double>;
namespace cx = microkf::complexity;

struct Point {
  int n, m, p;
};

// n in 1..16, m in 1..min(n, 8), p in 0..4: four points per n spread over m and p, plus the
// corners (1,1,0), (1,1,4), (16,1,0), (16,1,4), (16,8,0), (16,8,4), (8,8,0), (8,8,4) and the
// paper's tilt case (2,2,1). 71 points.
inline constexpr Point sweep[] = {
    {1, 1, 0},  {1, 1, 1},  {1, 1, 2},  {1, 1, 3},  {1, 1, 4},  {2, 1, 2},  {2, 1, 3},
    {2, 2, 0},  {2, 2, 1},  {3, 1, 0},  {3, 1, 4},  {3, 2, 2},  {3, 3, 0},  {4, 1, 0},
    {4, 2, 2},  {4, 2, 3},  {4, 3, 1},  {4, 4, 4},  {5, 1, 1},  {5, 3, 0},  {5, 4, 3},
    {5, 5, 1},  {6, 1, 2},  {6, 3, 1},  {6, 5, 0},  {6, 6, 3},  {7, 1, 3},  {7, 4, 3},
    {7, 6, 2},  {7, 7, 0},  {8, 1, 4},  {8, 4, 4},  {8, 7, 4},  {8, 8, 0},  {8, 8, 2},
    {8, 8, 4},  {9, 1, 0},  {9, 4, 0},  {9, 7, 0},  {9, 8, 3},  {10, 1, 1}, {10, 4, 1},
    {10, 7, 1}, {10, 8, 4}, {11, 1, 2}, {11, 4, 2}, {11, 7, 2}, {11, 8, 0}, {12, 1, 3},
    {12, 4, 3}, {12, 7, 3}, {12, 8, 1}, {13, 1, 4}, {13, 4, 4}, {13, 7, 4}, {13, 8, 2},
    {14, 1, 0}, {14, 4, 0}, {14, 7, 0}, {14, 8, 3}, {15, 1, 1}, {15, 4, 1}, {15, 7, 1},
    {15, 8, 4}, {16, 1, 0}, {16, 1, 2}, {16, 1, 4}, {16, 4, 2}, {16, 7, 2}, {16, 8, 0},
    {16, 8, 4},
};
inline constexpr std::size_t sweep_size = sizeof(sweep) / sizeof(sweep[0]);

/// Calls fn.template operator()<n, m, p>() for the sweep points with index in [Begin, End).
template <std::size_t Begin, class Fn, std::size_t... I>
void for_points_impl(Fn& fn, std::index_sequence<I...>) {
  (fn.template run<sweep[Begin + I].n, sweep[Begin + I].m, sweep[Begin + I].p>(), ...);
}
template <std::size_t Begin, std::size_t End, class Fn>
void for_points(Fn& fn) {
  static_assert(Begin <= End && End <= sweep_size, "slice outside the sweep");
  for_points_impl<Begin>(fn, std::make_index_sequence<End - Begin>{});
}

// ---- deterministic inputs (not counted: built before a CountingScope starts) ----------------

/// A small linear congruential generator: the same inputs on every platform and run.
class Lcg {
public:
  explicit Lcg(std::uint32_t seed) : s_(seed) {}
  /// Uniform in [-1, 1).
  double next() {
    s_ = s_ * 1664525u + 1013904223u;
    return static_cast<double>(s_ >> 8) / 8388608.0 - 1.0;
  }

private:
  std::uint32_t s_;
};

template <int R, int K>
Eigen::Matrix<C, R, K> random_matrix(Lcg& g, double scale = 1.0) {
  Eigen::Matrix<C, R, K> a;
  for (int j = 0; j < K; ++j)
    for (int i = 0; i < R; ++i) a(i, j) = C(scale * g.next());
  return a;
}

/// Symmetric positive definite, dense: diag * I + off * A A^T / r (computed in double).
template <int R>
Eigen::Matrix<C, R, R> random_spd(Lcg& g, double diag, double off) {
  Eigen::Matrix<double, R, R> a;
  for (int j = 0; j < R; ++j)
    for (int i = 0; i < R; ++i) a(i, j) = g.next();
  // Loops rather than Eigen products: the set-up must not add instantiations to the build.
  Eigen::Matrix<C, R, R> s;
  for (int j = 0; j < R; ++j)
    for (int i = 0; i < R; ++i) {
      double v = i == j ? diag : 0.0;
      for (int k = 0; k < R; ++k) v += off / R * a(i, k) * a(j, k);
      s(i, j) = C(v);
    }
  return s;
}

template <int R>
Eigen::Matrix<C, R, R> random_diagonal(Lcg& g, double lo, double hi) {
  Eigen::Matrix<C, R, R> d = Eigen::Matrix<C, R, R>::Zero();
  for (int i = 0; i < R; ++i) d(i, i) = C(lo + (hi - lo) * 0.5 * (g.next() + 1.0));
  return d;
}

/// x' = F x + B u evaluated in double (the user's model is not filter arithmetic, so it must
/// not be counted), with call counters.
template <int N, int P>
struct LinearProcess {
  Eigen::Matrix<double, N, N> F;
  Eigen::Matrix<double, N, P> B;
  Eigen::Matrix<C, N, N> Q;
  mutable int f_calls = 0, jacobian_calls = 0, noise_calls = 0;

  Eigen::Matrix<C, N, 1> f(const Eigen::Matrix<C, N, 1>& x, const Eigen::Matrix<C, P, 1>& u,
                           const C& /*dt*/) const {
    ++f_calls;
    Eigen::Matrix<C, N, 1> out;
    for (int i = 0; i < N; ++i) {
      double v = 0.0;
      for (int k = 0; k < N; ++k) v += F(i, k) * x(k).value();
      for (int k = 0; k < P; ++k) v += B(i, k) * u(k).value();
      out(i) = C(v);
    }
    return out;
  }
  Eigen::Matrix<C, N, N> jacobian(const Eigen::Matrix<C, N, 1>&, const Eigen::Matrix<C, P, 1>&,
                                  const C&) const {
    ++jacobian_calls;
    return F.template cast<C>();
  }
  Eigen::Matrix<C, N, N> noise(const C&) const {
    ++noise_calls;
    return Q;
  }
};

/// z = H x + 0.1 sin(x_0) in double: mildly nonlinear, not counted, with call counters.
template <int M, int N>
struct NonlinearMeasurement {
  static constexpr int rows = M;
  Eigen::Matrix<double, M, N> H;
  Eigen::Matrix<C, M, M> R;
  mutable int h_calls = 0, jacobian_calls = 0, noise_calls = 0;

  Eigen::Matrix<C, M, 1> h(const Eigen::Matrix<C, N, 1>& x) const {
    ++h_calls;
    Eigen::Matrix<C, M, 1> z;
    for (int i = 0; i < M; ++i) {
      double v = i == 0 ? 0.1 * std::sin(x(0).value()) : 0.0;
      for (int k = 0; k < N; ++k) v += H(i, k) * x(k).value();
      z(i) = C(v);
    }
    return z;
  }
  Eigen::Matrix<C, M, N> jacobian(const Eigen::Matrix<C, N, 1>& x) const {
    ++jacobian_calls;
    Eigen::Matrix<double, M, N> J = H;
    J(0, 0) += 0.1 * std::cos(x(0).value());
    return J.template cast<C>();
  }
  Eigen::Matrix<C, M, M> noise() const {
    ++noise_calls;
    return R;
  }
};

// ---- comparison -------------------------------------------------------------------------------

inline std::string describe(const char* what, int n, int m, int p) {
  std::ostringstream s;
  s << what << " at n=" << n << " m=" << m << " p=" << p;
  return s.str();
}

/// The four counted classes equal the formula; no transcendental was called by the filter.
/// A plain function, not a macro: the sweep instantiates each filter step many times, and
/// Catch2's assertions expanded in every instantiation would dominate the build time.
inline void require_counts(const microkf::OperationCounts& counted, const cx::Ops& formula,
                           const std::string& label) {
  INFO(label);
  INFO("counted adds " << counted.adds << " muls " << counted.muls << " divs " << counted.divs
                       << " sqrts " << counted.sqrts << "; formula adds " << formula.adds
                       << " muls " << formula.muls << " divs " << formula.divs << " sqrts "
                       << formula.sqrts);
  CHECK(static_cast<cx::count_t>(counted.adds) == formula.adds);
  CHECK(static_cast<cx::count_t>(counted.muls) == formula.muls);
  CHECK(static_cast<cx::count_t>(counted.divs) == formula.divs);
  CHECK(static_cast<cx::count_t>(counted.sqrts) == formula.sqrts);
  CHECK(counted.transcendentals() == 0u);
}

/// A step that did not succeed would count a different path: the test must stop there.
inline void require_ok(microkf::Status s, const std::string& label) {
  INFO(label);
  REQUIRE(s == microkf::Status::ok);
}

} // namespace complexity_test
