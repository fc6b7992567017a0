// Per-step error bounds for replaying a reference run on float and fixed point, derived from the
// scalar's resolution and the conditioning of the run (not fitted to the results).
//
// First-order error analysis (Higham, "Accuracy and Stability of Numerical Algorithms",
// sec. 3.1), applied to one filter step and propagated through the filter's error dynamics:
//
// Local error of step j, in the filter's units. Every entry of x, P, S, K is a sum of at most
// n + m products and passes through at most c = 2 (n + m) roundings. One rounding of a value v
// costs rho(v) = u |v| on a floating type (u = eps / 2) and rho = 2^-F / 2 absolutely on fixed
// point. The model matrices are stored in the format: their actual quantisation errors
// qF = max|T(F) - F| (and qB, qQ, qR, qH, qz likewise; e.g. 1.0 saturates to 1 - 2^-31 in Q1.31,
// 1e-6 rounds to 0 in Q16.16) enter as input errors. With magnitudes of the step (X = max|x|,
// P = max|P|, ...):
//   e_P(j) = c rho(P) + 2 n qF |F| P + qQ + m^2 K^2 qR
//   e_S(j) = n^2 H^2 dP_prior(j) + c rho(S) + qR + 2 n qH H P
//   e_K(j) = c rho(K) + (n H dP_prior(j) + K e_S(j)) / s_min(j)     (K = P H^T S^-1)
//   e_y(j) = c rho(Z) + qz + n H dx_prior(j) + n qH X
//   e_x(j) = c rho(X) + n qF X + p qB U + K (c rho(Z) + qz + n qH X) + e_K(j) |y|
// where s_min(j) is the smallest eigenvalue of S_j: the division by S amplifies errors by
// 1 / s_min, which is where a badly scaled problem loses the format's resolution.
//
// Propagation. An error in x is carried to later steps by the closed-loop matrix
// Phi_k = (I - K_k H_k) F (F without an update), an error in P by Phi_k (.) Phi_k^T, so the
// accumulated bounds are
//   dx(k) = sum_{j<=k} ||Phi_k ... Phi_(j+1)||_inf e_x(j),   dP(k) = sum_j ||...||_inf^2 e_P(j)
// computed with the reference's own gains (the stability margin of this very run).
#pragma once

#include <microkf_test/kf_replay.hpp>

#include <microkf/scalar/traits.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace microkf_test {

inline double inf_norm(const Eigen::MatrixXd& a) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    double s = 0.0;
    for (Eigen::Index j = 0; j < a.cols(); ++j) s += std::fabs(a(i, j));
    m = std::max(m, s);
  }
  return m;
}

/// max|T(v * scale) - v * scale| over a matrix: the quantisation error of storing it in T.
template <class T>
double quantisation_error(const Eigen::MatrixXd& m, double scale = 1.0) {
  double q = 0.0;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      const double v = m(i, j) * scale;
      q = std::max(q, std::fabs(microkf::to_double(T(v)) - v));
    }
  }
  return q;
}

struct DerivedBounds {
  std::vector<StepBound> steps;
  double rho_abs = 0.0;  // one rounding at magnitude 1
  double G_x = 0.0;      // max_k sum_j ||Phi_k ... Phi_(j+1)||: error amplification of the run
  double s_min = 0.0;
  std::string explain() const {
    std::ostringstream o;
    double bx = 0, bP = 0;
    for (const StepBound& b : steps) {
      bx = std::max(bx, b.x_post);
      bP = std::max(bP, b.P_post);
    }
    o << "derived bounds (filter units): max dx " << bx << ", max dP " << bP << "; G_x " << G_x
      << ", min s_min " << s_min;
    return o.str();
  }
};

