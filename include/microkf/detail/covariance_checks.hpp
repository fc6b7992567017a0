// Checks on a step's result (x, P) before a filter commits it.
//
// A covariance has a non-negative diagonal. Only S is factorised during an update, so an
// indefinite P0, Q or R, or round-off in P + W K^T - K U^T (the expanded Joseph form) and in the
// UKF's P - K S K^T, can produce a negative variance that no factorisation notices. Every filter
// step tests the diagonal of the P it is about to store and reports
// Status::not_positive_definite (state unchanged) instead of storing it. N comparisons a step.
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/status.hpp"

#include <Eigen/Core>

#include <type_traits>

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

/// The status of a step's result: Status::invalid_input if x or P holds a NaN or infinity
/// (`lower`: only P's lower triangle is read, as with symmetrisation on), else
/// Status::not_positive_definite if P has a negative variance, else Status::ok.
///
/// On float and double both tests are evaluated in full and decided by one branch. On a
/// 2-state host KF in float the result checks were 7.6 of 33 ns a step (measured by leaving
/// them out); one branch instead of one per test took back 3.4 ns (docs/host_speed.md). The
/// arithmetic is that of the two separate checks (the finiteness reduction and N comparisons),
/// so the operation counts are unchanged.
template <class T, int N>
Status posterior_status(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, N, N>& P,
                        bool lower) noexcept {
  if constexpr (std::is_floating_point_v<T>) {
    const bool finite = lower ? all_finite_lower(x, P) : all_finite(x, P);
    bool non_negative = true;
    for (Eigen::Index i = 0; i < N; ++i) non_negative &= !(P.coeff(i, i) < T(0));
    if (finite & non_negative) return Status::ok;
    return finite ? Status::not_positive_definite : Status::invalid_input;
  } else {
    if (!(lower ? all_finite_lower(x, P) : all_finite(x, P))) return Status::invalid_input;
    if (has_negative_variance(P)) return Status::not_positive_definite;
    return Status::ok;
  }
}

} // namespace detail
} // namespace microkf
