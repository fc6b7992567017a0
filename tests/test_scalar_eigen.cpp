// Eigen matrices of the microkf scalars: exact operation counts over Counted<T>, bit identity
// with the wrapped type, and Fixed matrix arithmetic against element-wise references.
//
// Counts: fixed-size products below Eigen's cache-friendly threshold (8) are coefficient-based:
// each of the r*c coefficients is one dot product of length d, i.e. d multiplications and d-1
// additions, so an (r x d)(d x c) product is r*c*d muls and r*c*(d-1) adds and nothing else.
#include <microkf_test/catch.hpp>

#include "microkf/scalar/eigen.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>

using microkf::Counted;
using microkf::CountingScope;
using microkf::OperationCounts;

namespace {

template <class T, int R, int C>
Eigen::Matrix<T, R, C> filled(double seed) {
  Eigen::Matrix<T, R, C> m;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) m(i, j) = T(std::sin(seed + 1.3 * i + 0.7 * j) * 0.9);
  return m;
}

template <int R, int C>
Eigen::Matrix<double, R, C> unwrap(const Eigen::Matrix<Counted<double>, R, C>& m) {
  Eigen::Matrix<double, R, C> d;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) d(i, j) = m(i, j).value();
  return d;
}

/// Sum of x_k * y_k, k in [start, start + length), in the pairwise order of Eigen's
/// non-vectorised reduction (first half + second half, recursively).
template <class X, class Y>
double pairwise_dot(const X& x, const Y& y, int start, int length) {
  if (length == 1) return x(start) * y(start);
  const int half = length / 2;
  return pairwise_dot(x, y, start, half) + pairwise_dot(x, y, start + half, length - half);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

OperationCounts muls_adds(std::uint64_t muls, std::uint64_t adds) {
  OperationCounts c;
  c.muls = muls;
  c.adds = adds;
  return c;
}

/// (R x D)(D x C) over Counted<double>: exact counts, and the same bits as over double.
template <int R, int D, int C>
void check_product() {
  using CT = Counted<double>;
  const Eigen::Matrix<CT, R, D> a = filled<CT, R, D>(0.1);
  const Eigen::Matrix<CT, D, C> b = filled<CT, D, C>(0.2);
  Eigen::Matrix<CT, R, C> p;
  {
    CountingScope scope;
    p = a * b;
    INFO(R << "x" << D << " times " << D << "x" << C);
    CHECK(scope.counts() == muls_adds(R * C * D, R * C * (D - 1)));
  }
  // Every coefficient is exactly the plain double dot product in Eigen's summation order:
  // the counting wrapper changes no rounding. (Eigen's own double product is vectorised and
  // sums in another order, so it is compared with a tolerance only.)
  const Eigen::Matrix<double, R, D> ad = unwrap(a);
  const Eigen::Matrix<double, D, C> bd = unwrap(b);
  long different = 0;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) {
      const Eigen::Matrix<double, 1, D> row = ad.row(i);
      const Eigen::Matrix<double, D, 1> col = bd.col(j);
      if (!same_bits(p(i, j).value(), pairwise_dot(row, col, 0, D))) ++different;
    }
  CHECK(different == 0);
  CHECK((unwrap(p) - ad * bd).cwiseAbs().maxCoeff() <= 1e-15 * D);
}

} // namespace

TEST_CASE("Eigen 3x3 by 3x3 product over Counted is exactly 27 multiplications and 18 additions",
          "[eigen][counted]") {
  using CT = Counted<double>;
  const auto a = filled<CT, 3, 3>(0.3), b = filled<CT, 3, 3>(0.4);
  CountingScope scope;
  const Eigen::Matrix<CT, 3, 3> p = a * b;
  CHECK(scope.counts().muls == 27);
  CHECK(scope.counts().adds == 18);
  CHECK(scope.counts() == muls_adds(27, 18));  // and nothing else: no hidden scaling or fills
  // Each coefficient is the plain dot product (Eigen sums a0 b0 + (a1 b1 + a2 b2)).
  const double p01 = a(0, 0).value() * b(0, 1).value() +
                     (a(0, 1).value() * b(1, 1).value() + a(0, 2).value() * b(2, 1).value());
  CHECK(p(0, 1).value() == p01);
}

TEST_CASE("Eigen products over Counted count r*c*d muls and r*c*(d-1) adds for every small shape",
          "[eigen][counted]") {
  check_product<1, 1, 1>();
  check_product<1, 3, 1>();   // dot product
  check_product<3, 3, 1>();   // matrix times vector
  check_product<2, 4, 3>();
  check_product<4, 2, 4>();
  check_product<1, 5, 6>();
  check_product<7, 7, 7>();   // largest below the GEMM threshold
}

