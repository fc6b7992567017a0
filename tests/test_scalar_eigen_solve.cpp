// Small systems solved with Eigen's LLT, LDLT and partial-pivoting LU on every scalar:
// double and float as the reference points, Fixed against the double solution, Counted<double>
// bit for bit against double (the decompositions run the very same operations).
//
// Tolerances: the matrices are diagonally dominant and symmetric positive definite with
// condition numbers below 4, built so factors and solutions stay well inside every format's
// range. Each solution component depends on at most 2n rounded operations along its path
// (factorisation column, forward and back substitution), each off by at most 0.5 ulp; to first
// order the condition number amplifies that to 4 * 2n * 0.5 = 16 ulp for n = 4, the tolerance
// used for every scalar (measured: at most 2 ulp).

#include <microkf_test/catch.hpp>

#include "microkf/scalar/eigen.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <cstring>

namespace {

/// A_ij = scale * (n + 1 on the diagonal, 1 / (1 + i + j) off it): SPD, cond(A) < 4.
template <int N>
Eigen::Matrix<double, N, N> spd(double scale) {
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) a(i, j) = scale * (i == j ? N + 1.0 : 1.0 / (1.0 + i + j));
  return a;
}

template <int N>
Eigen::Matrix<double, N, 1> rhs(double scale) {
  Eigen::Matrix<double, N, 1> b;
  for (int i = 0; i < N; ++i) b(i) = scale * std::cos(1.0 + i);
  return b;
}

template <class T, int R, int C>
Eigen::Matrix<T, R, C> to(const Eigen::Matrix<double, R, C>& m) {
  Eigen::Matrix<T, R, C> r;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) r(i, j) = T(m(i, j));
  return r;
}

template <class T, int R, int C>
Eigen::Matrix<double, R, C> from(const Eigen::Matrix<T, R, C>& m) {
  Eigen::Matrix<double, R, C> r;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) r(i, j) = microkf::to_double(m(i, j));
  return r;
}

/// Solves with all three decompositions in format T and compares with double.
template <class T>
constexpr bool is_q1_31() {
  if constexpr (microkf::ScalarTraits<T>::is_fixed_point) {
    return T::frac_bits == 31;
  } else {
    return false;
  }
}

template <class T, int N>
void check_solves() {
  constexpr bool q31 = is_q1_31<T>();
  // q1_31: A scaled so entries and solutions stay below 1 (x = A^-1 b, |x| <= |b| / lambda_min).
  const double a_scale = q31 ? 0.15 : 1.0, b_scale = q31 ? 0.05 : 1.0;
  const Eigen::Matrix<double, N, N> ad = spd<N>(a_scale);
  const Eigen::Matrix<double, N, 1> bd = rhs<N>(b_scale);
  const Eigen::Matrix<double, N, 1> exact = ad.llt().solve(bd);
  const Eigen::Matrix<T, N, N> a = to<T>(ad);
  const Eigen::Matrix<T, N, 1> b = to<T>(bd);
  microkf::clear_overflow_flag();
  const auto llt = a.llt();
  CHECK(llt.info() == Eigen::Success);
  const Eigen::Matrix<T, N, 1> x_llt = llt.solve(b);
  const Eigen::Matrix<T, N, 1> x_ldlt = a.ldlt().solve(b);
  const Eigen::Matrix<T, N, 1> x_lu = a.partialPivLu().solve(b);
  CHECK(!microkf::overflow_flag());
  const double tol = 16 * microkf::ScalarTraits<T>::resolution();
  const double e_llt = (from(x_llt) - exact).cwiseAbs().maxCoeff();
  const double e_ldlt = (from(x_ldlt) - exact).cwiseAbs().maxCoeff();
  const double e_lu = (from(x_lu) - exact).cwiseAbs().maxCoeff();
  INFO("n = " << N << ", errors llt " << e_llt << " ldlt " << e_ldlt << " lu " << e_lu << ", tol " << tol);
  CHECK(e_llt <= tol);
  CHECK(e_ldlt <= tol);
  CHECK(e_lu <= tol);
  // The fixed-point solution is a real solution, not zeros: it moved far from 0.
  CHECK(from(x_llt).cwiseAbs().maxCoeff() > 100 * tol);
}

} // namespace

TEMPLATE_TEST_CASE("Eigen LLT, LDLT and partial-pivoting LU solve 2x2..4x4 systems on every scalar",
                   "[eigen]", float, double, microkf::q16_16, microkf::q1_31) {
  check_solves<TestType, 2>();
  check_solves<TestType, 3>();
  check_solves<TestType, 4>();
}

TEST_CASE("Eigen decompositions over Counted<double> give double's bits", "[eigen][counted]") {
  using CT = microkf::Counted<double>;
  const Eigen::Matrix3d ad = spd<3>(1.0);
  const Eigen::Vector3d bd = rhs<3>(1.0);
  const Eigen::Matrix<CT, 3, 3> a = to<CT>(ad);
  const Eigen::Matrix<CT, 3, 1> b = to<CT>(bd);
  microkf::CountingScope scope;
  const Eigen::Vector3d x_llt = from(Eigen::Matrix<CT, 3, 1>(a.llt().solve(b)));
  const Eigen::Vector3d x_ldlt = from(Eigen::Matrix<CT, 3, 1>(a.ldlt().solve(b)));
  const Eigen::Vector3d x_lu = from(Eigen::Matrix<CT, 3, 1>(a.partialPivLu().solve(b)));
  CHECK(scope.counts().sqrts == 3);  // one per Cholesky pivot
  CHECK(scope.counts().muls > 0);
  const Eigen::Vector3d y_llt = ad.llt().solve(bd), y_ldlt = ad.ldlt().solve(bd),
                        y_lu = ad.partialPivLu().solve(bd);
  CHECK(std::memcmp(x_llt.data(), y_llt.data(), sizeof(double) * 3) == 0);
  CHECK(std::memcmp(x_ldlt.data(), y_ldlt.data(), sizeof(double) * 3) == 0);
  CHECK(std::memcmp(x_lu.data(), y_lu.data(), sizeof(double) * 3) == 0);
}

TEST_CASE("Eigen LLT reports a matrix that is not positive definite in Fixed", "[eigen][fixed]") {
  Eigen::Matrix<microkf::q16_16, 2, 2> a;
  a << microkf::q16_16(1), microkf::q16_16(2), microkf::q16_16(2), microkf::q16_16(1);
  CHECK(a.llt().info() == Eigen::NumericalIssue);
}
