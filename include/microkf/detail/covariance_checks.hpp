// Checks on a covariance before a filter commits it.
//
// A covariance has a non-negative diagonal. Only S is factorised during an update, so an
// indefinite P0, Q or R, or round-off in P + W K^T - K U^T (the expanded Joseph form) and in the
// UKF's P - K S K^T, can produce a negative variance that no factorisation notices. Every filter
// step tests the diagonal of the P it is about to store and reports
// Status::not_positive_definite (state unchanged) instead of storing it. N comparisons a step.
#pragma once

#include <Eigen/Core>

namespace microkf {
namespace detail {

template <class Derived>
bool has_negative_variance(const Eigen::MatrixBase<Derived>& P) noexcept {
  using T = typename Derived::Scalar;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (P.coeff(i, i) < T(0)) return true;
  }
  return false;
}

} // namespace detail
} // namespace microkf
