// SquareRootKalmanFilter<T, N, M, Nu>: the linear Kalman filter carrying a Cholesky factor S of
// the covariance, P = S S^T, instead of P (Potter 1963; Bierman 1977, "Factorization Methods
// for Discrete Sequential Estimation", ch. V-VI; Simon, "Optimal State Estimation", sec. 6.3).
//
//   predict:  x = F x + B u,   [F S | W] G = [S' | 0]             (Q = W W^T; Givens rotations)
//   update:   y = z - H x,     [rho  h S; 0  S] G = [sigma 0; g S+]  one row at a time,
//             K = g / sigma,   x = x + K y                         (R = diag(rho^2), or decorrelated)
//
// Why: S holds standard deviations, so its dynamic range is the square root of P's. On fixed
// point that is the difference between a variance of 1e-6 being zero in Q16.16 (resolution
// 1.5e-5) and its standard deviation 1e-3 holding 66 ulp. The kernels never form P, S = H P H^T
// or P H^T (detail/givens_rotation.hpp, square_root_predict.hpp, square_root_update.hpp). For the
// benefit to reach the filter, pass the noise as factors too (predict_with_sqrt_Q,
// update_with_sqrt_R): factorising a Q or R given as a variance first rounds it in the
// variance's range. docs/square_root.md has the measurements and the costs.
//
// Same conventions as KalmanFilter: F, B, Q (or its factor), H, R (or its factor) per call;
// update is a template on the measurement size; every step returns a Status and a step that is
// not Status::ok leaves x and the factor bit-identical. FilterOptions: gate_threshold and
// compute_log_likelihood are honoured; covariance_form, symmetrize and sequential_update do not
// apply (the update is always the row-by-row array form, symmetric by construction).
// No heap, no exceptions, no virtual calls.
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/cholesky.hpp"
#include "microkf/detail/hot_step.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/detail/semidefinite_cholesky.hpp"
#include "microkf/detail/square_root_predict.hpp"
#include "microkf/detail/square_root_update.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/square_root_complexity.hpp"  // its operation counts (constexpr)
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

namespace microkf {

/// T: scalar (float, double, q16_16, q1_31, Counted<...>). N: states. M: the default
/// measurement size (update() accepts any size). Nu: inputs (0: no input).
template <class T, int N, int M = 1, int Nu = 0>
class SquareRootKalmanFilter {
  static_assert(N > 0 && M > 0 && Nu >= 0, "compile-time sizes: N > 0, M > 0, Nu >= 0");

public:
  using Scalar = T;
  static constexpr int states = N;
  static constexpr int measurements = M;
  static constexpr int inputs = Nu;

  using State = Eigen::Matrix<T, N, 1>;
  using Covariance = Eigen::Matrix<T, N, N>;
  /// A lower-triangular factor L of a covariance, C = L L^T (the upper triangle is not read).
  using Factor = Eigen::Matrix<T, N, N>;
  using Transition = Eigen::Matrix<T, N, N>;
  using ProcessNoise = Eigen::Matrix<T, N, N>;
  using InputMatrix = Eigen::Matrix<T, N, Nu>;
  using Input = Eigen::Matrix<T, Nu, 1>;
  template <int Mz>
  using Gain = Eigen::Matrix<T, N, Mz>;

  /// Factorises P0 (lower triangle read; positive semi-definite). If it cannot be factorised,
  /// status() tells why (not_positive_definite, invalid_input for NaN/Inf, saturated) and every
  /// step returns that status without doing anything until reset() succeeds.
  SquareRootKalmanFilter(const State& x0, const Covariance& P0,
                         const FilterOptions& options = FilterOptions{}) noexcept
      : x_(x0) {
    S_.setZero();
    set_options(options);
    status_ = reset(x0, P0);
  }

  /// A filter from a factor of P0 (P0 = S0 S0^T, S0 lower triangular; its upper triangle is
  /// not read). No factorisation, so no loss of range on fixed point.
  static SquareRootKalmanFilter from_sqrt_P(const State& x0, const Factor& S0,
                                            const FilterOptions& options = FilterOptions{}) noexcept {
    SquareRootKalmanFilter f(options);
    f.reset_sqrt(x0, S0);
    return f;
  }

