// UnscentedKalmanFilter<T, N, M, P>: the scaled unscented Kalman filter (Julier 2002; Wan & van
// der Merwe 2000; van der Merwe 2004, Algorithm 6) with Merwe scaled sigma points, following
// FilterPy's UnscentedKalmanFilter equation for equation, plus a linear predict so that a linear
// motion model can meet an unscented measurement update (the hybrid filter).
//
// Steps (n = N, c = n + lambda; see merwe_sigma_points.hpp for lambda and the weights):
//   sigma points  chi = [x, x + U(k,:), x - U(k,:)],  U^T U = c P  (U upper, LAPACK order)
//   predict       chi_f,i = f(chi_i, u, dt);  x = sum Wm chi_f;  P = sum Wc (chi_f - x)(.)^T + Q
//   linear pred.  x = F x + B u;  P = (F P) F^T + Q                      (Kalman 1960)
//   update        Z_i = h(chi_i);  z^ = sum Wm Z;  S = sum Wc (Z - z^)(.)^T + R
//                 Pxz = sum Wc (chi - x)(Z - z^)^T;  K = Pxz S^-1;  y = z - z^
//                 x+ = x + K y;  P+ = P - K (S K^T)                    (not Joseph: FilterPy's form)
//                 (default on float and double: P+ = P - Pxz K^T, the same since K S = Pxz)
//
// Which sigma points the update uses (SigmaPointConvention):
//  - redraw_before_update (default; FilterPy master, commit 94852b4, PR #192): the update draws
//    fresh points from the current (x, P), so the points carry Q and any earlier update. With one
//    update after each predict this is exactly FilterPy master's re-draw at the end of predict.
//    It is also what makes the hybrid filter and several sensors updating in turn consistent.
//  - propagated_points (FilterPy 1.4.5, the last release): the update uses the points chi_f the
//    last predict propagated (after a linear predict, F chi + B u), i.e. without Q. As in 1.4.5,
//    a second update before the next predict reuses the same (now stale) points; an update
//    before any predict draws from (x, P). The two conventions differ by ~1e-4 relative in x on
//    the range-bearing reference case.
//
// FilterOptions honoured: symmetrize (default on: P, S and P+ formed on their lower triangle and
// mirrored, and K, NIS from a symmetric L D L^T of S with one division per row, on float and
// double from the closed-form inverse when S is 2 x 2 and with Eigen's coefficient-based
// products for the weighted sums; off: every element in FilterPy's association and S^-1 in
// LAPACK's order, which reproduces FilterPy bit for bit on double), gate_threshold (chi-square
// gate on NIS) and compute_log_likelihood.
// covariance_form and sequential_update do not apply: the unscented update has no H, and
// P - K S K^T is its natural form.
//
// Failure handling: every step returns a Status; anything but Status::ok leaves x and P
// bit-identical. invalid_input: NaN/Inf in u, dt, z, F, B, Q, R or in what f and h return, a
// non-finite result, or dt <= 0. not_positive_definite: (n + lambda) P has no Cholesky factor
// (FilterPy raises LinAlgError there), or S is not positive definite. saturated: a fixed-point
// operation saturated anywhere in the step (including inside the user's f and h).
//
// Floating-point reproduction: bit-exact agreement with FilterPy needs IEEE operations in the
// stated order without fused multiply-add. x86-64 without -mfma/-march has no FMA, so GCC's
// default -ffp-contract=fast changes nothing there; on targets with FMA build with
// -ffp-contract=off to reproduce (the filter is correct either way, only the last bits move).
//
// No heap, no exceptions, no virtual calls. Storage: x, P, the weights and one set of
// propagated points (for the 1.4.5 convention); the temporaries of a step live on the stack
// (about (4N + 2M + 6)(2N + 1) scalars for an N-state, M-row step).
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/covariance_checks.hpp"
#include "microkf/detail/hot_step.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/detail/ldlt.hpp"
#include "microkf/detail/unscented_inverse.hpp"
#include "microkf/detail/unscented_square_root.hpp"
#include "microkf/detail/unscented_transform.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/merwe_sigma_points.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/scalar/traits.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace microkf {

