// Scaled<KalmanFilter<T, N, M, Nu>>: the linear Kalman filter with a model in physical units,
// run in power-of-two units that the filter chooses and moves (docs/fixed_point.md).
//
//   microkf::LinearModel<2, 1, 1> model;                  // F, B, Q, H, R in physical units
//   model.F << 1, -dt, 0, 1;  ...
//   microkf::Scaled<microkf::KalmanFilter<microkf::q16_16, 2, 1, 1>> kf{model, x0, P0};
//   kf.predict(u);  kf.update(z);                         // physical inputs (double)
//   kf.predict_raw(u_words, u_exponent);                  // or words: value = word 2^exponent
//   double angle = kf.x()(0);                             // physical read-back
//
// Stored quantities (docs/fixed_point.md, "Scaling a filter exactly"): every state i in a unit
// 2^e_i, every measurement row k in 2^f_k, every input l in 2^g_l, and the covariance with one
// more exponent c:
//   x~ = D^-1 x,  P~ = 2^c D^-1 P D^-1,  F~ = D^-1 F D,  B~ = D^-1 B G,  Q~ = 2^c D^-1 Q D^-1,
//   H~ = E^-1 H D,  R~ = 2^c E^-1 R E^-1,  z~ = E^-1 z,  u~ = G^-1 u
// with D = diag(2^e), E = diag(2^f), G = diag(2^g). Every Kalman equation is invariant under it
// (K~ = D^-1 K E; the NIS and the gate scale by 2^-c), so the filter is the same filter and
// only the ranges move. Changing a unit is a shift of the stored words (exact when refining,
// one rounding when coarsening); the model's constants are kept as 31-bit normalised mantissas
// and re-expressed with one rounding from those, never from a previous unit.
//
// On float and double (and Counted) every exponent is 0 and no rule runs: the step is the
// wrapped KalmanFilter's step on the same matrices, bit for bit.
//
// How the units move (fixed point; ScalingOptions::schedule): once per step before the update,
// and at set-up (scaling/detail/unit_rules.hpp); a predict that saturates is retried coarser.
//   - each state's standard deviation is kept near 2^16 ulp of its unit (within a factor 2
//     either way), and its extent |x~| + 4 sigma~ within a quarter of the range (a coarser
//     unit when the value needs it); refining keeps a factor 2 to spare (no oscillation);
//   - a state whose unit does not set a measurement row's unit keeps that row's last gain |K~|
//     below the range (Q1.31: below 1), refining only while it stays below half of it;
//   - off-diagonal transition coefficients keep min_coefficient_bits significant bits (a state
//     refines only while they do; ScalingWarning::coefficient_low when they cannot) and stay
//     at most 1; states coupled both ways by F refine together when each alone cannot;
//   - f_k is the finest unit with |H~_kj| <= 1 and R~_kk inside the covariance range (rows
//     correlated through R share one unit), g_l the coarsest with |B~_il| <= 1; on formats
//     with integer bits (Q16.16) f_k is then coarsened until the gain of the state that sets
//     it is near the innovation's standard deviation (balance_row_units()); B u itself is
//     formed from B's mantissas and the input, rounded once;
//   - c is the nominal covariance exponent of UnitBounds, lower only while a diagonal of P~,
//     Q~ or R~ would leave UnitBounds::covariance_bits (raised only with a factor 4 to spare).
// Process noise is accumulated 32 bits below the ulp and released into P once it is a few ulp
// (ScalingOptions::release_noise_bits): noise below the resolution never vanishes, and its sum
// over the run is exact. An update that saturates is retried in coarser units.
//
// Every step returns the wrapped filter's Status and, like it, leaves the state (x, P, units,
// accumulated noise) exactly as it was when it is not Status::ok. No heap, no exceptions; no
// floating point per step on fixed point when the inputs are given as words (predict_raw,
// update_raw). Construction and set_model() convert the double model once.
#pragma once

#include "microkf/extended_kalman_filter.hpp"
#include "microkf/linear_model.hpp"
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/integer_float.hpp"
#include "microkf/scaling/detail/power_of_two.hpp"
#include "microkf/scaling/detail/unit_rules.hpp"
#include "microkf/scaling/scaling_options.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

namespace microkf {

namespace detail {

template <class T>
struct is_fixed_word : std::false_type {};
template <int I, int F>
struct is_fixed_word<Fixed<I, F>> : std::true_type {};
/// True for the scalars whose units a scaled filter moves: Fixed<I, F> itself (not wrappers).
template <class T>
inline constexpr bool is_fixed_word_v = is_fixed_word<T>::value;

/// The wrapped filter, with the gate threshold settable in stored units (NIS~ = NIS 2^-c), so
/// that a change of c never converts a double on the target, and the two halves of a model
/// step that a scaled EKF forms itself: a prediction whose x and F it has linearised, and an
/// update whose innovation it has formed (both in stored units).
template <class T, int N, int M, int Nu>
class ScaledKalmanCore : public ExtendedKalmanFilter<T, N, M, Nu> {
  using Base = ExtendedKalmanFilter<T, N, M, Nu>;

public:
  using Base::Base;
  void set_stored_gate(const T& g) noexcept { this->gate_ = g; }

  /// x = x_next, P = F P F^T + Q (the EKF's predict with f(x) and its Jacobian given).
  Status predict_to(const typename Base::State& x_next, const typename Base::Transition& F,
                    const typename Base::Covariance& Q) noexcept {
    return detail::hot_step<T>([&] {
      detail::StepOverflowScope<T> scope;
      return this->commit_prediction(scope, x_next, F, Q);
    });
  }
  /// The update with the innovation y = z - h(x) given.
  template <int Mz>
  UpdateResult<T, Mz> update_with_innovation(const Eigen::Matrix<T, Mz, N>& H,
                                             const Eigen::Matrix<T, Mz, Mz>& R,
                                             const Eigen::Matrix<T, Mz, 1>& y,
                                             typename Base::template Gain<Mz>* K) noexcept {
    return detail::hot_step<T>([&] { return this->template apply_update<Mz>(H, R, y, K); });
  }
};

} // namespace detail

/// A filter whose model is given in physical units and whose scalars are stored in units it
/// chooses. Specialised for KalmanFilter (this header).
template <class Filter>
class Scaled;

template <class T, int N, int M, int Nu>
class Scaled<KalmanFilter<T, N, M, Nu>> {
public:
  using Filter = KalmanFilter<T, N, M, Nu>;
  using Scalar = T;
  using Model = LinearModel<N, M, Nu>;
  static constexpr int states = N;
  static constexpr int measurements = M;
  static constexpr int inputs = Nu;
  /// Whether this scalar moves units (Fixed<I, F>); float, double and Counted keep unit 1.
  static constexpr bool scales = detail::is_fixed_word_v<T>;

  using State = typename Filter::State;
  using Covariance = typename Filter::Covariance;
  using Input = typename Filter::Input;
  using Measurement = typename Filter::Measurement;
  using MeasurementNoise = typename Filter::MeasurementNoise;
  using PhysicalState = Eigen::Matrix<double, N, 1>;
  using PhysicalCovariance = Eigen::Matrix<double, N, N>;
  using PhysicalInput = Eigen::Matrix<double, Nu, 1>;
  using PhysicalMeasurement = Eigen::Matrix<double, M, 1>;
  using PhysicalMeasurementNoise = Eigen::Matrix<double, M, M>;

  /// Builds the filter from a physical model and prior. status() says whether that succeeded:
  /// invalid_input for a NaN/Inf anywhere or a negative variance on P0's diagonal, saturated
  /// when x0 or P0 does not fit the format in any unit the limits allow. A filter whose
  /// status() is not ok returns that status from every step until reset() succeeds.
  Scaled(const Model& model, const PhysicalState& x0, const PhysicalCovariance& P0,
         const FilterOptions& options = FilterOptions{},
         const ScalingOptions& scaling = ScalingOptions{}) noexcept
      : filter_(State::Zero(), Covariance::Zero(), options), scaling_(scaling) {
    e_.fill(0);
    e_fixed_.fill(false);
    f_.fill(0);
    g_.fill(0);
    set_model(model);
    if (status_ == Status::ok) status_ = reset(x0, P0);
  }

  /// Status of the last construction, set_model() or reset().
  Status status() const noexcept { return status_; }