  /// Status::ok once a valid P0 or factor has been stored.
  Status status() const noexcept { return status_; }
  bool valid() const noexcept { return status_ == Status::ok; }

  const State& x() const noexcept { return x_; }
  /// The factor S (lower triangular, zeros above the diagonal, non-negative diagonal).
  const Factor& sqrt_P() const noexcept { return S_; }
  /// P = S S^T, formed on request (lower triangle computed, mirrored: exactly symmetric). On
  /// fixed point this rounds in P's range, which is the range the filter itself avoids.
  Covariance P() const noexcept {
    Covariance P;
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = j; i < N; ++i) {
        T s = S_.coeff(i, 0) * S_.coeff(j, 0);
        for (Eigen::Index k = 1; k <= j; ++k) s = s + S_.coeff(i, k) * S_.coeff(j, k);
        P.coeffRef(i, j) = s;
      }
    }
    detail::mirror_lower(P);
    return P;
  }

  void set_x(const State& x) noexcept { x_ = x; }

  /// Replaces x and the covariance (factorised). On failure nothing changes and the status is
  /// returned (status() keeps its former value).
  Status reset(const State& x0, const Covariance& P0) noexcept {
    detail::StepOverflowScope<T> scope;
    if (!detail::all_finite(P0)) return Status::invalid_input;
    Factor S;
    const Status st = detail::semidefinite_cholesky_lower<T, N>(P0, S);
    if (scope.saturated()) return Status::saturated;
    if (st != Status::ok) return st;
    x_ = x0;
    S_ = S;
    status_ = Status::ok;
    return Status::ok;
  }

  /// Replaces x and the factor (lower triangle of S0 read; columns with a negative diagonal
  /// are negated, which does not change S0 S0^T).
  Status reset_sqrt(const State& x0, const Factor& S0) noexcept {
    if (!detail::all_finite(S0)) return Status::invalid_input;
    x_ = x0;
    for (Eigen::Index j = 0; j < N; ++j) {
      const bool negate = S0.coeff(j, j) < T(0);
      for (Eigen::Index i = 0; i < N; ++i) {
        S_.coeffRef(i, j) = i < j ? T(0) : (negate ? -S0.coeff(i, j) : S0.coeff(i, j));
      }
    }
    status_ = Status::ok;
    return Status::ok;
  }

  const FilterOptions& options() const noexcept { return options_; }
  void set_options(const FilterOptions& options) noexcept {
    options_ = options;
    gate_ = detail::gate_threshold_in<T>(options.gate_threshold);
  }

  /// x = F x, P = F P F^T + Q. Q (lower triangle read) is factorised every call (positive
  /// semi-definite accepted); a constant Q is cheaper, and on fixed point more accurate, as its
  /// factor through predict_with_sqrt_Q.
  Status predict(const Transition& F, const ProcessNoise& Q) noexcept {
    return detail::hot_step<T>([&] { return predict_factorising(F, nullptr, nullptr, Q); });
  }

  /// x = F x + B u, P = F P F^T + Q.
  Status predict(const Transition& F, const InputMatrix& B, const Input& u,
                 const ProcessNoise& Q) noexcept {
    return detail::hot_step<T>([&] { return predict_factorising(F, &B, &u, Q); });
  }

  /// x = F x, P = F P F^T + W W^T: W is any square factor of Q (all of it is read).
  Status predict_with_sqrt_Q(const Transition& F, const ProcessNoise& W) noexcept {
    return detail::hot_step<T>([&] {
      detail::StepOverflowScope<T> scope;
      return predict_impl(scope, F, nullptr, nullptr, W);
    });
  }

  /// x = F x + B u, P = F P F^T + W W^T.
  Status predict_with_sqrt_Q(const Transition& F, const InputMatrix& B, const Input& u,
                             const ProcessNoise& W) noexcept {
    return detail::hot_step<T>([&] {
      detail::StepOverflowScope<T> scope;
      return predict_impl(scope, F, &B, &u, W);
    });
  }

  /// Measurement update with z = H x + v, v ~ N(0, R) (lower triangle of R read). A diagonal R
  /// is used row by row (one square root per row); a full R is factorised (R = L L^T, strictly
  /// positive definite, else Status::not_positive_definite) and the rows decorrelated.
  /// Status as KalmanFilter::update; S, NIS and the log-likelihood are the batch values.
  template <int Mz>
  UpdateResult<T, Mz> update(const Eigen::Matrix<T, Mz, N>& H, const Eigen::Matrix<T, Mz, Mz>& R,
                             const Eigen::Matrix<T, Mz, 1>& z) noexcept {
    return detail::hot_step<T>([&] { return update_factorising<Mz>(H, R, z, nullptr); });
  }

  /// As update(H, R, z), and also returns the gain K (Mz == 1; for Mz > 1 the rows are fused
  /// one by one, the batch gain is never formed, and K is set to zero).
  template <int Mz>
  UpdateResult<T, Mz> update(const Eigen::Matrix<T, Mz, N>& H, const Eigen::Matrix<T, Mz, Mz>& R,
                             const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>& K) noexcept {
    return detail::hot_step<T>([&] { return update_factorising<Mz>(H, R, z, &K); });
  }

  /// Measurement update with R = V V^T given by its lower-triangular factor V (upper triangle
  /// not read; a diagonal V holds the measurement standard deviations). No square root of R.
  template <int Mz>
  UpdateResult<T, Mz> update_with_sqrt_R(const Eigen::Matrix<T, Mz, N>& H,
                                         const Eigen::Matrix<T, Mz, Mz>& V,
                                         const Eigen::Matrix<T, Mz, 1>& z) noexcept {
    return detail::hot_step<T>([&] { return update_sqrt_impl<Mz>(H, V, z, nullptr); });
  }

  template <int Mz>
  UpdateResult<T, Mz> update_with_sqrt_R(const Eigen::Matrix<T, Mz, N>& H,
                                         const Eigen::Matrix<T, Mz, Mz>& V,
                                         const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>& K) noexcept {
    return detail::hot_step<T>([&] { return update_sqrt_impl<Mz>(H, V, z, &K); });
  }