/// Which sigma points the unscented update uses (see the file comment).
enum class SigmaPointConvention : std::uint8_t {
  redraw_before_update,  ///< FilterPy master: points re-drawn from the current (x, P). Default.
  propagated_points,     ///< FilterPy 1.4.5: the points the last predict propagated.
};

/// What an unscented predict computed, for callers that want to see it (tests, diagnostics).
template <class T, int N>
struct UnscentedPredictTrace {
  Eigen::Matrix<T, N, 2 * N + 1> sigma_points;  ///< chi drawn from the previous (x, P), one per column
  Eigen::Matrix<T, N, 2 * N + 1> propagated;    ///< chi_f = f(chi)
};

/// What an unscented update computed.
template <class T, int N, int Mz>
struct UnscentedUpdateTrace {
  Eigen::Matrix<T, N, 2 * N + 1> sigma_points;  ///< the points the update used
  Eigen::Matrix<T, Mz, 2 * N + 1> measured;     ///< Z = h(chi)
  Eigen::Matrix<T, Mz, 1> predicted_measurement;  ///< z^ = sum Wm Z
  Eigen::Matrix<T, N, Mz> gain;                 ///< K
};

template <class T, int N, int M = 1, int Nu = 0>
class UnscentedKalmanFilter {
  static_assert(N >= 1 && M >= 1 && Nu >= 0, "dimensions must be positive (Nu = 0: no input)");

public:
  static constexpr int states = N;
  static constexpr int measurements = M;
  static constexpr int inputs = Nu;
  static constexpr int num_sigmas = 2 * N + 1;

  using Scalar = T;
  using State = Eigen::Matrix<T, N, 1>;
  using Covariance = Eigen::Matrix<T, N, N>;
  using Input = Eigen::Matrix<T, Nu, 1>;
  using InputMatrix = Eigen::Matrix<T, N, Nu>;
  using TransitionMatrix = Eigen::Matrix<T, N, N>;
  using Weights = Eigen::Matrix<T, num_sigmas, 1>;
  using SigmaPoints = Eigen::Matrix<T, N, num_sigmas>;
  using PredictTrace = UnscentedPredictTrace<T, N>;
  template <int Mz>
  using UpdateTrace = UnscentedUpdateTrace<T, N, Mz>;

  UnscentedKalmanFilter(const State& x0, const Covariance& P0, const MerweSigmaPoints<T>& points,
                        const FilterOptions& options = FilterOptions{})
      : x_(x0), P_(P0) {
    set_options(options);
    set_sigma_points(points);
    propagated_.setZero();
    set_P(P0);
  }

  // ---- state -------------------------------------------------------------------------------
  const State& x() const noexcept { return x_; }
  const Covariance& P() const noexcept { return P_; }
  void set_x(const State& x) noexcept { x_ = x; propagated_valid_ = false; }
  /// With symmetrisation on, only P's lower triangle is read: it is stored mirrored.
  void set_P(const Covariance& P0) noexcept {
    P_ = P0;
    if (options_.symmetrize) detail::mirror_lower(P_);
    propagated_valid_ = false;
  }
  void reset(const State& x0, const Covariance& P0) noexcept { set_x(x0); set_P(P0); }

  // ---- configuration -----------------------------------------------------------------------
  const FilterOptions& options() const noexcept { return options_; }
  void set_options(const FilterOptions& options) noexcept {
    options_ = options;
    gate_ = detail::gate_threshold_in<T>(options.gate_threshold);
  }
  SigmaPointConvention convention() const noexcept { return convention_; }
  void set_convention(SigmaPointConvention c) noexcept { convention_ = c; }