  /// Replaces the model (set-up cost: converts it from double). The units stay; the schedule
  /// moves them at the next step if the new model needs it.
  Status set_model(const Model& model) noexcept {
    model_valid_ = false;
    bool valid = true;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        nF_[idx(i, j)] = detail::Normalised::from_double(model.F(i, j), &valid);
        if (!valid) return status_ = Status::invalid_input;
        nQ_[idx(i, j)] = detail::Normalised::from_double(model.Q(i, j), &valid);
        if (!valid) return status_ = Status::invalid_input;
      }
      for (int l = 0; l < Nu; ++l) {
        nB_[static_cast<std::size_t>(i * (Nu > 0 ? Nu : 1) + l)] =
            detail::Normalised::from_double(model.B(i, l), &valid);
        if (!valid) return status_ = Status::invalid_input;
      }
    }
    for (int k = 0; k < M; ++k) {
      for (int j = 0; j < N; ++j) {
        nH_[static_cast<std::size_t>(k * N + j)] = detail::Normalised::from_double(model.H(k, j), &valid);
        if (!valid) return status_ = Status::invalid_input;
      }
      for (int l = 0; l < M; ++l) {
        nR_[static_cast<std::size_t>(k * M + l)] = detail::Normalised::from_double(model.R(k, l), &valid);
        if (!valid) return status_ = Status::invalid_input;
      }
      if (model.R(k, k) < 0.0) return status_ = Status::invalid_input;
    }
    for (int i = 0; i < N; ++i) {
      if (model.Q(i, i) < 0.0) return status_ = Status::invalid_input;
    }
    if constexpr (!scales) {
      F_ = model.F.template cast<T>();
      B_ = model.B.template cast<T>();
      Q_ = model.Q.template cast<T>();
      H_ = model.H.template cast<T>();
      R_ = model.R.template cast<T>();
    } else {
      n_gate_ = detail::Normalised::from_double(filter_.options().gate_threshold, &valid);
      if (!(filter_.options().gate_threshold > 0.0)) n_gate_ = detail::Normalised{};
      unit_R_ = nR_;
      derive_units();
      convert_model();
    }
    model_valid_ = true;
    status_ = Status::ok;
    return status_;
  }

  /// Re-initialises the state and covariance (physical units) and chooses the units for them.
  Status reset(const PhysicalState& x0, const PhysicalCovariance& P0) noexcept {
    if (!model_valid_) return status_ = Status::invalid_input;  // set_model() first
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(x0(i)) || !(P0(i, i) >= 0.0)) return status_ = Status::invalid_input;
      for (int j = 0; j < N; ++j) {
        if (!std::isfinite(P0(i, j))) return status_ = Status::invalid_input;
      }
    }
    if constexpr (!scales) {
      filter_.reset(x0.template cast<T>(), P0.template cast<T>());
      return status_ = Status::ok;
    } else {
      acc_.fill(0);
      have_gain_ = false;
      choose_initial_units(x0, P0);
      const bool raised = overflow_flag();
      clear_overflow_flag();
      State x;
      Covariance P;
      for (int i = 0; i < N; ++i) {
        x(i) = T(std::ldexp(x0(i), -e_[static_cast<std::size_t>(i)]));
        for (int j = 0; j < N; ++j) {
          P(i, j) = T(std::ldexp(P0(i, j), c_ - e_[static_cast<std::size_t>(i)] -
                                                  e_[static_cast<std::size_t>(j)]));
        }
      }
      const bool saturated = overflow_flag();
      set_overflow_flag(raised);
      if (saturated) return status_ = Status::saturated;
      filter_.reset(x, P);
      if (scaling_.schedule) schedule_units();
      note_resolution();
      return status_ = Status::ok;
    }
  }

  // ---- steps ------------------------------------------------------------------------------

  /// x = F x, P = F P F^T + Q.
  Status predict() noexcept {
    return predict_core<false>(nullptr, 0, nullptr);
  }

  /// x = F x + B u, P = F P F^T + Q, u in physical units.
  Status predict(const PhysicalInput& u) noexcept { return predict_core<true>(nullptr, 0, &u); }

  /// As predict(u) with u given as words: physical u_l = u(l) 2^exponent (for Fixed, the word's
  /// value; a change of unit is a shift, no floating point).
  Status predict_raw(const Input& u, int exponent = 0) noexcept {
    return predict_core<false>(&u, exponent, nullptr);
  }

  /// As predict(u) and predict_raw(u, exponent) with this call's process noise instead of the
  /// model's (physical units; as words: Q(i, j) = word 2^Q_exponent). Sub-resolution noise is
  /// accumulated exactly as the model's is. invalid_input for a NaN/Inf or a negative variance.
  Status predict(const PhysicalInput& u, const PhysicalCovariance& Q) noexcept {
    std::array<detail::Normalised, N * N> nQ{};
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        bool valid = true;
        nQ[idx(i, j)] = detail::Normalised::from_double(Q(i, j), &valid);
        if (!valid) return Status::invalid_input;
      }
      if (Q(i, i) < 0.0) return Status::invalid_input;
    }
    if constexpr (!scales) {
      (void)nQ;
      if constexpr (Nu > 0) return filter_.predict(F_, B_, u.template cast<T>(), Q.template cast<T>());
      (void)u;
      return filter_.predict(F_, Q.template cast<T>());
    } else {
      return predict_core<true>(nullptr, 0, &u, &nQ);
    }
  }
  Status predict_raw(const Input& u, int u_exponent, const Covariance& Q, int Q_exponent) noexcept {
    std::array<detail::Normalised, N * N> nQ{};
    for (int i = 0; i < N; ++i) {
      if (Q(i, i) < T(0)) return Status::invalid_input;
    }
    if constexpr (!scales) {
      (void)nQ;
      const T k = T(std::ldexp(1.0, Q_exponent));
      const T ku = T(std::ldexp(1.0, u_exponent));
      if constexpr (Nu > 0) return filter_.predict(F_, B_, (u * ku).eval(), (Q * k).eval());
      (void)ku;
      return filter_.predict(F_, (Q * k).eval());
    } else {
      for (int i = 0; i < N; ++i) {
        for (int j = 0; j < N; ++j) nQ[idx(i, j)] = normalise_word(Q(i, j).raw(), Q_exponent - T::frac_bits);
      }
      return predict_core<false>(&u, u_exponent, nullptr, &nQ);
    }
  }

  /// Replaces the state, or the covariance, given in physical units (set-up cost: double),
  /// in the current units. saturated (nothing changed) when it does not fit them; the schedule
  /// moves the units at the next update.
  Status set_x(const PhysicalState& x) noexcept {
    for (int i = 0; i < N; ++i) {
      if (!std::isfinite(x(i))) return Status::invalid_input;
    }
    if constexpr (!scales) {
      filter_.set_x(x.template cast<T>());
      return Status::ok;
    } else {
      State s;
      for (int i = 0; i < N; ++i) {
        const auto w = detail::fixed_from_double<T::frac_bits>(std::ldexp(x(i), -exponent_of(i)));
        if (w.saturated) return Status::saturated;
        s(i) = T::from_raw(w.raw);
      }
      filter_.set_x(s);
      return Status::ok;
    }
  }

  /// Update with the model's H and R; z in physical units.
  UpdateResult<T, M> update(const PhysicalMeasurement& z) noexcept {
    return update_core<true>(nullptr, 0, &z, nullptr, 0, nullptr);
  }
  /// Update with this call's R (physical units) instead of the model's.
  UpdateResult<T, M> update(const PhysicalMeasurement& z, const PhysicalMeasurementNoise& R) noexcept {
    return update_core<true>(nullptr, 0, &z, nullptr, 0, &R);
  }
  /// Update with z as words: physical z_k = z(k) 2^exponent.
  UpdateResult<T, M> update_raw(const Measurement& z, int exponent = 0) noexcept {
    return update_core<false>(&z, exponent, nullptr, nullptr, 0, nullptr);
  }
  /// Update with z and this call's R as words: physical R_kl = R(k, l) 2^R_exponent.
  UpdateResult<T, M> update_raw(const Measurement& z, int z_exponent, const MeasurementNoise& R,
                                int R_exponent) noexcept {
    return update_core<false>(&z, z_exponent, nullptr, &R, R_exponent, nullptr);
  }

  // ---- read-back --------------------------------------------------------------------------

  /// The state in physical units.
  PhysicalState x() const noexcept {
    PhysicalState v;
    for (int i = 0; i < N; ++i) v(i) = std::ldexp(to_double(filter_.x()(i)), exponent_of(i));
    return v;
  }
  /// The covariance in physical units.
  PhysicalCovariance P() const noexcept {
    PhysicalCovariance v;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        v(i, j) = std::ldexp(to_double(filter_.P()(i, j)), exponent_of(i) + exponent_of(j) - c_);
      }
    }
    return v;
  }
  /// The stored words: x(i) = x_stored()(i) 2^state_exponent(i),
  /// P(i, j) = P_stored()(i, j) 2^(state_exponent(i) + state_exponent(j) - covariance_exponent()).
  const State& x_stored() const noexcept { return filter_.x(); }
  const Covariance& P_stored() const noexcept { return filter_.P(); }
  int state_exponent(int i) const noexcept { return exponent_of(i); }
  int covariance_exponent() const noexcept { return c_; }
  /// Measurement row k is stored in units of 2^measurement_exponent(k): the innovation and S
  /// of an UpdateResult are stored values (S with the covariance exponent too, like P).
  int measurement_exponent(int k) const noexcept { return f_[static_cast<std::size_t>(k)]; }
  int input_exponent(int l) const noexcept { return g_[static_cast<std::size_t>(l)]; }
  /// The model in the current units: F~, B~, H~ and the model's R~ as stored words, and Q~
  /// rounded to the format (the filter itself adds Q~ through the exact accumulator).
  const typename Filter::Transition& F_stored() const noexcept { return F_; }
  const typename Filter::InputMatrix& B_stored() const noexcept { return B_; }
  const typename Filter::MeasurementMatrix& H_stored() const noexcept { return H_; }
  const MeasurementNoise& R_stored() const noexcept { return R_; }
  Covariance Q_stored() const noexcept {
    if constexpr (scales) {
      Covariance Q;
      for (int i = 0; i < N; ++i) {
        for (int j = 0; j < N; ++j) {
          bool sat = false;
          const std::int64_t w = detail::shift_wide(Qw_[idx(i, j)], -32, sat);
          Q(i, j) = T::from_raw(detail::saturate_int64(w).raw);
        }
      }
      return Q;
    } else {
      return Q_;
    }
  }
  /// The wrapped filter (its x, P, and the options it runs with).
  const Filter& filter() const noexcept { return filter_; }

  /// Fixes state i's unit at 2^exponent (the schedule leaves it there) and re-expresses the
  /// filter in it, lowering the covariance exponent if the state's variance needs it;
  /// release_state_exponent(i) hands it back to the schedule. Status::saturated (and nothing
  /// changed) when the state's value does not fit that unit. No effect on float and double.
  Status fix_state_exponent(int i, int exponent) noexcept {
    if constexpr (scales) {
      const auto si = static_cast<std::size_t>(i);
      auto e = e_;
      e[si] = clamp_exponent(exponent);
      const int de = e[si] - e_[si];
      if (detail::shift_raw(filter_.x()(i).raw(), -de).saturated) return Status::saturated;
      int c = c_;
      const std::int32_t p = filter_.P()(i, i).raw();
      if (p > 0) {  // P~_ii at (e', c') has bit_length(p) + (c' - c) - 2 de bits
        const int allow = c_ + detail::UnitBounds::covariance_bits(N) -
                          detail::bit_length(static_cast<std::uint32_t>(p)) + 2 * de;
        if (allow < c) c = allow;
      }
      e_fixed_[si] = true;
      apply_units(e, c);
      return Status::ok;
    } else {
      (void)i;
      (void)exponent;
      return Status::ok;
    }
  }
  void release_state_exponent(int i) noexcept { e_fixed_[static_cast<std::size_t>(i)] = false; }

  /// Sticky ScalingWarning bits since construction or the last clear.
  std::uint8_t scaling_warnings() const noexcept { return warnings_; }
  void clear_scaling_warnings() noexcept { warnings_ = scaling_ok; }
  const ScalingOptions& scaling_options() const noexcept { return scaling_; }