TEST_CASE("Eigen element-wise expressions and F P F^T over Counted count exactly", "[eigen][counted]") {
  using CT = Counted<double>;
  using M3 = Eigen::Matrix<CT, 3, 3>;
  const M3 a = filled<CT, 3, 3>(0.5), b = filled<CT, 3, 3>(0.6);
  {
    CountingScope scope;
    const M3 s = a + b;
    const M3 d = a - b.transpose();  // a transpose is free
    (void)s;
    (void)d;
    CHECK(scope.counts() == muls_adds(0, 18));
  }
  {
    CountingScope scope;
    const M3 n = -a;
    CHECK(scope.counts().negations == 9);
    CHECK(scope.counts().adds == 0);
    const M3 scaled = a * CT(2.0);
    CHECK(scope.counts().muls == 9);
    (void)n;
    (void)scaled;
  }
  {
    // The covariance prediction F P F^T + Q: two products (54 muls, 36 adds) and 9 adds.
    CountingScope scope;
    const M3 q = b;
    const M3 p = a * b * a.transpose() + q;
    CHECK(scope.counts() == muls_adds(54, 36 + 9));
    const Eigen::Matrix3d plain = unwrap(a) * unwrap(b) * unwrap(a).transpose() + unwrap(q);
    CHECK((unwrap(p) - plain).cwiseAbs().maxCoeff() <= 1e-14);
  }
  {
    // Accumulating products: C += A B costs one more add per coefficient.
    CountingScope scope;
    M3 c = b;
    c.noalias() += a * b;
    CHECK(scope.counts() == muls_adds(27, 18 + 9));
  }
}

TEMPLATE_TEST_CASE("Eigen matrices of Fixed add, multiply and transpose like element-wise Fixed code",
                   "[eigen][fixed]", microkf::q16_16, microkf::q1_31) {
  using T = TestType;
  using M3 = Eigen::Matrix<T, 3, 3>;
  // Entries below 1/3 in magnitude: sums of three products stay inside q1_31.
  M3 a, b;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      a(i, j) = T(0.3 * std::sin(1.0 + i + 2.0 * j));
      b(i, j) = T(0.3 * std::cos(0.5 + 3.0 * i - j));
    }
  microkf::clear_overflow_flag();
  const M3 s = a + b, p = a * b, t = a.transpose(), ptb = a.transpose() * b;
  CHECK(!microkf::overflow_flag());
  long mismatches = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      if (s(i, j) != a(i, j) + b(i, j)) ++mismatches;
      if (t(i, j) != a(j, i)) ++mismatches;
      // Fixed addition is exact without saturation, so the summation order cannot matter.
      if (p(i, j) != a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j)) ++mismatches;
      if (ptb(i, j) != a(0, i) * b(0, j) + a(1, i) * b(1, j) + a(2, i) * b(2, j)) ++mismatches;
    }
  CHECK(mismatches == 0);
  // Eigen's own predicates work on Fixed (they use NumTraits and the ADL abs).
  CHECK(p.isApprox(p));
  CHECK((p - p).isZero());
  CHECK(M3::Identity()(1, 1) == (T::frac_bits == 31 ? T::max() : T(1)));
  // Saturation inside an Eigen expression reaches the flag.
  microkf::clear_overflow_flag();
  const M3 big = M3::Constant(T::max()) + M3::Constant(T::max());
  CHECK(microkf::overflow_flag());
  CHECK(big(2, 2) == T::max());
}

TEST_CASE("Eigen matrices of Counted<q16_16> count like Counted<double> and saturate like q16_16",
          "[eigen][counted][fixed]") {
  using CT = Counted<microkf::q16_16>;
  const auto a = filled<CT, 3, 3>(0.7), b = filled<CT, 3, 3>(0.8);
  CountingScope scope;
  microkf::clear_overflow_flag();
  const Eigen::Matrix<CT, 3, 3> p = a * b;
  CHECK(scope.counts() == muls_adds(27, 18));
  CHECK(!microkf::overflow_flag());
  Eigen::Matrix<microkf::q16_16, 3, 3> pa, pb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      pa(i, j) = a(i, j).value();
      pb(i, j) = b(i, j).value();
    }
  const Eigen::Matrix<microkf::q16_16, 3, 3> plain = pa * pb;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) CHECK(plain(i, j) == p(i, j).value());
  const Eigen::Matrix<CT, 3, 3> huge = Eigen::Matrix<CT, 3, 3>::Constant(CT(30000.0)) * CT(2.0);
  CHECK(microkf::overflow_flag());
  CHECK(huge(0, 0).value() == microkf::q16_16::max());
}
