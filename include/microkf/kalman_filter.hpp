// KalmanFilter<T, N, M, Nu>: the linear Kalman filter (Kalman 1960; Simon, "Optimal State
// Estimation", sec. 5.1) on any microkf scalar.
//
//   predict:  x = F x + B u,            P = F P F^T + Q
//   update:   y = z - H x,  S = H P H^T + R,  K = P H^T S^-1,  x = x + K y,
//             P = (I - K H) P (I - K H)^T + K R K^T   (Joseph form, default)
//
// Predict and update are separate calls; F, B, Q, H, R are passed per call (time-varying
// models), and update is a template on the measurement size, so sensors of different sizes
// update at their own rates. Every step returns a Status; a step that is not Status::ok leaves
// x and P bit-identical. No heap, no exceptions, no virtual calls.
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/covariance_checks.hpp"
#include "microkf/detail/covariance_kernels.hpp"
#include "microkf/detail/hot_step.hpp"
#include "microkf/detail/linear_update.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

namespace microkf {

/// T: scalar (float, double, q16_16, q1_31, Counted<...>). N: states. M: the default
/// measurement size (used for the convenience typedefs; update() accepts any size).
/// Nu: inputs (0: no input). Sizes are compile-time; Eigen::Dynamic is not supported.
template <class T, int N, int M = 1, int Nu = 0>
class KalmanFilter {
  static_assert(N > 0 && M > 0 && Nu >= 0, "compile-time sizes: N > 0, M > 0, Nu >= 0");

public:
  using Scalar = T;
  static constexpr int states = N;
  static constexpr int measurements = M;
  static constexpr int inputs = Nu;

  using State = Eigen::Matrix<T, N, 1>;
  using Covariance = Eigen::Matrix<T, N, N>;
  using Transition = Eigen::Matrix<T, N, N>;
  using ProcessNoise = Eigen::Matrix<T, N, N>;
  using InputMatrix = Eigen::Matrix<T, N, Nu>;
  using Input = Eigen::Matrix<T, Nu, 1>;
  using Measurement = Eigen::Matrix<T, M, 1>;
  using MeasurementMatrix = Eigen::Matrix<T, M, N>;
  using MeasurementNoise = Eigen::Matrix<T, M, M>;
  template <int Mz>
  using Gain = Eigen::Matrix<T, N, Mz>;

  KalmanFilter(const State& x0, const Covariance& P0,
               const FilterOptions& options = FilterOptions{}) noexcept
      : x_(x0), P_(P0) {
    set_options(options);
    store_P(P0);
  }

  const State& x() const noexcept { return x_; }
  const Covariance& P() const noexcept { return P_; }
  void set_x(const State& x) noexcept { x_ = x; }
  void set_P(const Covariance& P) noexcept { store_P(P); }
  void reset(const State& x0, const Covariance& P0) noexcept {
    x_ = x0;
    store_P(P0);
  }

  const FilterOptions& options() const noexcept { return options_; }
  void set_options(const FilterOptions& options) noexcept {
    options_ = options;
    gate_ = detail::gate_threshold_in<T>(options.gate_threshold);
  }

  /// x = F x, P = F P F^T + Q.
  Status predict(const Transition& F, const ProcessNoise& Q) noexcept {
    return detail::hot_step<T>([&] {
      detail::StepOverflowScope<T> scope;
      const State x = detail::kernel_product(F, x_);
      return commit_prediction(scope, x, F, Q);
    });
  }

  /// x = F x + B u, P = F P F^T + Q. Status::invalid_input if u has a NaN or infinity.
  Status predict(const Transition& F, const InputMatrix& B, const Input& u,
                 const ProcessNoise& Q) noexcept {
    return detail::hot_step<T>([&] {
      detail::StepOverflowScope<T> scope;  // NaN/Inf in u reaches x: commit_prediction checks
      State x = detail::kernel_product(F, x_);
      if constexpr (Nu > 0) x.noalias() += detail::kernel_product(B, u);
      return commit_prediction(scope, x, F, Q);
    });
  }