private:
  explicit SquareRootKalmanFilter(const FilterOptions& options) noexcept {
    x_.setZero();
    S_.setZero();
    set_options(options);
  }

  Status predict_factorising(const Transition& F, const InputMatrix* B, const Input* u,
                             const ProcessNoise& Q) noexcept {
    detail::StepOverflowScope<T> scope;
    if (!valid()) return status_;
    if (!detail::all_finite(Q)) return Status::invalid_input;
    ProcessNoise W;
    const Status st = detail::semidefinite_cholesky_lower<T, N>(Q, W);
    if (st != Status::ok) return scope.saturated() ? Status::saturated : st;
    return predict_impl(scope, F, B, u, W);
  }

  Status predict_impl(const detail::StepOverflowScope<T>& scope, const Transition& F,
                      const InputMatrix* B, const Input* u, const ProcessNoise& W) noexcept {
    if (!valid()) return status_;
    const State x = detail::square_root_predict_state<T, N, Nu>(F, x_, B, u);
    Factor S;
    detail::square_root_propagate<T, N>(F, S_, W, S);
    if (scope.saturated()) return Status::saturated;
    if (!detail::all_finite(x, S)) return Status::invalid_input;
    x_ = x;
    S_ = S;
    return Status::ok;
  }

  template <int Mz>
  static UpdateResult<T, Mz> failed(Status s) noexcept {
    UpdateResult<T, Mz> r;
    r.status = s;
    r.innovation.setZero();
    r.S.setZero();
    r.log_likelihood = detail::log_likelihood_not_computed<T>();
    return r;
  }

  /// y = z - H x, or a failed result if it saturated.
  template <int Mz>
  bool innovation(const Eigen::Matrix<T, Mz, N>& H, const Eigen::Matrix<T, Mz, 1>& z,
                  Eigen::Matrix<T, Mz, 1>& y) const noexcept {
    detail::StepOverflowScope<T> scope;
    for (Eigen::Index i = 0; i < Mz; ++i) {
      T acc = z.coeff(i);
      for (Eigen::Index k = 0; k < N; ++k) acc = acc - H.coeff(i, k) * x_.coeff(k);
      y.coeffRef(i) = acc;
    }
    return !scope.saturated();
  }

  template <int Mz>
  UpdateResult<T, Mz> update_factorising(const Eigen::Matrix<T, Mz, N>& H,
                                         const Eigen::Matrix<T, Mz, Mz>& R,
                                         const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>* K) noexcept {
    if (!valid()) return failed<Mz>(status_);
    using std::sqrt;
    Eigen::Matrix<T, Mz, Mz> V;
    bool diagonal = true;
    {
      detail::StepOverflowScope<T> scope;
      for (Eigen::Index j = 0; j < Mz; ++j) {
        for (Eigen::Index i = j + 1; i < Mz; ++i) diagonal = diagonal && R.coeff(i, j) == T(0);
      }
      if (!detail::all_finite(R)) return failed<Mz>(Status::invalid_input);
      if (diagonal) {
        V.setZero();
        for (Eigen::Index i = 0; i < Mz; ++i) {
          if (R.coeff(i, i) < T(0)) return failed<Mz>(Status::not_positive_definite);
          V.coeffRef(i, i) = sqrt(R.coeff(i, i));
        }
      } else if (detail::cholesky_lower(R, V) != Status::ok) {
        return failed<Mz>(scope.saturated() ? Status::saturated : Status::not_positive_definite);
      }
      if (scope.saturated()) return failed<Mz>(Status::saturated);
    }
    return update_with_factor<Mz>(H, V, R, diagonal, z, K);
  }

  template <int Mz>
  UpdateResult<T, Mz> update_sqrt_impl(const Eigen::Matrix<T, Mz, N>& H,
                                       const Eigen::Matrix<T, Mz, Mz>& V0,
                                       const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>* K) noexcept {
    if (!valid()) return failed<Mz>(status_);
    if (!detail::all_finite(V0)) return failed<Mz>(Status::invalid_input);
    Eigen::Matrix<T, Mz, Mz> V;
    bool diagonal = true;
    for (Eigen::Index j = 0; j < Mz; ++j) {
      // A negative diagonal entry is a sign convention of the factor: flip its column.
      const bool negate = V0.coeff(j, j) < T(0);
      for (Eigen::Index i = 0; i < Mz; ++i) {
        V.coeffRef(i, j) = i < j ? T(0) : (negate ? -V0.coeff(i, j) : V0.coeff(i, j));
        if (i > j) diagonal = diagonal && V0.coeff(i, j) == T(0);
      }
    }
    if constexpr (Mz > 1) {
      if (!diagonal) {
        for (Eigen::Index i = 0; i + 1 < Mz; ++i) {
          if (!(V.coeff(i, i) > T(0))) return failed<Mz>(Status::not_positive_definite);
        }
      }
    }
    // R = V V^T for the reported innovation covariance only (its saturation is not the step's).
    Eigen::Matrix<T, Mz, Mz> R;
    detail::without_overflow_flag<T>([&] {
      for (Eigen::Index j = 0; j < Mz; ++j) {
        for (Eigen::Index i = j; i < Mz; ++i) {
          T s = V.coeff(i, 0) * V.coeff(j, 0);
          for (Eigen::Index k = 1; k <= j; ++k) s = s + V.coeff(i, k) * V.coeff(j, k);
          R.coeffRef(i, j) = s;
        }
      }
      return T(0);
    });
    return update_with_factor<Mz>(H, V, R, diagonal, z, K);
  }

  template <int Mz>
  UpdateResult<T, Mz> update_with_factor(const Eigen::Matrix<T, Mz, N>& H,
                                         const Eigen::Matrix<T, Mz, Mz>& V,
                                         const Eigen::Matrix<T, Mz, Mz>& R, bool diagonal,
                                         const Eigen::Matrix<T, Mz, 1>& z, Gain<Mz>* K) noexcept {
    Eigen::Matrix<T, Mz, 1> y;
    if (!innovation<Mz>(H, z, y)) {
      UpdateResult<T, Mz> r = failed<Mz>(Status::saturated);
      r.innovation = y;
      return r;
    }
    detail::SquareRootUpdateOutput<T, N> out;
    const UpdateResult<T, Mz> r = detail::square_root_update<T, N, Mz>(
        x_, S_, H, V, R, diagonal, y, options_, gate_, out, K);
    if (r.status == Status::ok) {
      x_ = out.x;
      S_ = out.S;
    }
    return r;
  }

  State x_;
  Factor S_;
  FilterOptions options_;
  T gate_ = T(0);
  Status status_ = Status::invalid_input;
};

} // namespace microkf