  /// New (alpha, beta, kappa): recomputes the weights and the square-root scale n + lambda.
  void set_sigma_points(const MerweSigmaPoints<T>& points) {
    const SigmaWeights<T, N> w = points.template weights<N>();
    wm_ = w.mean;
    wc_ = w.covariance;
    if constexpr (is_fixed_point_v<T>) {
      // Rounded to the format, the mean weights no longer sum to 1, and the mean of 2n + 1
      // points at x would be biased by (sum Wm - 1) x: 9 half-ulps times 100 is 7e-3 on the
      // range case in Q16.16. Wm_0 absorbs the rounding (sums of fixed-point values are exact
      // in double), so the weights sum to exactly 1 again.
      double rest = 0.0;
      for (int i = 1; i < num_sigmas; ++i) rest += to_double(wm_(i));
      wm_(0) = T(1.0 - rest);
    }
    const double c = points.template scale<N>();
    if constexpr (is_fixed_point_v<T>) {
      // sqrt(n + lambda) = m 2^e with m in [0.5, 1): U is multiplied by m and doubled e times,
      // because sqrt(n + lambda) itself (2 for alpha = 1, n = 4) may not exist in the format.
      int e = 0;
      const double m = std::frexp(std::sqrt(c), &e);
      sqrt_scale_ = T(e > 0 ? m : std::sqrt(c));
      scale_doublings_ = e > 0 ? e : 0;
    } else {
      scale_ = T(c);
    }
  }
  /// Overrides the weights (e.g. with FilterPy's stored Wm and Wc); the square-root scale
  /// n + lambda stays the one of the last MerweSigmaPoints.
  void set_weights(const Weights& wm, const Weights& wc) noexcept { wm_ = wm; wc_ = wc; }
  const Weights& mean_weights() const noexcept { return wm_; }
  const Weights& covariance_weights() const noexcept { return wc_; }

  // ---- predict -----------------------------------------------------------------------------

private:
  /// On float and double (not in a size build) the default, symmetrised path of a step is its
  /// own instantiation, so that its kernel choices (which depend on symmetrize) are made at
  /// compile time: deciding them at run time inside one body cost 5 % on bench_ukf (tilt
  /// double 130 -> 136 ns per step). Both instantiations give the same results.
#if defined(__OPTIMIZE_SIZE__)
  static constexpr bool split_default_path = false;
#else
  static constexpr bool split_default_path = std::is_floating_point_v<T>;
#endif

public:

  /// Unscented predict through the user's model: `process.f(x, u, dt)` -> State and
  /// `process.noise(dt)` -> Q.
  template <class Process>
  Status predict(const Process& process, const Input& u, const T& dt,
                 PredictTrace* trace = nullptr) {
    return detail::hot_step<T>([&] {
      if constexpr (split_default_path) {
        if (options_.symmetrize) return predict_model<true>(process, u, dt, trace);
      }
      return predict_model<false>(process, u, dt, trace);
    });
  }

private:
  /// The body of predict(process, u, dt, trace). KnownSym: symmetrize is known to be on.
  template <bool KnownSym, class Process>
  Status predict_model(const Process& process, const Input& u, const T& dt, PredictTrace* trace) {
    const bool sym = KnownSym || options_.symmetrize;
    if (!(dt > T(0)) || !finite(dt) || !all_finite(u)) return Status::invalid_input;
    StepOverflow overflow;
    const Covariance q = process.noise(dt);
    if (!all_finite(q)) return Status::invalid_input;

    SigmaPoints chi;
    if (!draw(x_, P_, chi, sym)) return overflow_or(overflow, Status::not_positive_definite);
    SigmaPoints chi_f;
    for (int i = 0; i < num_sigmas; ++i) {
      const State xi = chi.col(i);
      chi_f.col(i) = process.f(xi, u, dt);
    }
    if (trace != nullptr) {
      trace->sigma_points = chi;
      trace->propagated = chi_f;
    }
    if (!all_finite(chi_f)) return Status::invalid_input;

    State x_new;
    Covariance p_new;
    SigmaPoints dx;
    detail::weighted_mean(chi_f, wm_, x_new, !sym);
    detail::residuals(chi_f, x_new, dx);
    detail::weighted_covariance(dx, wc_, q, sym, p_new);
    if (overflow.saturated()) return Status::saturated;
    const Status verdict = detail::posterior_status<T, N>(x_new, p_new, false);
    if (verdict != Status::ok) return verdict;

    x_ = x_new;
    P_ = p_new;
    propagated_valid_ = convention_ == SigmaPointConvention::propagated_points;
    if (propagated_valid_) propagated_ = chi_f;
    return Status::ok;
  }

public:
  /// Linear predict x = F x, P = (F P) F^T + Q.
  Status predict(const TransitionMatrix& F, const Covariance& Q) {
    return detail::hot_step<T>([&] { return linear_predict(F, nullptr, nullptr, Q); });
  }

