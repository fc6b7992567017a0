// SteadyStateKalmanFilter<T, N, M, Nu>: the constant-gain Kalman filter for a time-invariant
// model (Simon, "Optimal State Estimation", sec. 7.3). The gain is computed once at set-up by
// iterating the Riccati recursion with the KalmanFilter's own kernels until the prior
// covariance stops changing; each step then costs only
//   predict:  x = F x + B u
//   update:   y = z - H x,  x = x + K_inf y
// with no covariance arithmetic and no division (the NIS uses the stored factor of S_inf).
// For a detectable and stabilisable model the KalmanFilter converges to this filter.
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/ldlt.hpp"
#include "microkf/detail/linear_update.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/kalman_filter.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

namespace microkf {

template <class T, int N, int M = 1, int Nu = 0>
class SteadyStateKalmanFilter {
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
  using Gain = Eigen::Matrix<T, N, M>;

  /// Computes the steady-state gain for x_k = F x_{k-1} + B u_k + w, z = H x + v, w ~ N(0, Q),
  /// v ~ N(0, R): starting from P0, it runs predict (P = F P F^T + Q) and update (Joseph form,
  /// with `options`) until the prior covariance changes by at most tolerance * max|P| between
  /// iterations (and by at most 4 resolution steps on fixed point, whose iteration can settle
  /// into a one-LSB cycle instead of a point). Status::ok on convergence; the failing step's
  /// status if a step fails; Status::invalid_input if the recursion does not converge within
  /// max_iterations (a model without a steady state, e.g. an undetectable unstable mode).
  /// Until a design succeeds, predict and update return Status::invalid_input.
  Status design(const Transition& F, const InputMatrix& B, const MeasurementMatrix& H,
                const ProcessNoise& Q, const MeasurementNoise& R, const Covariance& P0,
                int max_iterations = 10000, double tolerance = 1e-13,
                const FilterOptions& options = FilterOptions{}) noexcept {
    designed_ = false;
    iterations_ = 0;
    F_ = F;
    B_ = B;
    H_ = H;
    gate_ = detail::gate_threshold_in<T>(options.gate_threshold);
    gate_enabled_ = options.gate_threshold > 0.0;
    FilterOptions design_options = options;
    design_options.gate_threshold = 0.0;
    design_options.compute_log_likelihood = false;
    KalmanFilter<T, N, M, Nu> kf(State::Zero(), P0, design_options);
    Covariance previous = P0;
    const double floor = is_fixed_point_v<T> ? 4.0 * ScalarTraits<T>::resolution() : 0.0;
    for (int i = 1; i <= max_iterations; ++i) {
      const Status ps = kf.predict(F, Q);
      if (ps != Status::ok) return ps;
      double change = 0.0, scale = 0.0;
      for (Eigen::Index r = 0; r < N; ++r) {
        for (Eigen::Index c = 0; c < N; ++c) {
          const double p = to_double(kf.P().coeff(r, c));
          const double d = p - to_double(previous.coeff(r, c));
          change = change > (d < 0 ? -d : d) ? change : (d < 0 ? -d : d);
          scale = scale > (p < 0 ? -p : p) ? scale : (p < 0 ? -p : p);
        }
      }
      previous = kf.P();
      // z = H x: a zero innovation, so x stays 0 and only the covariance moves.
      const Measurement z = H * kf.x();
      const UpdateResult<T, M> r = kf.update(H, R, z, K_);
      if (r.status != Status::ok) return r.status;
      iterations_ = i;
      if (i > 1 && change <= tolerance * scale + floor) {
        P_prior_ = previous;
        P_post_ = kf.P();
        S_ = r.S;
        if (factor_.compute(S_) != Status::ok) return Status::not_positive_definite;
        designed_ = true;
        return Status::ok;
      }
    }
    return Status::invalid_input;
  }

  /// As design(F, B, H, Q, R, P0, ...) without input.
  template <int Nu_ = Nu, std::enable_if_t<Nu_ == 0, int> = 0>
  Status design(const Transition& F, const MeasurementMatrix& H, const ProcessNoise& Q,
                const MeasurementNoise& R, const Covariance& P0, int max_iterations = 10000,
                double tolerance = 1e-13, const FilterOptions& options = FilterOptions{}) noexcept {
    return design(F, InputMatrix{}, H, Q, R, P0, max_iterations, tolerance, options);
  }

  bool designed() const noexcept { return designed_; }
  int iterations() const noexcept { return iterations_; }
  const Gain& K() const noexcept { return K_; }
  const Covariance& P_prior() const noexcept { return P_prior_; }
  const Covariance& P_posterior() const noexcept { return P_post_; }
  const State& x() const noexcept { return x_; }
  void set_x(const State& x) noexcept { x_ = x; }

  /// x = F x (+ B u). Status::invalid_input before a design or on a non-finite result.
  Status predict(const Input& u) noexcept {
    if (!designed_) return Status::invalid_input;
    detail::StepOverflowScope<T> scope;
    State x = F_ * x_;
    if constexpr (Nu > 0) x.noalias() += B_ * u;
    if (scope.saturated()) return Status::saturated;
    if (!detail::all_finite(x)) return Status::invalid_input;
    x_ = x;
    return Status::ok;
  }
  template <int Nu_ = Nu, std::enable_if_t<Nu_ == 0, int> = 0>
  Status predict() noexcept {
    return predict(Input{});
  }

  /// x = x + K_inf (z - H x). S is the constant S_inf; the NIS uses its stored factor.
  UpdateResult<T, M> update(const Measurement& z) noexcept {
    UpdateResult<T, M> r;
    r.S = S_;
    r.log_likelihood = detail::log_likelihood_not_computed<T>();
    r.innovation.setZero();
    if (!designed_) {
      r.status = Status::invalid_input;
      return r;
    }
    detail::StepOverflowScope<T> scope;
    r.innovation = z;
    r.innovation.noalias() -= H_ * x_;
    if (scope.saturated()) {  // y itself does not fit
      r.status = Status::saturated;
      return r;
    }
    // A large NIS may exceed the format (an outlier of 1e3 sigma on Q16.16): it saturates
    // without failing the step, as in the KalmanFilter and UKF; the gate then decides.
    r.nis = detail::without_overflow_flag<T>([&] { return factor_.quadratic_form(r.innovation); });
    if (detail::gate_rejects(r.nis, gate_, gate_enabled_)) {
      r.status = Status::rejected_by_gate;
      return r;
    }
    State x = x_;
    x.noalias() += K_ * r.innovation;
    if (scope.saturated()) {
      r.status = Status::saturated;
    } else if (!detail::all_finite(x) || !detail::is_finite(r.nis)) {
      r.status = Status::invalid_input;
    } else {
      x_ = x;
      r.status = Status::ok;
    }
    return r;
  }

private:
  Transition F_;
  InputMatrix B_;
  MeasurementMatrix H_;
  Gain K_;
  Covariance P_prior_, P_post_;
  Eigen::Matrix<T, M, M> S_;
  detail::Ldlt<T, M> factor_;
  State x_ = State::Zero();
  T gate_ = T(0);
  bool gate_enabled_ = false;
  bool designed_ = false;
  int iterations_ = 0;
};

} // namespace microkf
