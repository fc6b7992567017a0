// What every measurement update returns: its status and the innovation statistics.
//
// The same type is returned by the KF, EKF, UKF and steady-state filter, so a caller (a gate in
// user code, a logger, a consistency monitor) handles every filter alike.
#pragma once

#include "microkf/status.hpp"

#include <Eigen/Core>

namespace microkf {

/// Result of an update with an M-row measurement.
///
/// The innovation and S are filled whenever they could be computed, also when the step is
/// rejected (so a caller can log why a gate fired); on Status::invalid_input they hold what was
/// computed before the problem was found (zero if nothing was). x and P of the filter are only
/// changed when status == Status::ok.
template <class T, int M>
struct UpdateResult {
  Status status = Status::invalid_input;
  Eigen::Matrix<T, M, 1> innovation;   ///< y = z - h(x_prior)
  Eigen::Matrix<T, M, M> S;            ///< innovation covariance H P H^T + R (or its UKF analogue)
  T nis = T(0);                        ///< normalised innovation squared y^T S^-1 y
  /// ln N(y; 0, S) = -1/2 (m ln 2 pi + ln det S + y^T S^-1 y). Floating types only, and only
  /// when FilterOptions::compute_log_likelihood is set; otherwise NaN on floating types (not
  /// computed) and T(0) on fixed point.
  T log_likelihood = T(0);

  bool ok() const noexcept { return status == Status::ok; }
};

} // namespace microkf