  /// Linear predict with input: x = F x + B u, P = (F P) F^T + Q.
  Status predict(const TransitionMatrix& F, const InputMatrix& B, const Input& u,
                 const Covariance& Q) {
    return detail::hot_step<T>([&] { return linear_predict(F, &B, &u, Q); });
  }

  // ---- update ------------------------------------------------------------------------------

  /// Unscented update with `measurement.h(x)` -> Matrix<T, rows, 1> and `measurement.noise()`
  /// -> R, for any `static constexpr int rows`.
  template <class Measurement>
  UpdateResult<T, Measurement::rows> update(
      const Measurement& measurement, const Eigen::Matrix<T, Measurement::rows, 1>& z,
      UpdateTrace<Measurement::rows>* trace = nullptr) {
    return detail::hot_step<T>([&] {
      if constexpr (split_default_path) {
        if (options_.symmetrize) return update_model<true>(measurement, z, trace);
      }
      return update_model<false>(measurement, z, trace);
    });
  }

private:
  /// The body of update(measurement, z, trace). KnownSym: symmetrize is known to be on.
  template <bool KnownSym, class Measurement>
  UpdateResult<T, Measurement::rows> update_model(const Measurement& measurement,
                                                  const Eigen::Matrix<T, Measurement::rows, 1>& z,
                                                  UpdateTrace<Measurement::rows>* trace) {
    const bool sym = KnownSym || options_.symmetrize;
    constexpr int Mz = Measurement::rows;
    using Vz = Eigen::Matrix<T, Mz, 1>;
    using Mzz = Eigen::Matrix<T, Mz, Mz>;
    using Gain = Eigen::Matrix<T, N, Mz>;
    using ZPoints = Eigen::Matrix<T, Mz, num_sigmas>;

    UpdateResult<T, Mz> r;
    r.innovation.setZero();
    r.S.setZero();
    r.nis = T(0);
    r.log_likelihood = not_computed_log_likelihood();
    if (!all_finite(z)) return fail(r, Status::invalid_input);

    StepOverflow overflow;
    const Mzz R = measurement.noise();
    if (!all_finite(R)) return fail(r, Status::invalid_input);

    SigmaPoints chi;
    if (convention_ == SigmaPointConvention::propagated_points && propagated_valid_) {
      chi = propagated_;
    } else if (!draw(x_, P_, chi, sym)) {
      return fail(r, overflow_or(overflow, Status::not_positive_definite));
    }
    ZPoints Z;
    for (int i = 0; i < num_sigmas; ++i) {
      const State xi = chi.col(i);
      Z.col(i) = measurement.h(xi);
    }
    if (trace != nullptr) {
      trace->sigma_points = chi;
      trace->measured = Z;
    }
    if (!all_finite(Z)) return fail(r, Status::invalid_input);

    Vz zp;
    ZPoints dz;
    SigmaPoints dx;
    Mzz S;
    Gain pxz;
    detail::weighted_mean(Z, wm_, zp, !sym);
    detail::residuals(Z, zp, dz);
    detail::weighted_covariance(dz, wc_, R, sym, S);
    detail::residuals(chi, x_, dx);
    detail::weighted_cross_covariance(dx, dz, wc_, pxz, !sym);
    Vz y;
    for (int k = 0; k < Mz; ++k) y(k) = z(k) - zp(k);
    r.innovation = y;
    r.S = S;
    if (trace != nullptr) trace->predicted_measurement = zp;

    // K = Pxz S^-1 and NIS = y^T S^-1 y.
    Gain K;
    T nis = T(0);
    double log_det = 0.0;
    if constexpr (is_floating_point_v<T>) {
     if (sym) {
      // Default: S is exactly symmetric here; a symmetric factorisation with one division
      // per row gives the PD test, NIS, ln det S and K at once.
      if (!detail::symmetric_gain(S, y, pxz, options_.compute_log_likelihood, log_det, nis, K))
        return fail(r, overflow_or(overflow, Status::not_positive_definite));
     } else {
      // FilterPy's way (symmetrize off reproduces FilterPy): S^-1 explicitly
      // (numpy.linalg.inv, LAPACK order), after a positive-definiteness test the inverse
      // alone does not make.
      Mzz SI;
      if (!detail::positive_definite_ldlt(S, options_.compute_log_likelihood, log_det) ||
          !detail::inverse_lapack_order(S, SI))
        return fail(r, overflow_or(overflow, Status::not_positive_definite));
      // NIS = (y^T S^-1) y, as FilterPy's mahalanobis^2 before its square root.
      for (int c = 0; c < Mz; ++c) {
        T v = y(0) * SI(0, c);
        for (int l = 1; l < Mz; ++l) v = v + y(l) * SI(l, c);
        nis = c == 0 ? v * y(c) : nis + v * y(c);
      }
      for (int c = 0; c < Mz; ++c)
        for (int j = 0; j < N; ++j) {
          T acc = pxz(j, 0) * SI(0, c);
          for (int l = 1; l < Mz; ++l) acc = acc + pxz(j, l) * SI(l, c);
          K(j, c) = acc;
        }
     }
    } else {
      // Fixed point: S^-1 itself overflows whenever S < 1 (Q1.31 always), while K = Pxz S^-1
      // fits; so solve S K^T = Pxz^T with S = L D L^T (lower triangle read).
      detail::Ldlt<T, Mz> f;
      if (f.compute(S) != Status::ok)
        return fail(r, overflow_or(overflow, Status::not_positive_definite));
      // A large NIS may exceed the format (Q1.31: any NIS >= 1); it saturates without failing
      // the step, as in the linear filters; the gate then decides.
      const bool raised = overflow_flag();
      nis = f.quadratic_form(y);
      set_overflow_flag(raised);
      Eigen::Matrix<T, Mz, N> kt = pxz.transpose();
      f.solve_in_place(kt);
      K = kt.transpose();
    }
    r.nis = nis;
    if (overflow.saturated()) return fail(r, Status::saturated);
    if (!finite(nis) || !all_finite(K)) return fail(r, Status::invalid_input);

    if (options_.compute_log_likelihood) r.log_likelihood = gaussian_log_likelihood(log_det, nis, Mz);

    if (detail::gate_rejects(nis, gate_, detail::gate_enabled(options_.gate_threshold)))
      return fail(r, Status::rejected_by_gate);

    if (trace != nullptr) trace->gain = K;

    // x+ = x + K y.
    State x_new;
    for (int j = 0; j < N; ++j) {
      T acc = K(j, 0) * y(0);
      for (int l = 1; l < Mz; ++l) acc = acc + K(j, l) * y(l);
      x_new(j) = x_(j) + acc;
    }
    Covariance p_new;
    if constexpr (std::is_floating_point_v<T>) {
      if (sym) {
        // P+ = P - Pxz K^T, which is K (S K^T) since K S = Pxz: one N x N x M product instead
        // of two. Only the lower triangle is formed; it is checked there and stored mirrored
        // (detail::store_lower_mirrored) instead of being mirrored inside p_new and copied:
        // the copy's vector loads would wait on the mirror's scalar stores.
        for (int c = 0; c < N; ++c)
          for (int j = c; j < N; ++j) {
            T acc = K(j, 0) * pxz(c, 0);
            for (int l = 1; l < Mz; ++l) acc = acc + K(j, l) * pxz(c, l);
            p_new(j, c) = P_(j, c) - acc;
          }
        const Status verdict = detail::posterior_status<T, N>(x_new, p_new, true);
        if (verdict != Status::ok) return fail(r, verdict);
        x_ = x_new;
        detail::store_lower_mirrored(P_, p_new);
        r.status = Status::ok;
        return r;
      }
    }
    // P+ = P - K (S K^T).
    Eigen::Matrix<T, Mz, N> skt;
    for (int c = 0; c < N; ++c)
      for (int l = 0; l < Mz; ++l) {
        T acc = S(l, 0) * K(c, 0);
        for (int m = 1; m < Mz; ++m) acc = acc + S(l, m) * K(c, m);
        skt(l, c) = acc;
      }
    for (int c = 0; c < N; ++c)
      for (int j = sym ? c : 0; j < N; ++j) {
        T acc = K(j, 0) * skt(0, c);
        for (int l = 1; l < Mz; ++l) acc = acc + K(j, l) * skt(l, c);
        p_new(j, c) = P_(j, c) - acc;
        if (sym) p_new(c, j) = p_new(j, c);
      }
    if (overflow.saturated()) return fail(r, Status::saturated);
    const Status verdict = detail::posterior_status<T, N>(x_new, p_new, false);
    if (verdict != Status::ok) return fail(r, verdict);

    x_ = x_new;
    P_ = p_new;
    r.status = Status::ok;
    return r;
  }

private:
  /// The overflow scope of a step: only fixed point saturates, so floating types skip the flag
  /// (a thread-local access) altogether.
  struct NoOverflowScope {
    static constexpr bool saturated() noexcept { return false; }
  };
  using StepOverflow = std::conditional_t<is_fixed_point_v<T>, OverflowScope, NoOverflowScope>;