/// H_k: the (linearised) measurement matrix of each step in the original units. The state is
/// scaled by a and the measurement by D (see ScaledStep); the closed loop Phi is invariant.
/// h_error, H_error: absolute error of evaluating a nonlinear h(x) and its Jacobian in T (filter
/// units), added to qz and qH (0 for a linear model, whose H is quantised exactly as stored).
template <class T>
DerivedBounds derive_bounds(const OracleCase& c, const std::vector<Eigen::MatrixXd>& H_k, double a,
                            const Eigen::MatrixXd& D, double h_error = 0.0, double H_error = 0.0) {
  const int n = c.n, m = c.m, p = c.p;
  const double cops = 2.0 * (n + m);
  const bool fixed = microkf::is_fixed_point_v<T>;
  const double res = microkf::ScalarTraits<T>::resolution();
  auto rho = [&](double v) { return fixed ? 0.5 * res : 0.5 * res * v; };
  const Eigen::MatrixXd F = *c.F;
  const double Fm = max_abs(F), Fn = inf_norm(F), qF = quantisation_error<T>(F);
  const double qQ = quantisation_error<T>(c.Q, a * a);
  const double qR = quantisation_error<T>(D * c.R * D);
  const double qB = c.B ? quantisation_error<T>(*c.B, a) : 0.0;
  DerivedBounds out;
  out.rho_abs = rho(1.0);
  out.s_min = INFINITY;
  std::vector<Eigen::MatrixXd> Phi;
  std::vector<double> e_x, e_P;
  const std::size_t steps = c.steps.size();
  out.steps.resize(steps);
  auto accumulated = [&](const std::vector<double>& e, std::size_t k, bool squared) {
    // sum_{j<=k} ||Phi_k ... Phi_(j+1)|| e(j); Phi[j] is step j's closed loop.
    double s = e[k];
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n);
    for (std::size_t j = k; j > 0; --j) {
      M = M * Phi[j];
      const double nm = inf_norm(M);
      s += (squared ? nm * nm : nm) * e[j - 1];
    }
    return s;
  };
  auto amplification = [&](std::size_t k) {
    double s = 1.0;
    Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n);
    for (std::size_t j = k; j > 0; --j) {
      M = M * Phi[j];
      s += inf_norm(M);
    }
    return s;
  };
  double dx_prev = 0.0, dP_prev = 0.0;  // accumulated bounds after step k - 1
  for (std::size_t k = 0; k < steps; ++k) {
    const OracleStep& s = c.steps[k];
    const ScaledStep ref(s, a, D);
    const double X = std::max(max_abs(ref.x_prior), max_abs(ref.x_post));
    const double P = std::max(max_abs(ref.P_prior), max_abs(ref.P_post));
    const double U = s.u ? max_abs(*s.u) : 0.0;
    StepBound& b = out.steps[k];
    // Predict: x = F x + B u, P = F P F^T + Q.
    const double ex_pred = cops * rho(X) + n * qF * X + p * qB * U;
    const double eP_pred = cops * rho(P) + 2.0 * n * qF * Fm * P + qQ;
    b.x_prior = Fn * dx_prev + ex_pred;
    b.P_prior = Fn * Fn * dP_prev + eP_pred;
    double ex = ex_pred, eP = eP_pred;
    if (s.z) {
      const Eigen::MatrixXd Hs = D * H_k[k] / a;
      const double Hm = max_abs(Hs), qH = quantisation_error<T>(Hs) + H_error;
      const double K = max_abs(ref.K), S = max_abs(ref.S), Y = max_abs(ref.y);
      const double Z = std::max(max_abs(ref.z), max_abs(ref.z - ref.y));
      const double qz = quantisation_error<T>(ref.z) + h_error;
      const double smin = min_eigenvalue(ref.S);
      out.s_min = std::min(out.s_min, smin);
      b.S = n * n * Hm * Hm * b.P_prior + cops * rho(S) + qR + 2.0 * n * qH * Hm * P;
      b.K = cops * rho(K) + (n * Hm * b.P_prior + K * b.S) / smin;
      b.y = cops * rho(Z) + qz + n * Hm * b.x_prior + n * qH * X;
      ex += K * (cops * rho(Z) + qz + n * qH * X) + b.K * Y;
      eP += m * m * K * K * qR;
      Phi.push_back((Eigen::MatrixXd::Identity(n, n) - s.K * H_k[k]) * F);
    } else {
      Phi.push_back(F);
    }
    e_x.push_back(ex);
    e_P.push_back(eP);
    b.x_post = accumulated(e_x, k, false);
    b.P_post = accumulated(e_P, k, true);
    dx_prev = b.x_post;
    dP_prev = b.P_post;
    out.G_x = std::max(out.G_x, amplification(k));
  }
  return out;
}

} // namespace microkf_test