  /// Measurement update with an Mz-row measurement z = H x + v, v ~ N(0, R).
  /// Status::invalid_input: NaN/Inf in z (or a non-finite S or result);
  /// not_positive_definite: S cannot be factorised; rejected_by_gate: NIS above the gate;
  /// saturated: a fixed-point result did not fit.
  template <int Mz>
  UpdateResult<T, Mz> update(const Eigen::Matrix<T, Mz, N>& H, const Eigen::Matrix<T, Mz, Mz>& R,
                             const Eigen::Matrix<T, Mz, 1>& z) noexcept {
    return detail::hot_step<T>([&] { return update_impl<Mz>(H, R, z, nullptr); });
  }

  /// As update(H, R, z), and also returns the gain K. With the sequential option and Mz > 1
  /// the batch gain is never formed: K is then set to zero.
  template <int Mz>
  UpdateResult<T, Mz> update(const Eigen::Matrix<T, Mz, N>& H, const Eigen::Matrix<T, Mz, Mz>& R,
                             const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>& K) noexcept {
    return detail::hot_step<T>([&] { return update_impl<Mz>(H, R, z, &K); });
  }

protected:
  template <int Mz>
  UpdateResult<T, Mz> update_impl(const Eigen::Matrix<T, Mz, N>& H,
                                  const Eigen::Matrix<T, Mz, Mz>& R,
                                  const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>* K) noexcept {
    // A NaN or infinity in z (or H, R) needs no test of its own: it reaches S or the posterior,
    // which linear_update checks (Status::invalid_input); 0 * NaN is NaN.
    Eigen::Matrix<T, Mz, 1> y;
    {
      detail::StepOverflowScope<T> scope;
      y = z;
      y.noalias() -= detail::kernel_product(H, x_);
      if (scope.saturated()) {
        UpdateResult<T, Mz> r;
        r.status = Status::saturated;
        r.innovation = y;
        r.S.setZero();
        r.log_likelihood = detail::log_likelihood_not_computed<T>();
        return r;
      }
    }
    return apply_update<Mz>(H, R, y, K);
  }

  /// The update with the innovation already formed (the EKF's y = z - h(x)).
  template <int Mz>
  UpdateResult<T, Mz> apply_update(const Eigen::Matrix<T, Mz, N>& H,
                                   const Eigen::Matrix<T, Mz, Mz>& R,
                                   const Eigen::Matrix<T, Mz, 1>& y, Gain<Mz>* K) noexcept {
    detail::LinearUpdateOutput<T, N, Mz> out;
    UpdateResult<T, Mz> r =
        detail::linear_update<T, N, Mz>(x_, P_, H, R, y, options_, gate_, out, K);
    if (r.status == Status::ok) {
      x_ = out.x;
      store_P(out.P);
    }
    return r;
  }

  Status commit_prediction(const detail::StepOverflowScope<T>& scope, const State& x, const Transition& F,
                           const ProcessNoise& Q) noexcept {
    Covariance P;
    detail::propagate_covariance<T, N>(F, P_, Q, options_.symmetrize, P);
    if (scope.saturated()) return Status::saturated;
    const Status status = detail::posterior_status<T, N>(x, P, options_.symmetrize);
    if (status != Status::ok) return status;
    x_ = x;
    store_P(P);
    return Status::ok;
  }

  /// Stores a covariance (a step's result, or P0 / set_P): with symmetrisation on, only its
  /// lower triangle is read, and stored mirrored.
  void store_P(const Covariance& P) noexcept {
    if (options_.symmetrize) {
      detail::store_lower_mirrored(P_, P);
    } else {
      P_ = P;
    }
  }


  State x_;
  Covariance P_;
  FilterOptions options_;
  T gate_ = T(0);
};

} // namespace microkf
