// A linear model for the equivalences "UKF == KF" and "hybrid filter == KF", usable on every
// scalar: n = 2, m = 2 (correlated R, so the 2 x 2 solve is exercised), p = 1, every value in
// [-1, 1) so that Q1.31 holds it, and F without a 1 (Q1.31 has none).
//
// In exact arithmetic the unscented transform of a linear map is exact (mean and covariance
// of F chi + B u are F x + B u and F P F^T; Julier & Uhlmann 1997), so the UKF and the KF compute
// the same x and P at every step; P - K S K^T equals the Joseph form for the optimal gain. What
// separates them is rounding only.
//
// Tolerance (derived, per scalar): each element of x and P passes, per predict + update cycle
// and summed over the two filters, through at most L = 100 rounded operations (UKF: Cholesky 3,
// sqrt(n + lambda) scaling 2, sigma point 1, f 3, mean 5, residual 1, covariance 10 + Q, h 3,
// z mean 5, S 10, Pxz 10, solve 8, K 4, x 3, P 6; KF: F P F^T + Q 8, H P H^T + R 8, solve 8,
// Joseph form 16, x 4), each off by at most u = the rounding unit at magnitude 1 (every value of
// the model is below 1): 2^-53 double, 2^-24 float, half an lsb for fixed point. On fixed point,
// where the error is absolute, the gain divides it by S (K = Pxz S^-1): an absolute error L u in
// K's inputs becomes L u / lambda_min(S) in K, which reaches x multiplied by |y| and P by
// 2 |Pxz| (x + K y, P - K S K^T with S K^T = Pxz^T). An error of an earlier cycle reaches the present through the closed-loop
// matrices A_k = (I - K_k H) F of the filter (the error dynamics of a Kalman filter), taken from
// a double run and applied componentwise, |A_k| (see tolerance()):
//     e_x = L u (1 + A max|y|),  e_P = L u (1 + 2 A max|Pxz|),
//     A = 0 (floating: relative errors are not amplified by a division) or 1 / lambda_min(S).
#pragma once

#include <microkf/scalar/traits.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace ukf_linear {

struct Model {
  Eigen::Matrix2d F, Q, H, R, P0;
  Eigen::Vector2d B, x0;
  std::vector<double> u;
  std::vector<Eigen::Vector2d> z;
};

/// The model and 40 steps of inputs and measurements (a fixed pseudo-random sequence).
inline Model model() {
  Model m;
  m.F << 0.875, -0.0625, 0.0, 0.9375;
  m.B << 0.0625, 0.0;
  m.Q << 1e-4, 0.0, 0.0, 4e-5;
  m.H << 0.5, 0.25, 0.125, -0.5;
  m.R << 0.01, 0.002, 0.002, 0.02;
  m.x0 << 0.1, -0.05;
  m.P0 << 0.04, 0.005, 0.005, 0.02;
  std::uint32_t state = 12345u;
  auto uniform = [&state] {  // LCG (Numerical Recipes), in [-1, 1)
    state = 1664525u * state + 1013904223u;
    return static_cast<double>(state) / 2147483648.0 - 1.0;
  };
  Eigen::Vector2d x(0.12, -0.04);
  for (int k = 0; k < 40; ++k) {
    const double u = 0.5 * uniform();
    x = m.F * x + m.B * u + Eigen::Vector2d(0.01 * uniform(), 0.006 * uniform());
    m.u.push_back(u);
    m.z.push_back(m.H * x + Eigen::Vector2d(0.1 * uniform(), 0.14 * uniform()));
  }
  return m;
}

/// Alpha = 1, beta = 0, kappa = 1: lambda = 1, weights 1/3 and 1/6 (all representable in Q1.31).
constexpr double alpha = 1.0, beta = 0.0, kappa = 1.0;

template <class T>
Eigen::Matrix<T, 2, 2> m2(const Eigen::Matrix2d& a) {
  Eigen::Matrix<T, 2, 2> out;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) out(i, j) = T(a(i, j));
  return out;
}
template <class T>
Eigen::Matrix<T, 2, 1> v2(const Eigen::Vector2d& a) {
  return Eigen::Matrix<T, 2, 1>(T(a(0)), T(a(1)));
}

/// The tolerance above, from a double KF run of the model: the per-cycle error e = L u A is
/// propagated componentwise through the closed loop A_k = (I - K_k H) F of that run,
/// E_k = |A_k| E_{k-1} + e (x) and E_k = |A_k| E_{k-1} |A_k|^T + e (P); the largest E_k.
template <class T>
double tolerance() {
  const Model m = model();
  Eigen::Vector2d x = m.x0;
  Eigen::Matrix2d P = m.P0;
  double s_min = 1e300, y_max = 0, pxz_max = 0;
  std::vector<Eigen::Matrix2d> loop;
  for (std::size_t k = 0; k < m.z.size(); ++k) {
    x = m.F * x + m.B * m.u[k];
    P = m.F * P * m.F.transpose() + m.Q;
    const Eigen::Matrix2d S = m.H * P * m.H.transpose() + m.R;
    s_min = std::min(s_min, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(S).eigenvalues()(0));
    const Eigen::Matrix2d K = P * m.H.transpose() * S.inverse();
    const Eigen::Vector2d y = m.z[k] - m.H * x;
    y_max = std::max(y_max, y.cwiseAbs().maxCoeff());
    pxz_max = std::max(pxz_max, (P * m.H.transpose()).cwiseAbs().maxCoeff());
    x += K * y;
    P = (Eigen::Matrix2d::Identity() - K * m.H) * P;
    loop.push_back(((Eigen::Matrix2d::Identity() - K * m.H) * m.F).cwiseAbs());
  }
  constexpr double L = 100;
  double e_x = 0, e_P = 0;
  if constexpr (microkf::is_floating_point_v<T>) {
    using U = typename microkf::ScalarTraits<T>::underlying;
    e_x = e_P = L * (std::numeric_limits<U>::epsilon() / 2);
  } else {
    const double Lu = L * (microkf::ScalarTraits<T>::resolution() / 2);
    e_x = Lu * (1 + y_max / s_min);
    e_P = Lu * (1 + 2 * pxz_max / s_min);
  }
  Eigen::Vector2d ex = Eigen::Vector2d::Zero();
  Eigen::Matrix2d eP = Eigen::Matrix2d::Zero();
  double worst = 0;
  for (const Eigen::Matrix2d& A : loop) {
    ex = A * ex + Eigen::Vector2d::Constant(e_x);
    eP = A * eP * A.transpose() + Eigen::Matrix2d::Constant(e_P);
    worst = std::max({worst, ex.maxCoeff(), eP.maxCoeff()});
  }
  return worst;
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, double>) return "double";
  else if constexpr (std::is_same_v<T, float>) return "float";
  else if constexpr (microkf::is_fixed_point_v<T>) return sizeof(T) == 4 && microkf::ScalarTraits<T>::resolution() < 1e-9 ? "q1_31" : "q16_16";
  else return "Counted<double>";
}

template <class A, class B>
double max_abs_diff(const A& a, const B& b) {
  double d = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      d = std::max(d, std::abs(microkf::to_double(a(i, j)) - microkf::to_double(b(i, j))));
  return d;
}

} // namespace ukf_linear
