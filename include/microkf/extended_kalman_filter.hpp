// ExtendedKalmanFilter<T, N, M, Nu>: the EKF (Simon, "Optimal State Estimation", sec. 13.2) on
// any microkf scalar. The state, covariance, options, linear predict and linear update are the
// KalmanFilter's; the model-based steps linearise user models:
//
//   predict:  F = df/dx (x, u, dt),  x = f(x, u, dt),  P = F P F^T + Q(dt)
//   update:   H = dh/dx (x),  y = z - h(x),  then the KalmanFilter update with H and R
//
// Models are plain structs taken as template parameters (no virtual calls, no std::function):
//
//   struct Process {            // x_k = f(x_{k-1}, u_k, dt)
//     State f(const State& x, const Input& u, const T& dt) const;
//     Matrix<T,N,N> jacobian(const State& x, const Input& u, const T& dt) const;
//     Matrix<T,N,N> noise(const T& dt) const;                              // Q
//   };
//   struct Sensor {
//     static constexpr int rows = 2;
//     Matrix<T,rows,1> h(const State& x) const;
//     Matrix<T,rows,N> jacobian(const State& x) const;
//     Matrix<T,rows,rows> noise() const;                                    // R
//     // optional: Matrix<T,rows,1> residual(const Matrix<T,rows,1>& z,
//     //                                     const Matrix<T,rows,1>& zhat) const;
//     // (e.g. wrapping an angle difference; default z - zhat, as FilterPy)
//   };
#pragma once

#include "microkf/detail/hot_step.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/kalman_filter.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

#include <type_traits>
#include <utility>

namespace microkf {

namespace detail {

template <class Sensor, class Z, class = void>
struct has_residual : std::false_type {};
template <class Sensor, class Z>
struct has_residual<Sensor, Z,
                    std::void_t<decltype(std::declval<const Sensor&>().residual(
                        std::declval<const Z&>(), std::declval<const Z&>()))>>
    : std::true_type {};

} // namespace detail

template <class T, int N, int M = 1, int Nu = 0>
class ExtendedKalmanFilter : public KalmanFilter<T, N, M, Nu> {
  using Base = KalmanFilter<T, N, M, Nu>;

public:
  using typename Base::Covariance;
  using typename Base::Input;
  using typename Base::State;
  template <int Mz>
  using Gain = typename Base::template Gain<Mz>;

  using Base::Base;
  using Base::predict;
  using Base::update;

  /// Model-based predict. Status::invalid_input for a NaN/Inf in u or dt, or dt <= 0.
  template <class Process>
  Status predict(const Process& process, const Input& u, const T& dt) noexcept {
    return detail::hot_step<T>([&] {
      if (!detail::is_finite(dt) || !(dt > T(0)) || !detail::all_finite(u)) {
        return Status::invalid_input;
      }
      detail::StepOverflowScope<T> scope;
      const Eigen::Matrix<T, N, N> F = process.jacobian(this->x_, u, dt);  // at x_{k-1|k-1}
      const State x = process.f(this->x_, u, dt);
      const Eigen::Matrix<T, N, N> Q = process.noise(dt);
      return this->commit_prediction(scope, x, F, Q);
    });
  }

  /// Model-based predict without input (Nu == 0).
  template <class Process, int Nu_ = Nu, std::enable_if_t<Nu_ == 0, int> = 0>
  Status predict(const Process& process, const T& dt) noexcept {
    return predict(process, Input{}, dt);
  }

  /// Model-based update with sensor h: H = jacobian(x_prior), y = z - h(x_prior) (or
  /// h.residual(z, h(x_prior)) when the sensor defines it), R = h.noise().
  template <class Sensor>
  UpdateResult<T, Sensor::rows> update(const Sensor& sensor,
                                       const Eigen::Matrix<T, Sensor::rows, 1>& z) noexcept {
    return detail::hot_step<T>([&] { return update_model<Sensor>(sensor, z, nullptr); });
  }

  /// As update(sensor, z), also returning the gain (see KalmanFilter::update).
  template <class Sensor>
  UpdateResult<T, Sensor::rows> update(const Sensor& sensor,
                                       const Eigen::Matrix<T, Sensor::rows, 1>& z,
                                       Gain<Sensor::rows>& K) noexcept {
    return detail::hot_step<T>([&] { return update_model<Sensor>(sensor, z, &K); });
  }

private:
  template <class Sensor>
  UpdateResult<T, Sensor::rows> update_model(const Sensor& sensor,
                                             const Eigen::Matrix<T, Sensor::rows, 1>& z,
                                             Gain<Sensor::rows>* K) noexcept {
    constexpr int Mz = Sensor::rows;
    using Z = Eigen::Matrix<T, Mz, 1>;
    UpdateResult<T, Mz> r;
    r.innovation.setZero();
    r.S.setZero();
    r.log_likelihood = detail::log_likelihood_not_computed<T>();
    // A NaN or infinity in z, h(x) or the Jacobian needs no test of its own: it reaches S or
    // the posterior, which linear_update checks (invalid_input), and 0 * NaN is NaN.
    Eigen::Matrix<T, Mz, N> H;
    Eigen::Matrix<T, Mz, Mz> R;
    Z y;
    {
      detail::StepOverflowScope<T> scope;
      H = sensor.jacobian(this->x_);
      R = sensor.noise();
      const Z zhat = sensor.h(this->x_);
      if constexpr (detail::has_residual<Sensor, Z>::value) {
        y = sensor.residual(z, zhat);
      } else {
        y = z - zhat;
      }
      r.innovation = y;
      if (scope.saturated()) {
        r.status = Status::saturated;
        return r;
      }
    }
    return this->template apply_update<Mz>(H, R, y, K);
  }
};

} // namespace microkf