  static bool finite(const T& v) noexcept { return ScalarTraits<T>::is_finite(v); }

  /// On float and double one branch-free reduction (detail::all_finite): a test and branch per
  /// coefficient left GCC dozens of data-dependent branches per step that it could not
  /// vectorise. Counted<T> keeps the coefficient loop (no arithmetic, so no counted operation).
  template <class Derived>
  static bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
    if constexpr (std::is_floating_point_v<T>) {
      return detail::all_finite(m);
    } else if constexpr (is_floating_point_v<T>) {
      for (Eigen::Index j = 0; j < m.cols(); ++j)
        for (Eigen::Index i = 0; i < m.rows(); ++i)
          if (!ScalarTraits<T>::is_finite(m(i, j))) return false;
    }
    return true;
  }

  /// A failure caused by saturation is reported as saturation: the factorisation only failed
  /// because an earlier fixed-point result was clipped.
  static Status overflow_or(const StepOverflow& overflow, Status s) noexcept {
    return overflow.saturated() ? Status::saturated : s;
  }

  template <int Mz>
  static UpdateResult<T, Mz>& fail(UpdateResult<T, Mz>& r, Status s) noexcept {
    r.status = s;
    return r;
  }

  static T not_computed_log_likelihood() noexcept {
    if constexpr (is_floating_point_v<T>)
      return T(std::numeric_limits<double>::quiet_NaN());
    else
      return T(0);
  }

  /// ln N(y; 0, S) = -1/2 (m ln 2 pi + ln det S + NIS). Floating types only.
  static T gaussian_log_likelihood(double log_det, const T& nis, int m) noexcept {
    if constexpr (is_floating_point_v<T>) {
      constexpr double log_two_pi = 1.8378770664093454835606594728112;
      return T(-0.5 * (static_cast<double>(m) * log_two_pi + log_det + to_double(nis)));
    } else {
      (void)log_det; (void)nis; (void)m;
      return T(0);
    }
  }

  /// Sigma points of (x, P): chi = [x, x + U(k,:), x - U(k,:)] with U^T U = (n + lambda) P.
  /// Floating point scales P before factoring, as FilterPy does; fixed point factors P and
  /// scales U by sqrt(n + lambda), because (n + lambda) P (0.03 P for alpha = 0.1) would throw
  /// away the low bits of every element before the square root sees them.
  bool draw(const State& x, const Covariance& p, SigmaPoints& chi, bool sym) const noexcept {
    // Factored in place; only the upper triangle is formed, read and used.
    Covariance u;
    if constexpr (is_fixed_point_v<T>) {
      for (int j = 0; j < N; ++j)
        for (int i = 0; i <= j; ++i) u(i, j) = p(i, j);
      if (!detail::cholesky_upper_lapack_order<0, N>(u)) return false;
      for (int j = 0; j < N; ++j)
        for (int i = 0; i <= j; ++i) {
          T v = u(i, j) * sqrt_scale_;
          for (int d = 0; d < scale_doublings_; ++d) v = v + v;
          u(i, j) = v;
        }
    } else {
      bool factored = false;
      if constexpr (N == 2 && std::is_floating_point_v<T>) {
        if (sym) {
          // 2 x 2 on float and double, default path (symmetrize off keeps LAPACK's order, as
          // FilterPy): the second pivot a11 - a01^2 / a00 does not wait for sqrt(a00) (the
          // division runs beside the square root), and u01 = a01 / sqrt(a00) beside the second
          // square root: one division and one multiply off the step's dependency chain
          // (bench_ukf 0.3, tilt: 129 -> 124 ns per step on double, 113 -> 109 ns on float).
          const T a00 = scale_ * p(0, 0), a01 = scale_ * p(0, 1), a11 = scale_ * p(1, 1);
          const T d1 = a11 - a01 * a01 / a00;
          if (!(a00 > T(0)) || !(d1 > T(0))) return false;  // also false for NaN
          using std::sqrt;
          const T u00 = sqrt(a00);
          u(0, 0) = u00;
          u(0, 1) = a01 / u00;
          u(1, 1) = sqrt(d1);
          factored = true;
        }
      }
      if (!factored) {
        for (int j = 0; j < N; ++j)
          for (int i = 0; i <= j; ++i) u(i, j) = scale_ * p(i, j);
        if (!detail::cholesky_upper_lapack_order<0, N>(u)) return false;
      }
    }
    detail::draw_sigma_points(x, u, chi);
    return true;
  }

  Status linear_predict(const TransitionMatrix& F, const InputMatrix* B, const Input* u,
                        const Covariance& Q) {
    if (!all_finite(F) || !all_finite(Q)) return Status::invalid_input;
    if (B != nullptr && (!all_finite(*B) || !all_finite(*u))) return Status::invalid_input;
    StepOverflow overflow;

    const auto propagate = [&](const State& v, State& out) {
      for (int j = 0; j < N; ++j) {
        T acc = F(j, 0) * v(0);
        for (int k = 1; k < N; ++k) acc = acc + F(j, k) * v(k);
        if constexpr (Nu > 0) {
          if (B != nullptr) {  // F x + B u as two products added (FilterPy: dot(F, x) + dot(B, u))
            T bu = (*B)(j, 0) * (*u)(0);
            for (int k = 1; k < Nu; ++k) bu = bu + (*B)(j, k) * (*u)(k);
            acc = acc + bu;
          }
        }
        out(j) = acc;
      }
    };

    // The 1.4.5 convention updates with propagated points: here F chi + B u.
    SigmaPoints chi_f;
    const bool keep_points = convention_ == SigmaPointConvention::propagated_points;
    if (keep_points) {
      SigmaPoints chi;
      if (!draw(x_, P_, chi, options_.symmetrize))
        return overflow_or(overflow, Status::not_positive_definite);
      for (int i = 0; i < num_sigmas; ++i) {
        const State xi = chi.col(i);
        State xo;
        propagate(xi, xo);
        chi_f.col(i) = xo;
      }
    }

    State x_new;
    propagate(x_, x_new);
    // P = (F P) F^T + Q (lower triangle and mirror when symmetrising).
    Covariance fp;
    for (int c = 0; c < N; ++c)
      for (int j = 0; j < N; ++j) {
        T acc = F(j, 0) * P_(0, c);
        for (int k = 1; k < N; ++k) acc = acc + F(j, k) * P_(k, c);
        fp(j, c) = acc;
      }
    Covariance p_new;
    const bool sym = options_.symmetrize;
    for (int c = 0; c < N; ++c)
      for (int j = sym ? c : 0; j < N; ++j) {
        T acc = fp(j, 0) * F(c, 0);
        for (int k = 1; k < N; ++k) acc = acc + fp(j, k) * F(c, k);
        p_new(j, c) = acc + Q(j, c);
        if (sym) p_new(c, j) = p_new(j, c);
      }
    if (overflow.saturated()) return Status::saturated;
    if (!all_finite(x_new) || !all_finite(p_new)) return Status::invalid_input;
    if (detail::has_negative_variance(p_new)) return Status::not_positive_definite;

    x_ = x_new;
    P_ = p_new;
    if (keep_points) {
      propagated_ = chi_f;
      propagated_valid_ = true;
    } else {
      propagated_valid_ = false;
    }
    return Status::ok;
  }

  State x_;
  Covariance P_;
  FilterOptions options_;
  T gate_ = T(0);  ///< options_.gate_threshold in T (saturated to the format's range)
  SigmaPointConvention convention_ = SigmaPointConvention::redraw_before_update;
  Weights wm_;
  Weights wc_;
  T scale_ = T(0.5);     ///< n + lambda (floating point)
  T sqrt_scale_ = T(0.5);  ///< fixed point: sqrt(n + lambda) = sqrt_scale_ 2^scale_doublings_
  int scale_doublings_ = 0;
  SigmaPoints propagated_;  ///< chi_f of the last predict (propagated_points convention)
  bool propagated_valid_ = false;
};

} // namespace microkf
