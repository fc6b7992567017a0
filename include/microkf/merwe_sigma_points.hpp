// Van der Merwe's scaled sigma points: the parameters (alpha, beta, kappa) and the weights they
// give an N-state unscented transform.
//
// R. van der Merwe, "Sigma-Point Kalman Filters for Probabilistic Inference in Dynamic
// State-Space Models", PhD thesis, OGI 2004, eqs. 3.84-3.86; S. Julier, "The scaled unscented
// transformation", ACC 2002. With n states and
//     lambda = alpha^2 (n + kappa) - n,
// the 2n + 1 points are chi_0 = x, chi_{1+i} = x + [sqrt((n + lambda) P)]_i,
// chi_{1+n+i} = x - [sqrt((n + lambda) P)]_i (the square root's i-th column), weighted by
//     Wm_0 = lambda / (n + lambda),  Wc_0 = lambda / (n + lambda) + (1 - alpha^2 + beta),
//     Wm_i = Wc_i = 1 / (2 (n + lambda))                                  for i = 1 .. 2n.
//
// The parameters are doubles, not T: they are set-up constants (beta = 2 does not even exist in
// Q1.31), and the weights are formed once in double and then rounded to T. For a double filter
// the weights are computed in exactly FilterPy's (MerweScaledSigmaPoints) order of operations,
// so they equal FilterPy's bit for bit; a caller who holds FilterPy's own Wm and Wc can still
// pass them to UnscentedKalmanFilter::set_weights().
#pragma once

#include <Eigen/Core>

namespace microkf {

/// The weights of a (2N + 1)-point unscented transform, in sigma-point order.
template <class T, int N>
struct SigmaWeights {
  static constexpr int count = 2 * N + 1;
  Eigen::Matrix<T, count, 1> mean;        ///< Wm: weights of the weighted mean
  Eigen::Matrix<T, count, 1> covariance;  ///< Wc: weights of the weighted covariance
};

/// Scaled sigma points (alpha, beta, kappa). Aggregate: `MerweSigmaPoints<T>{0.1, 2.0, -1.0}`.
///
/// alpha (0 < alpha <= 1) sets the spread of the points around the mean, beta = 2 is optimal for
/// Gaussian priors, kappa is the secondary scaling (FilterPy's examples use 3 - n). Small alpha
/// gives a large negative Wm_0 (alpha = 0.1, n = 4: Wm_0 = -132.3), which amplifies round-off in
/// the weighted sums; on fixed point prefer alpha = 1 (all weights in [0, 1]).
template <class T>
struct MerweSigmaPoints {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 0.0;

  /// lambda = alpha^2 (n + kappa) - n. alpha^2 as a product: equal to Python's alpha**2 for
  /// every alpha tried, and it keeps pow() out of firmware.
  template <int N>
  constexpr double lambda() const noexcept {
    return alpha * alpha * (static_cast<double>(N) + kappa) - static_cast<double>(N);
  }

  /// n + lambda, formed as FilterPy forms it ((lambda + n), not alpha^2 (n + kappa)): the factor
  /// of P inside the square root.
  template <int N>
  constexpr double scale() const noexcept {
    return lambda<N>() + static_cast<double>(N);
  }

  /// The weights, computed in double in FilterPy's order and rounded once to T.
  template <int N>
  SigmaWeights<T, N> weights() const {
    const double n = static_cast<double>(N);
    const double lam = lambda<N>();
    const double c = 0.5 / (n + lam);
    const double wm0 = lam / (n + lam);
    const double wc0 = lam / (n + lam) + (1.0 - alpha * alpha + beta);
    SigmaWeights<T, N> w;
    w.mean(0) = T(wm0);
    w.covariance(0) = T(wc0);
    for (int i = 1; i < SigmaWeights<T, N>::count; ++i) {
      w.mean(i) = T(c);
      w.covariance(i) = T(c);
    }
    return w;
  }
};

} // namespace microkf