protected:  // (Scaled<ExtendedKalmanFilter> drives the same machinery with its linearisations)
  using Transition = typename Filter::Transition;
  using InputMatrix = typename Filter::InputMatrix;
  using MeasurementMatrix = typename Filter::MeasurementMatrix;
  using Gain = Eigen::Matrix<T, N, M>;
  static constexpr int kNuSlots = Nu > 0 ? Nu : 1;
  static constexpr int kNone = -1000000;  // "no bound" for the exponent rules

  static constexpr std::size_t idx(int i, int j) noexcept { return static_cast<std::size_t>(i * N + j); }
  int exponent_of(int i) const noexcept { return e_[static_cast<std::size_t>(i)]; }
  int clamp_exponent(int e) noexcept {
    if (e < scaling_.min_exponent) {
      warnings_ |= exponent_limit;
      return scaling_.min_exponent;
    }
    if (e > scaling_.max_exponent) {
      warnings_ |= exponent_limit;
      return scaling_.max_exponent;
    }
    return e;
  }

  static constexpr int frac_bits() noexcept {
    if constexpr (scales) {
      return T::frac_bits;
    } else {
      return 0;
    }
  }

  // ---- the step drivers -------------------------------------------------------------------

  // Physical: the inputs are doubles (host convenience). The word paths (Physical = false) are
  // their own instantiations, so a firmware that steps with words links no floating point.
  // x_next (the scaled EKF): the predicted state f(x, u) as normalised values, stored in the
  // units of the attempt; F_ then holds the Jacobian and u is not used.
  template <bool Physical>
  Status predict_core(const Input* u_raw, int u_exponent, const PhysicalInput* u_phys,
                      const std::array<detail::Normalised, N * N>* call_Q = nullptr,
                      const std::array<detail::Normalised, N>* x_next = nullptr) noexcept {
    if (status_ != Status::ok) return status_;
    if constexpr (!scales) {
      (void)u_raw;
      (void)u_exponent;
      (void)call_Q;
      (void)x_next;
      if constexpr (Nu > 0) {
        if (u_phys) return filter_.predict(F_, B_, u_phys->template cast<T>(), Q_);
        if (u_raw && u_exponent == 0) return filter_.predict(F_, B_, *u_raw, Q_);
        if (u_raw) return filter_.predict(F_, B_, (*u_raw * T(std::ldexp(1.0, u_exponent))).eval(), Q_);
      }
      (void)u_phys;
      return filter_.predict(F_, Q_);
    } else {
      // A failed step restores what the step moved: the accumulated noise always, the units,
      // x and P only when the schedule or a retry moved them (snapshots are taken lazily).
      // A step that succeeds leaves the overflow flag as the caller had it, even when an
      // attempt saturated before a retry; one that saturates leaves it up (sticky).
      const bool flag_before = overflow_flag();
      Snapshot& before = saved_;
      bool moved = false;
      // No schedule here: the units move once per step, before the update (where variances
      // shrink and the gain and the innovation need their room); the predict's growth has the
      // covariance range's headroom, and a predict that still saturates is retried coarser.
      Status s = Status::saturated;
      for (int attempt = 0; attempt <= scaling_.max_retries; ++attempt) {
        const auto acc_before = acc_;
        const Covariance Q = call_Q == nullptr ? release_noise(Qw_) : release_noise(call_noise_words(*call_Q));
        if (x_next != nullptr) {
          bool saturated = false;
          const State x = normalised_to_stored(*x_next, saturated);
          s = saturated ? Status::saturated : filter_.predict_to(x, F_, Q);
        } else if constexpr (Nu > 0) {
          if (u_raw || u_phys) {
            // x~ = F~ x~ + (B u)~ with B u formed from B's 31-bit mantissas and the input as
            // given, rounded once into the state's unit: a B~ word in (1/2, 1] would keep only
            // F bits (16 on Q16.16) and err by |B~ u~| 2^-17 every step, a drift while the input
            // keeps its sign (a fast rotation).
            bool saturated = false;
            const State bu = input_increment<Physical>(u_raw, u_exponent, u_phys, saturated);
            if (!saturated) {
              OverflowScope scope;
              State x = detail::kernel_product(F_, filter_.x());
              x += bu;
              saturated = scope.saturated();
              if (!saturated) s = filter_.predict_to(x, F_, Q);
            }
            if (saturated) s = Status::saturated;
          } else {
            s = filter_.predict(F_, Q);
          }
        } else {
          (void)u_raw;
          (void)u_exponent;
          (void)u_phys;
          s = filter_.predict(F_, Q);
        }
        if (s == Status::ok) break;
        acc_ = acc_before;
        if (s != Status::saturated || attempt == scaling_.max_retries || !scaling_.schedule) break;
        if (!moved) {
          before = snapshot();
          moved = true;
        }
        if (!coarsen_for_retry(/*all=*/true)) break;
        warnings_ |= retried;
      }
      if (s == Status::ok) {
        note_resolution();
        set_overflow_flag(flag_before);
      } else if (moved) {
        restore(before);  // (the accumulator was put back after each failed attempt)
      }
      return s;
    }
  }

  // innovation (the scaled EKF): y = z - h(x) as normalised values, stored in the measurement
  // units of the attempt; H_ then holds the Jacobian and z is not used.
  template <bool Physical>
  UpdateResult<T, M> update_core(const Measurement* z_raw, int z_exponent,
                                 const PhysicalMeasurement* z_phys, const MeasurementNoise* R_raw,
                                 int R_exponent, const PhysicalMeasurementNoise* R_phys,
                                 const std::array<detail::Normalised, M>* innovation = nullptr,
                                 const std::array<detail::Normalised, M * M>* normalised_R = nullptr) noexcept {
    if (status_ != Status::ok) {
      UpdateResult<T, M> r;
      r.status = status_;
      r.innovation.setZero();
      r.S.setZero();
      return r;
    }
    if constexpr (!scales) {
      (void)innovation;
      (void)normalised_R;
      // Words at an exponent: value = word 2^exponent (exact on IEEE types).
      const MeasurementNoise R = R_phys ? R_phys->template cast<T>().eval()
                                        : (R_raw ? (*R_raw * T(std::ldexp(1.0, R_exponent))).eval() : R_);
      if (z_phys) return filter_.update(H_, R, z_phys->template cast<T>().eval());
      if (z_exponent == 0) return filter_.update(H_, R, *z_raw);
      return filter_.update(H_, R, (*z_raw * T(std::ldexp(1.0, z_exponent))).eval());
    } else {
      // This call's R, as normalised constants (z and R words are shifted, never converted).
      std::array<detail::Normalised, M * M> call_R{};
      const std::array<detail::Normalised, M * M>* nR = &nR_;
      if (R_phys || R_raw) {
        for (int k = 0; k < M; ++k) {
          for (int l = 0; l < M; ++l) {
            auto& n = call_R[static_cast<std::size_t>(k * M + l)];
            if constexpr (Physical) {
              bool valid = true;
              n = detail::Normalised::from_double((*R_phys)(k, l), &valid);
              if (!valid) return invalid_update();
            } else {
              n = normalise_word((*R_raw)(k, l).raw(), R_exponent - T::frac_bits);
            }
          }
          if (call_R[static_cast<std::size_t>(k * M + k)].mantissa < 0) return invalid_update();
        }
        nR = &call_R;
      }
      if (normalised_R != nullptr) nR = normalised_R;
      if constexpr (Physical) {
        for (int k = 0; k < M; ++k) {
          if (z_phys != nullptr && !std::isfinite((*z_phys)(k))) return invalid_update();
        }
      }
      const bool flag_before = overflow_flag();  // (as in predict_core)
      Snapshot& before = saved_;
      bool moved = false;
      const auto* call_noise = nR == &nR_ ? nullptr : nR;
      // This call's R sets the measurement units (and bounds c) when its size differs from the
      // R that set them (by an octave on some entry); otherwise the cheap band check decides.
      const bool new_noise = call_noise != nullptr && !same_octaves(*call_noise, unit_R_);
      if (scaling_.schedule && (new_noise || !units_settled())) {
        before = snapshot();
        moved = true;
        if (new_noise) unit_R_ = *call_noise;
        schedule_units(new_noise ? call_noise : nullptr);
      }
      UpdateResult<T, M> r;
      Gain K;
      for (int attempt = 0; attempt <= scaling_.max_retries; ++attempt) {
        bool saturated = false;
        const Measurement z = innovation != nullptr ? normalised_to_stored(*innovation, f_, saturated)
                                                    : to_stored<Physical>(z_raw, z_exponent, z_phys, f_, saturated);
        // The model's R is kept converted (convert_model); this call's R is converted here.
        MeasurementNoise call_R_words;
        if (call_noise != nullptr) call_R_words = convert_noise(*nR, saturated);
        const MeasurementNoise& R = call_noise == nullptr ? R_ : call_R_words;
        if (saturated) {
          r = UpdateResult<T, M>{};
          r.status = Status::saturated;
          r.innovation.setZero();
          r.S.setZero();
        } else {
          r = innovation != nullptr ? filter_.update_with_innovation(H_, R, z, &K) : filter_.update(H_, R, z, K);
          if (call_noise != nullptr || noise_low_) {
            for (int k = 0; k < M; ++k) {
              const bool nonzero = !(*nR)[static_cast<std::size_t>(k * M + k)].is_zero();
              if (nonzero && R(k, k).raw() < (std::int32_t{1} << scaling_.warn_variance_bits)) {
                warnings_ |= noise_low;
              }
            }
          }
        }
        if (r.status != Status::saturated || attempt == scaling_.max_retries || !scaling_.schedule) {
          break;
        }
        // The first retries: the gain of states that set no row's unit (coarsening those
        // shrinks their K~ and leaves H~ and the measurement units; a gain can jump several
        // octaves in one step, e.g. after a long gap); the last one: every state (values,
        // innovation).
        if (!moved) {
          before = snapshot();
          moved = true;
        }
        if (!coarsen_for_retry(/*all=*/saturated || attempt + 1 >= scaling_.max_retries)) break;
        warnings_ |= retried;
      }
      if (r.status == Status::ok) {
        const bool batch_gain = !(filter_.options().sequential_update && M > 1);
        if (batch_gain) {
          gain_ = K;
          have_gain_ = true;
          if (scaling_.schedule) balance_row_units(r, K);
        }
        note_resolution();
        set_overflow_flag(flag_before);
      } else if (moved) {
        restore(before);
      }
      return r;
    }
  }

  /// What a step may change besides the wrapped filter's x and P: restored, bit for bit, when
  /// the step does not succeed (the schedule and the retries move units before the outcome is
  /// known).
  struct Snapshot {
    State x;
    Covariance P;
    std::array<int, N> e;
    std::array<int, M> f, row_offset;
    int c;
    std::array<detail::Normalised, M * M> unit_R;
    std::array<std::int64_t, N * N> acc;
    Gain gain;
    bool have_gain;
  };
  Snapshot snapshot() const noexcept {
    return Snapshot{filter_.x(), filter_.P(), e_, f_, row_offset_, c_, unit_R_, acc_, gain_, have_gain_};
  }
  void restore(const Snapshot& s) noexcept {
    const bool same_R = same_octaves(s.unit_R, unit_R_);
    unit_R_ = s.unit_R;
    row_offset_ = s.row_offset;
    // (a scaled EKF restores its H before this, so derive_units() finds the snapshot's f)
    if (s.e != e_ || s.c != c_ || !same_R || s.f != f_) {
      e_ = s.e;
      c_ = s.c;
      derive_units();
      convert_model();
    }
    filter_.set_x(s.x);
    filter_.set_P(s.P);
    acc_ = s.acc;
    gain_ = s.gain;
    have_gain_ = s.have_gain;
  }

  UpdateResult<T, M> invalid_update() const noexcept { return invalid_update_with(Status::invalid_input); }
  UpdateResult<T, M> invalid_update_with(Status status) const noexcept {
    UpdateResult<T, M> r;
    r.status = status;
    r.innovation.setZero();
    r.S.setZero();
    return r;
  }

  // ---- conversions (fixed point) ----------------------------------------------------------

  /// A raw word of value word 2^value_exponent as a normalised constant (exact, integer only).
  static detail::Normalised normalise_word(std::int32_t word, int value_exponent) noexcept {
    return IntegerFloat::from_word(word, value_exponent).to_normalised();
  }

  /// Normalised values (a scaled EKF's f(x) or innovation) as words in the units 2^units[k]:
  /// one rounding each; `saturated` is set if an entry does not fit.
  template <std::size_t Rows, std::size_t Units>
  Eigen::Matrix<T, static_cast<int>(Rows), 1> normalised_to_stored(const std::array<detail::Normalised, Rows>& v,
                                                                   const std::array<int, Units>& units,
                                                                   bool& saturated) const noexcept {
    Eigen::Matrix<T, static_cast<int>(Rows), 1> w;
    for (int k = 0; k < static_cast<int>(Rows); ++k) {
      const auto r = v[static_cast<std::size_t>(k)].template to_raw<T::frac_bits>(units[static_cast<std::size_t>(k)]);
      saturated = saturated || r.saturated;
      w(k) = T::from_raw(r.raw);
    }
    return w;
  }
  State normalised_to_stored(const std::array<detail::Normalised, N>& v, bool& saturated) const noexcept {
    return normalised_to_stored(v, e_, saturated);
  }

  /// (B u)~_i = sum_l B_il u_l 2^-e_i: each product exact (a 31-bit mantissa times the input
  /// word, or its normalised double), summed 16 bits below the ulp, rounded once. `saturated`
  /// when it does not fit a word.
  template <bool Physical>
  State input_increment(const Input* u_raw, int u_exponent, const PhysicalInput* u_phys,
                        bool& saturated) const noexcept {
    constexpr int FB = T::frac_bits;
    constexpr int guard = 16;
    std::array<detail::Normalised, kNuSlots> nu{};
    for (int l = 0; l < Nu; ++l) {
      if constexpr (Physical) {
        (void)u_raw;
        (void)u_exponent;
        nu[static_cast<std::size_t>(l)] = detail::Normalised::from_double((*u_phys)(l));
      } else {
        (void)u_phys;
        nu[static_cast<std::size_t>(l)] = normalise_word((*u_raw)(l).raw(), u_exponent - FB);
      }
    }
    constexpr std::uint64_t limit = std::uint64_t{1} << (31 + guard);  // beyond: no word holds it
    State v;
    for (int i = 0; i < N; ++i) {
      std::int64_t sum = 0;  // |sum| <= Nu 2^47
      for (int l = 0; l < Nu; ++l) {
        const auto& b = nB_[static_cast<std::size_t>(i * kNuSlots + l)];
        const auto& u = nu[static_cast<std::size_t>(l)];
        if (b.is_zero() || u.is_zero()) continue;
        const std::uint64_t p = static_cast<std::uint64_t>(detail::magnitude32(b.mantissa)) *
                                detail::magnitude32(u.mantissa);
        std::uint64_t m = detail::shift_magnitude(p, b.exponent + u.exponent + FB + guard - exponent_of(i));
        if (m > limit) {
          saturated = true;
          m = limit;
        }
        const bool negative = (b.mantissa < 0) != (u.mantissa < 0);
        sum += negative ? -static_cast<std::int64_t>(m) : static_cast<std::int64_t>(m);
      }
      const auto r = detail::saturate_signed_magnitude(detail::shift_magnitude(detail::magnitude64(sum), -guard), sum < 0);
      saturated = saturated || r.saturated;
      v(i) = T::from_raw(r.raw);
    }
    return v;
  }

  /// Inputs or measurements in their stored units 2^units[k]: from doubles (Physical), or from
  /// words of value word 2^exponent by a shift. `saturated` is set if an entry does not fit.
  template <bool Physical, int Rows, std::size_t Units>
  Eigen::Matrix<T, Rows, 1> to_stored(const Eigen::Matrix<T, Rows, 1>* words, int exponent,
                                      const Eigen::Matrix<double, Rows, 1>* physical,
                                      const std::array<int, Units>& units, bool& saturated) const noexcept {
    Eigen::Matrix<T, Rows, 1> v;
    for (int k = 0; k < Rows; ++k) {
      const int unit = units[static_cast<std::size_t>(k)];
      detail::RawResult w{0, false};
      if constexpr (Physical) {
        (void)words;
        (void)exponent;
        w = detail::fixed_from_double<T::frac_bits>(std::ldexp((*physical)(k), -unit));
      } else {
        (void)physical;
        w = detail::shift_raw((*words)(k).raw(), exponent - unit);
      }
      saturated = saturated || w.saturated;
      v(k) = T::from_raw(w.raw);
    }
    return v;
  }

  MeasurementNoise convert_noise(const std::array<detail::Normalised, M * M>& nR,
                                 bool& saturated) const noexcept {
    MeasurementNoise R;
    for (int k = 0; k < M; ++k) {
      for (int l = 0; l < M; ++l) {
        const auto w = nR[static_cast<std::size_t>(k * M + l)].template to_raw<T::frac_bits>(
            f_[static_cast<std::size_t>(k)] + f_[static_cast<std::size_t>(l)] - c_);
        saturated = saturated || w.saturated;
        R(k, l) = T::from_raw(w.raw);
      }
    }
    return R;
  }

  /// F~, B~, H~, R~ and the extended Q~ in the current units, each from its normalised constant.
  void convert_model() noexcept {
    constexpr int FB = T::frac_bits;
    for (int i = 0; i < N; ++i) {
      const int ei = exponent_of(i);
      for (int j = 0; j < N; ++j) {
        F_(i, j) = T::from_raw(nF_[idx(i, j)].template to_raw<FB>(ei - exponent_of(j)).raw);
        bool sat = false;
        Qw_[idx(i, j)] = nQ_[idx(i, j)].template to_wide<FB>(ei + exponent_of(j) - c_, sat);
      }
      for (int l = 0; l < Nu; ++l) {
        B_(i, l) = T::from_raw(
            nB_[static_cast<std::size_t>(i * kNuSlots + l)].template to_raw<FB>(ei - g_[static_cast<std::size_t>(l)]).raw);
      }
    }
    for (int k = 0; k < M; ++k) {
      for (int j = 0; j < N; ++j) {
        H_(k, j) = T::from_raw(
            nH_[static_cast<std::size_t>(k * N + j)].template to_raw<FB>(f_[static_cast<std::size_t>(k)] - exponent_of(j)).raw);
      }
    }
    bool saturated = false;
    R_ = convert_noise(nR_, saturated);
    noise_low_ = false;  // the model's R~ below the warning level (checked at each update)
    for (int k = 0; k < M; ++k) {
      const bool nonzero = !nR_[static_cast<std::size_t>(k * M + k)].is_zero();
      noise_low_ = noise_low_ || (nonzero && R_(k, k).raw() < (std::int32_t{1} << scaling_.warn_variance_bits));
    }
    noise_limit_ = noise_covariance_limit(unit_R_);
    cache_unit_bounds();
    filter_.set_stored_gate(n_gate_.is_zero() ? T(0) : T::from_raw(n_gate_.template to_raw<FB>(c_).raw));
  }

  /// f_k: the finest unit with |H~_kj| <= 1 (H~_kj = H_kj 2^(e_j - f_k)); g_l: the coarsest
  /// with |B~_il| <= 1 (B~_il = B_il 2^(g_l - e_i)). Rows and columns of zeros keep 0.
  void derive_units() noexcept {
    for (int k = 0; k < M; ++k) {
      int f = kNone;
      for (int j = 0; j < N; ++j) {
        const auto& h = nH_[static_cast<std::size_t>(k * N + j)];
        if (!h.is_zero()) {
          const int need = exponent_of(j) + detail::log2_ceil(h);
          if (need > f) f = need;
        }
      }
      if (f != kNone && row_offset_[static_cast<std::size_t>(k)] > 0) f = offset_row_unit(k, f);
      // R~_kk = R_kk 2^(c - 2 f_k) inside covariance_bits at the nominal c: a noisy row takes
      // a coarser unit (H~ below 1) rather than lowering c for every state. (At the current c
      // the rule would be circular: a c lowered once would set f, and f would hold c down.)
      const auto& r = unit_R_[static_cast<std::size_t>(k * M + k)];
      if (!r.is_zero()) {
        const int nominal = detail::UnitBounds::covariance_exponent(N, T::frac_bits);
        const int need = detail::ceil_half(r.log2_floor() + 1 + T::frac_bits + nominal -
                                           detail::UnitBounds::covariance_bits(N));
        if (f == kNone || need > f) f = need;
      }
      f_[static_cast<std::size_t>(k)] = f == kNone ? 0 : f;
    }
    // Rows correlated through R share the coarsest of their units: the L D L^T factor of S
    // then holds the physical ratios S_kl / S_ll (in different units they scale by
    // 2^(f_l - f_k) and leave Q1.31's range).
    for (int pass = 0; pass + 1 < M; ++pass) {
      for (int k = 0; k < M; ++k) {
        for (int l = 0; l < M; ++l) {
          if (k == l || unit_R_[static_cast<std::size_t>(k * M + l)].is_zero()) continue;
          auto& fk = f_[static_cast<std::size_t>(k)];
          const int fl = f_[static_cast<std::size_t>(l)];
          if (fl > fk) fk = fl;
        }
      }
    }
    for (int l = 0; l < Nu; ++l) {
      int g = -kNone;
      for (int i = 0; i < N; ++i) {
        const auto& b = nB_[static_cast<std::size_t>(i * kNuSlots + l)];
        if (!b.is_zero()) {
          const int allow = exponent_of(i) - detail::log2_ceil(b);
          if (allow < g) g = allow;
        }
      }
      g_[static_cast<std::size_t>(l)] = g == -kNone ? 0 : g;
    }
  }

  /// Row k's unit coarsened by its gain-balance offset (balance_row_units()) from f_H, the
  /// finest unit with |H~| <= 1: H~ keeps min_coefficient_bits significant bits (any number of
  /// octaves when every entry of the row is a power of two, exact in every unit) and R~_kk
  /// keeps 2^warn_variance_bits ulp.
  int offset_row_unit(int k, int f_H) const noexcept {
    constexpr int FB = T::frac_bits;
    bool exact = true;
    for (int j = 0; j < N; ++j) {
      const auto& h = nH_[static_cast<std::size_t>(k * N + j)];
      exact = exact && (h.is_zero() || detail::magnitude32(h.mantissa) == (std::uint32_t{1} << 30));
    }
    int d = row_offset_[static_cast<std::size_t>(k)];
    const int cap = exact ? FB - 1 : FB - scaling_.min_coefficient_bits;
    if (d > cap) d = cap;
    int f = f_H + d;
    const auto& r = unit_R_[static_cast<std::size_t>(k * M + k)];
    if (!r.is_zero()) {  // raw R~ = R 2^(FB + c - 2 f) >= 2^warn_variance_bits
      const int f_max = detail::floor_half(r.log2_floor() + FB + c_ - scaling_.warn_variance_bits);
      if (f > f_max) f = f_max > f_H ? f_max : f_H;
    }
    return f;
  }

  /// Formats with integer bits (Q16.16): an update adds K~ y~ to x~, and both factors carry a
  /// rounding of 2^-(F+1). In the finest measurement unit (H~ near 1) a precise state and a
  /// noisy measurement give K~ = K of a few ulp (a tilt KF at 285 Hz: K ~ 1e-3, 6 bits) while
  /// y~ has room to spare: the update's rounding, 2^-(F+1) (|y~| + |K~|), is dominated by K~
  /// and does not average out while the innovation keeps its sign (a fast rotation). Moving
  /// row k's unit by d scales its gains by 2^d and its innovation by 2^-d; the rounding is
  /// least when |K~| is near the innovation's standard deviation sqrt(S~_kk 2^-c). From the
  /// last update's gain of the state that sets the row (its largest |H~|) and S~, in bit
  /// lengths: d = ((L_S - F - c) - 2 (L_K - F)) / 4, applied when it is 2 or more either way.
  /// Q1.31 keeps the finest unit (|K~| < 1 binds there, and small values keep their bits).
  template <class Result>
  void balance_row_units(const Result& r, const Gain& K) noexcept {
    constexpr int FB = T::frac_bits;
    if constexpr (FB >= 31) {
      (void)r;
      (void)K;
    } else {
      bool moved = false;
      for (int k = 0; k < M; ++k) {
        int top = -1;
        std::uint32_t h_max = 0;
        for (int j = 0; j < N; ++j) {
          const std::uint32_t h = detail::magnitude32(H_(k, j).raw());
          if (h > h_max) {
            h_max = h;
            top = j;
          }
        }
        if (top < 0) continue;
        const int lk = detail::bit_length(detail::magnitude32(K(top, k).raw()));
        const std::int32_t s = r.S(k, k).raw();
        const int ls = s > 0 ? detail::bit_length(static_cast<std::uint32_t>(s)) : 0;
        if (lk == 0 || ls == 0) continue;
        const int d = detail::floor_quarter((ls - FB - c_) - 2 * (lk - FB));
        if (d > -2 && d < 2) continue;
        int& offset = row_offset_[static_cast<std::size_t>(k)];
        const int next = offset + d > 0 ? offset + d : 0;
        moved = moved || next != offset;
        offset = next;
      }
      if (moved) rederive_measurement_units();
    }
  }

  // ---- the unit schedule ------------------------------------------------------------------

  /// Set-up: each state's unit from its extent |x0| + 4 sqrt(P0_ii) (a quarter of the range at
  /// most, with the refinement margin), then the covariance exponent from P0, Q and R.
  void choose_initial_units(const PhysicalState& x0, const PhysicalCovariance& P0) noexcept {
    constexpr int FB = T::frac_bits;
    for (int i = 0; i < N; ++i) {
      if (e_fixed_[static_cast<std::size_t>(i)]) continue;
      // sigma~ = 2^sigma_bits raw: e = log2(sigma) + F - sigma_bits; the extent
      // |x0| + 4 sigma at most 2^(value_bits - 1) raw.
      const double sigma = std::sqrt(P0(i, i));
      const double extent = std::fabs(x0(i)) + 4.0 * sigma;
      int e = 0;
      if (sigma > 0.0) {
        int l = 0;
        std::frexp(sigma, &l);  // sigma < 2^l
        e = l + FB - detail::UnitBounds::sigma_bits;
      }
      if (extent > 0.0) {
        int l = 0;
        std::frexp(extent, &l);
        const int need = l - (detail::UnitBounds::value_bits - 1 - FB);
        if (sigma == 0.0 || need > e) e = need;
      }
      e_[static_cast<std::size_t>(i)] = clamp_exponent(e);
    }
    derive_units();
    // c: the nominal exponent, lower if a diagonal of P0, Q~ or R~ would not fit.
    const int pb = detail::UnitBounds::covariance_bits(N);
    int c = detail::UnitBounds::covariance_exponent(N, FB);
    for (int i = 0; i < N; ++i) {
      if (P0(i, i) > 0.0) {
        int l = 0;
        std::frexp(P0(i, i), &l);  // P0_ii < 2^l: raw < 2^(l + FB + c - 2 e_i)
        const int allow = pb - l - FB + 2 * exponent_of(i);
        if (allow < c) c = allow;
      }
    }
    const int from_noise = noise_covariance_limit(unit_R_);
    if (from_noise < c) c = from_noise;
    c_ = clamp_exponent(c);
    convert_model();
  }

  /// The largest c with every diagonal of Q~ and R~ inside covariance_bits (current e, f).
  int noise_covariance_limit(const std::array<detail::Normalised, M * M>& nR) const noexcept {
    constexpr int FB = T::frac_bits;
    const int pb = detail::UnitBounds::covariance_bits(N);
    int c = -kNone;
    for (int k = 0; k < M; ++k) {
      const auto& r = nR[static_cast<std::size_t>(k * M + k)];
      if (!r.is_zero()) {  // raw = R 2^(FB + c - 2 f) < 2^(log2_floor + 1 + FB + c - 2 f)
        const int allow = pb - (r.log2_floor() + 1) - FB + 2 * f_[static_cast<std::size_t>(k)];
        if (allow < c) c = allow;
      }
    }
    for (int i = 0; i < N; ++i) {
      const auto& q = nQ_[idx(i, i)];
      if (!q.is_zero()) {
        const int allow = pb - (q.log2_floor() + 1) - FB + 2 * exponent_of(i);
        if (allow < c) c = allow;
      }
    }
    return c;
  }

  /// The rules of the header comment on the current stored state; applies the new units if any
  /// changed. nR: the R of the coming update (its diagonal bounds c).
  void schedule_units(const std::array<detail::Normalised, M * M>* nR = nullptr) noexcept {
    constexpr int FB = T::frac_bits;
    using Bounds = detail::UnitBounds;
    const State& x = filter_.x();
    const Covariance& P = filter_.P();
    std::array<int, N> e = e_;
    std::array<bool, N> own_refine{};  // the state's own rules (not F's) allow a finer unit
    // The rules couple the states through F's coefficients: a few passes reach the fixed point
    // (every rule is a lower bound on e_i, so the passes only coarsen after the first).
    for (int pass = 0; pass < (N > 1 ? 2 : 1); ++pass) {
      for (int i = 0; i < N; ++i) {
        const auto si = static_cast<std::size_t>(i);
        if (e_fixed_[si]) continue;
        const int ei = e_[si];  // x and P are stored at e_ (not at the provisional e)
        int must = detail::extent_exponent(ei, x(i).raw(), P(i, i).raw(), c_, FB, Bounds::value_bits, kNone);
        int refine =
            detail::extent_exponent(ei, x(i).raw(), P(i, i).raw(), c_, FB, Bounds::value_bits - 1, kNone);
        {  // sigma~ in (2^(sigma_bits - 1), 2^(sigma_bits + 1)] raw unless the value needs more
          const int m = detail::sigma_exponent(ei, P(i, i).raw(), c_, FB, Bounds::sigma_bits + 1, kNone);
          const int r = detail::sigma_exponent(ei, P(i, i).raw(), c_, FB, Bounds::sigma_bits, kNone);
          if (m > must) must = m;
          if (r > refine) refine = r;
        }
        const auto bound = [&](int m, int r) {
          if (m > must) must = m;
          if (r > refine) refine = r;
        };
        if (have_gain_) {  // |K~_ij| = |K_ij| 2^(f_j - e_i), rows j whose unit i does not set
          for (int j = 0; j < M; ++j) {
            if (sets_row_unit(i, j)) continue;
            const int lk = detail::bit_length(detail::magnitude32(gain_(i, j).raw()));
            if (lk > 0) bound(ei + lk - Bounds::gain_bits, ei + lk - (Bounds::gain_bits - 1));
          }
        }
        own_refine[si] = must == kNone || must <= ei ? (refine != kNone && refine < ei) : false;
        const CoefficientBounds cb = coefficient_bounds(i, e);
        bound(cb.must, cb.refine);
        int next = ei;
        if (must != kNone && must > ei) {
          next = must;  // a bound is broken: coarsen
        } else if (refine != kNone && refine < ei) {
          next = refine;  // every bound holds with its margin at a finer unit
        }
        e[si] = clamp_exponent(next);
      }
    }
    if constexpr (N > 1) {
      // F's coefficient rules bound the states' exponents relative to each other, so two states
      // coupled both ways (F_ik and F_ki both non-zero, e.g. a pendulum) may each be unable to
      // refine alone while refining both leaves every F~ as it is: when every free state's own
      // rules ask for a finer unit and nothing else moved, all of them refine by one octave
      // together, if the coefficient rules still hold for the new units.
      bool joint = e == e_;
      bool any = false;
      for (int i = 0; i < N && joint; ++i) {
        const auto si = static_cast<std::size_t>(i);
        if (e_fixed_[si]) continue;
        any = true;
        joint = own_refine[si];
      }
      if (joint && any) {
        std::array<int, N> finer = e_;
        for (int i = 0; i < N; ++i) {
          if (!e_fixed_[static_cast<std::size_t>(i)]) finer[static_cast<std::size_t>(i)] = clamp_exponent(e_[static_cast<std::size_t>(i)] - 1);
        }
        bool holds = true;
        for (int i = 0; i < N && holds; ++i) {
          if (e_fixed_[static_cast<std::size_t>(i)]) continue;
          const CoefficientBounds cb = coefficient_bounds(i, finer);
          holds = cb.must == kNone || cb.must <= finer[static_cast<std::size_t>(i)];
        }
        if (holds) e = finer;
      }
    }
    // Covariance exponent for the new state units.
    const int pb = Bounds::covariance_bits(N);
    int c_max = -kNone;
    for (int i = 0; i < N; ++i) {
      const std::int32_t p = P(i, i).raw();
      if (p > 0) {
        const int de = e[static_cast<std::size_t>(i)] - e_[static_cast<std::size_t>(i)];
        const int allow = c_ + pb - detail::bit_length(static_cast<std::uint32_t>(p)) + 2 * de;
        if (allow < c_max) c_max = allow;
      }
    }
    int from_noise = noise_limit_;  // the model's noise in the current units (cached)
    if (nR != nullptr || e != e_) {
      const auto saved_e = e_;
      const auto saved_f = f_;
      e_ = e;
      derive_units();  // f for the noise bound
      from_noise = noise_covariance_limit(nR ? *nR : unit_R_);
      e_ = saved_e;
      f_ = saved_f;
    }
    if (from_noise < c_max) c_max = from_noise;
    // c: the nominal exponent of UnitBounds (sigma~ near 2^sigma_bits puts P~ there), lower
    // only while a diagonal (a state whose unit is fixed, or Q~, R~) would leave the range.
    const int nominal = Bounds::covariance_exponent(N, FB);
    int c = c_max < nominal ? c_max : nominal;
    if (c > c_ && c < c_ + 2 && c != nominal) c = c_;  // raise with a factor 4 to spare
    c = clamp_exponent(c);
    if (e != e_ || c != c_) {
      apply_units(e, c);
    } else if (nR != nullptr) {
      rederive_measurement_units();  // a new R bounds the measurement units and c
    }
  }

  /// The schedule's per-state rules on the current words, with the transition-coefficient
  /// bounds cached at the last change of units: true when no unit would move (the common
  /// case, a few compares per state), so the full schedule runs only when a band is left.
  bool units_settled() const noexcept {
    constexpr int FB = T::frac_bits;
    using Bounds = detail::UnitBounds;
    const int pb = Bounds::covariance_bits(N);
    const int nominal = Bounds::covariance_exponent(N, FB);
    if (c_ < (noise_limit_ < nominal ? noise_limit_ : nominal)) return false;  // c may rise
    // The rules of schedule_units() as thresholds on bit lengths (unit_rules.hpp): with
    // L_x = bit_length |x~_i|, L_p = bit_length P~_ii,
    //   coarsen when L_x >= value_bits or L_p >= 2 sigma_bits + 3 - F + c (sigma above
    //   2^(sigma_bits + 1); the extent's sigma term is looser) or a coefficient forces it;
    //   refine when L_x <= value_bits - 3, L_p <= 2 sigma_bits - 2 - F + c (or P~_ii = 0), the
    //   coefficients allow it and every free row's gain has L_k <= gain_bits - 2.
    const int lp_high = 2 * Bounds::sigma_bits + 3 - FB + c_;
    const int lp_low = 2 * Bounds::sigma_bits - 2 - FB + c_;
    const State& x = filter_.x();
    const Covariance& P = filter_.P();
    bool all_want = true, any_free = false;
    for (int i = 0; i < N; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const std::int32_t p = P(i, i).raw();
      const int lp = p > 0 ? detail::bit_length(static_cast<std::uint32_t>(p)) : 0;
      if (lp > pb) return false;
      if (e_fixed_[si]) continue;
      any_free = true;
      const int ei = e_[si];
      const int lx = detail::bit_length(detail::magnitude32(x(i).raw()));
      if (lx >= Bounds::value_bits || lp >= lp_high || coefficient_must_[si] > ei) return false;
      all_want = all_want && !(lx > Bounds::value_bits - 3 || lp > lp_low || (lx == 0 && lp == 0));
      if (lx > Bounds::value_bits - 3 || lp > lp_low || coefficient_refine_[si] >= ei) continue;
      if (lx == 0 && lp == 0 && coefficient_refine_[si] == kNone) continue;  // nothing bounds it
      bool gain_blocks = false;
      if (have_gain_) {
        for (int j = 0; j < M; ++j) {
          if (!row_free_[si * M + static_cast<std::size_t>(j)]) continue;
          const int lk = detail::bit_length(detail::magnitude32(gain_(i, j).raw()));
          gain_blocks = gain_blocks || lk > Bounds::gain_bits - 2;
        }
      }
      if (!gain_blocks) return false;  // a finer unit is allowed
    }
    // Every free state's own rules want a finer unit, but F's coefficients hold some of them:
    // the schedule decides whether they can refine together (schedule_units()).
    return !(N > 1 && all_want && any_free);
  }

  /// The transition-coefficient rules' lower bounds on state i's exponent, given the other
  /// states' exponents e (kNone: no bound):
  ///   column i: F~_ki = F_ki 2^(e_i - e_k) keeps min_coefficient_bits significant bits (raw
  ///             >= 2^(log2_floor + FB + e_i - e_k)), one bit of hysteresis for refining;
  ///   row i:    F~_ik = F_ik 2^(e_k - e_i) <= 2^(coefficient_bits - FB).
  struct CoefficientBounds {
    int must = kNone, refine = kNone;
  };
  CoefficientBounds coefficient_bounds(int i, const std::array<int, N>& e) const noexcept {
    constexpr int FB = T::frac_bits;
    using Bounds = detail::UnitBounds;
    CoefficientBounds b;
    const auto bound = [&](int m, int r) {
      if (m > b.must) b.must = m;
      if (r > b.refine) b.refine = r;
    };
    for (int k = 0; k < N; ++k) {
      if (k == i) continue;
      const int ek = e[static_cast<std::size_t>(k)];
      const auto& fc = nF_[idx(k, i)];
      if (!fc.is_zero()) {
        const int r = scaling_.min_coefficient_bits - FB - fc.log2_floor() + ek;
        bound(r - 1, r);
      }
      const auto& fr = nF_[idx(i, k)];
      if (!fr.is_zero()) {
        const int m = ek + detail::log2_ceil(fr) - (Bounds::coefficient_bits - FB);
        bound(m, m + 1);
      }
    }
    return b;
  }

  /// After a change of H or of the R that sets the units (same state units): the measurement
  /// units from derive_units(); if one moved, every word is re-expressed (apply_units),
  /// otherwise only the noise bound on c and which rows leave a state free are refreshed.
  void rederive_measurement_units() noexcept {
    const auto f_before = f_;
    derive_units();
    if (f_ != f_before) {
      f_ = f_before;
      apply_units(e_, c_);
      return;
    }
    noise_limit_ = noise_covariance_limit(unit_R_);
    cache_row_free();
  }

  void cache_row_free() noexcept {
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < M; ++j) {
        row_free_[static_cast<std::size_t>(i * M + j)] = !sets_row_unit(i, j);
      }
    }
  }

  /// The coefficient rules' bounds on each state's exponent and which rows leave a state free
  /// (its unit does not set theirs), for the current units (units_settled()).
  void cache_unit_bounds() noexcept {
    cache_row_free();
    for (int i = 0; i < N; ++i) {
      const CoefficientBounds cb = coefficient_bounds(i, e_);
      coefficient_must_[static_cast<std::size_t>(i)] = cb.must;
      coefficient_refine_[static_cast<std::size_t>(i)] = cb.refine;
      for (int k = 0; k < N; ++k) {  // F~_ik stored with fewer than min_coefficient_bits bits
        if (k == i || nF_[idx(i, k)].is_zero()) continue;
        const std::uint32_t f = detail::magnitude32(F_(i, k).raw());
        if (f < (std::uint32_t{1} << (scaling_.min_coefficient_bits - 1))) warnings_ |= coefficient_low;
      }
    }
  }

  /// Whether two sets of constants (two R's, two Jacobians) have the same zero pattern and the
  /// same octave (floor log2) on every entry: the unit rules then give the same units and
  /// bounds.
  template <std::size_t K>
  static bool same_octaves(const std::array<detail::Normalised, K>& a,
                           const std::array<detail::Normalised, K>& b) noexcept {
    for (std::size_t k = 0; k < K; ++k) {
      if (a[k].is_zero() != b[k].is_zero()) return false;
      if (!a[k].is_zero() && a[k].log2_floor() != b[k].log2_floor()) return false;
    }
    return true;
  }

  /// Whether state i's unit sets row j's unit (H~_ji is the row's largest coefficient): then
  /// coarsening the state coarsens the row with it, and K~_ij = K_ij 2^(f_j - e_i) does not
  /// move (K~_ij H~_ji <= 1 bounds it instead).
  bool sets_row_unit(int i, int j) const noexcept {
    const auto& h = nH_[static_cast<std::size_t>(j * N + i)];
    return !h.is_zero() && exponent_of(i) + detail::log2_ceil(h) == f_[static_cast<std::size_t>(j)];
  }

  /// Coarsens for a retry: every state (all), or else the states whose unit sets no row's unit
  /// (their gains shrink, the measurement units stay), or if there are none those that leave
  /// some row's unit to another state. False when nothing could be coarsened.
  bool coarsen_for_retry(bool all) noexcept {
    std::array<int, N> sets{};  // rows whose unit state i sets
    bool any_free = false;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < M; ++j) sets[static_cast<std::size_t>(i)] += sets_row_unit(i, j) ? 1 : 0;
      any_free = any_free || sets[static_cast<std::size_t>(i)] == 0;
    }
    auto e = e_;
    bool any = false;
    for (int i = 0; i < N; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (e_fixed_[si] || e_[si] >= scaling_.max_exponent) continue;
      const bool chosen = all || (any_free ? sets[si] == 0 : sets[si] < M);
      if (chosen) {
        ++e[si];
        any = true;
      }
    }
    if (!any) return false;
    apply_units(e, c_);
    return true;
  }

  /// Re-expresses x, P and the accumulated noise in the units (e, c), and the model with them:
  /// x~_i by 2^(e_i - e'_i), P~_ij and the accumulator by 2^((c' - c) - (e'_i - e_i) - (e'_j - e_j)).
  void apply_units(const std::array<int, N>& e, int c) noexcept {
    State x = filter_.x();
    Covariance P = filter_.P();
    for (int i = 0; i < N; ++i) {
      const int di = e[static_cast<std::size_t>(i)] - e_[static_cast<std::size_t>(i)];
      x(i) = T::from_raw(detail::shift_raw(x(i).raw(), -di).raw);
      for (int j = 0; j < N; ++j) {
        const int dj = e[static_cast<std::size_t>(j)] - e_[static_cast<std::size_t>(j)];
        const int shift = (c - c_) - di - dj;
        P(i, j) = T::from_raw(detail::shift_raw(P(i, j).raw(), shift).raw);
        bool sat = false;
        acc_[idx(i, j)] = detail::shift_wide(acc_[idx(i, j)], shift, sat);
      }
    }
    const auto f_before = f_;
    const auto e_before = e_;
    e_ = e;
    c_ = c;
    derive_units();
    convert_model();
    filter_.set_x(x);
    filter_.set_P(P);
    // The last gain in the new units: K~_ij = K_ij 2^(f_j - e_i).
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < M; ++j) {
        const int shift = (f_[static_cast<std::size_t>(j)] - f_before[static_cast<std::size_t>(j)]) -
                          (e_[static_cast<std::size_t>(i)] - e_before[static_cast<std::size_t>(i)]);
        gain_(i, j) = T::from_raw(detail::shift_raw(gain_(i, j).raw(), shift).raw);
      }
    }
  }

  /// This call's process noise in the current units, 32 bits below the ulp (release_noise()).
  std::array<std::int64_t, N * N> call_noise_words(const std::array<detail::Normalised, N * N>& nQ) const noexcept {
    std::array<std::int64_t, N * N> w{};
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        bool sat = false;
        w[idx(i, j)] = nQ[idx(i, j)].template to_wide<T::frac_bits>(exponent_of(i) + exponent_of(j) - c_, sat);
      }
    }
    return w;
  }

  /// Adds this step's process noise to the accumulator and takes out what is released
  /// (ScalingOptions::release_noise_bits): diagonal i when it has reached the threshold or is
  /// never small, off-diagonal (i, j) when both i and j are released. Truncation toward minus
  /// infinity; the remainder (below one ulp) stays, so the released sum is exact to one ulp.
  Covariance release_noise(const std::array<std::int64_t, N * N>& Qw) noexcept {
    const std::int64_t threshold = std::int64_t{1} << (32 + scaling_.release_noise_bits);
    std::array<bool, N> released{};
    for (int i = 0; i < N; ++i) {
      std::int64_t& a = acc_[idx(i, i)];
      a += Qw[idx(i, i)];
      released[static_cast<std::size_t>(i)] = a >= threshold;
    }
    Covariance Q;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        if (Qw[idx(i, j)] == 0 && acc_[idx(i, j)] == 0) continue;  // Q(i, j) stays 0
        std::int64_t& a = acc_[idx(i, j)];
        if (i != j) a += Qw[idx(i, j)];
        const bool out = released[static_cast<std::size_t>(i)] && released[static_cast<std::size_t>(j)];
        std::int32_t word = 0;
        if (out) {
          std::int64_t w = a >> 32;  // floor
          if (w > detail::raw_max) w = detail::raw_max;
          if (w < detail::raw_min) w = detail::raw_min;
          word = static_cast<std::int32_t>(w);
          a -= static_cast<std::int64_t>(word) * (std::int64_t{1} << 32);
        }
        Q(i, j) = T::from_raw(word);
      }
    }
    return Q;
  }

  /// Sets the resolution warnings after a successful step.
  /// (coefficient_low is decided when the units change: cache_unit_bounds().)
  void note_resolution() noexcept {
    const std::int32_t low = std::int32_t{1} << scaling_.warn_variance_bits;
    for (int i = 0; i < N; ++i) {
      if (filter_.P()(i, i).raw() < low) warnings_ |= variance_low;
    }
  }

  detail::ScaledKalmanCore<T, N, M, Nu> filter_;
  ScalingOptions scaling_;
  Status status_ = Status::ok;
  bool model_valid_ = false;  // the last set_model() succeeded
  std::uint8_t warnings_ = scaling_ok;

  // The model as normalised constants (fixed point), row-major.
  std::array<detail::Normalised, N * N> nF_{}, nQ_{};
  std::array<detail::Normalised, N * kNuSlots> nB_{};
  std::array<detail::Normalised, M * N> nH_{};
  std::array<detail::Normalised, M * M> nR_{};
  std::array<detail::Normalised, M * M> unit_R_{};  // the R that sets f (the model's, or the
                                                    // last update's own R)
  detail::Normalised n_gate_{};

  // The model in the current units.
  Transition F_ = Transition::Zero();
  InputMatrix B_ = InputMatrix::Zero();
  Covariance Q_ = Covariance::Zero();  // float/double only (fixed point releases from acc_)
  MeasurementMatrix H_ = MeasurementMatrix::Zero();
  MeasurementNoise R_ = MeasurementNoise::Zero();
  std::array<std::int64_t, N * N> Qw_{};   // Q~ 2^(FB + 32): 32 bits below the ulp
  std::array<std::int64_t, N * N> acc_{};  // accumulated, not yet released noise (same words)

  std::array<int, N> e_{};
  std::array<bool, N> e_fixed_{};
  std::array<int, M> f_{};
  std::array<int, M> row_offset_{};  // octaves of f above the finest (balance_row_units)
  std::array<int, kNuSlots> g_{};
  int c_ = 0;
  int noise_limit_ = 0;  // noise_covariance_limit(unit_R_) in the current units
  bool noise_low_ = false;
  Snapshot saved_{};  // what a step restores if it fails (filled only when a step moves units)
  std::array<int, N> coefficient_must_{}, coefficient_refine_{};  // cache_unit_bounds()
  std::array<bool, N * M> row_free_{};
  Gain gain_ = Gain::Zero();  // the last batch gain K~ (stored units), for the gain rule
  bool have_gain_ = false;
};

} // namespace microkf
