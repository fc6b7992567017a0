// Gaussian log-likelihood of an innovation, from the pivots of S = L D L^T.
#pragma once

#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <type_traits>

namespace microkf {
namespace detail {

/// ln N(y; 0, S) = -1/2 (m ln 2 pi + ln det S + y^T S^-1 y), with ln det S = sum ln D_i
/// (the D_i are the pivots of the LDL^T factor, or the sequential innovation variances).
/// Floating types only; fixed point returns T(0) (the logarithm of a Q-format pivot is not
/// worth its cost on a microcontroller, and a Q1.31 result would not fit).
template <class T, int M>
T gaussian_log_likelihood(const Eigen::Matrix<T, M, 1>& pivots, const T& nis) noexcept {
  constexpr double ln_2pi = 1.8378770664093454835606594728112;
  if constexpr (is_fixed_point_v<T>) {
    (void)pivots;
    (void)nis;
    return T(0);
  } else if constexpr (std::is_floating_point_v<T>) {
    using std::log;
    T log_det = T(0);
    for (Eigen::Index i = 0; i < pivots.rows(); ++i) log_det += log(pivots.coeff(i));
    return T(-0.5) * (T(static_cast<double>(pivots.rows()) * ln_2pi) + log_det + nis);
  } else {
    // A wrapper such as Counted<double>: statistics are not part of the counted filter
    // arithmetic, so evaluate in double.
    double log_det = 0.0;
    for (Eigen::Index i = 0; i < pivots.rows(); ++i) log_det += std::log(to_double(pivots.coeff(i)));
    return T(-0.5 * (static_cast<double>(pivots.rows()) * ln_2pi + log_det + to_double(nis)));
  }
}

/// The value UpdateResult::log_likelihood holds when it was not computed: NaN on floating
/// types (so it cannot be mistaken for a likelihood), T(0) on fixed point.
template <class T>
T log_likelihood_not_computed() noexcept {
  if constexpr (is_fixed_point_v<T>) {
    return T(0);
  } else {
    return T(std::numeric_limits<double>::quiet_NaN());
  }
}

} // namespace detail
} // namespace microkf
