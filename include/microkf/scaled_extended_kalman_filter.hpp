// Scaled<ExtendedKalmanFilter<T, N, M, Nu>>: the EKF with its models written in physical units,
// run in the power-of-two units that the filter chooses and moves (docs/fixed_point.md).
//
//   template <class S> struct Range { ... };                // a model, templated on its scalar
//   using Ekf = microkf::Scaled<microkf::ExtendedKalmanFilter<microkf::q16_16, 4, 2>>;
//   using S = Ekf::ModelScalar;                             // IntegerFloat on fixed point
//   Ekf ekf{x0, P0};                                        // physical prior (double)
//   ekf.predict(Motion<S>{...}, dt);  ekf.update(Range<S>{...}, z);
//
// The models have the shape ExtendedKalmanFilter takes (extended_kalman_filter.hpp), on the
// scalar ModelScalar and in physical units:
//   process: f(x, u, dt), jacobian(x, u, dt), noise(dt);   sensor: rows, h(x), jacobian(x),
//   noise(), and optionally residual(z, zhat).
// ModelScalar is T itself on float, double and Counted: the step is then ExtendedKalmanFilter's
// step on the same model, bit for bit. On fixed point it is IntegerFloat (a 31-bit mantissa and
// an exponent, integer arithmetic only): the model sees the state in physical units whatever
// the stored units are, and a firmware that steps with words (predict_raw, update_raw) links no
// floating point. Build the model's constants once, at set-up (IntegerFloat::from_double).
//
// One step in the stored units (x~ = D^-1 x, P~ = 2^c D^-1 P D^-1, scaled_kalman_filter.hpp):
//   predict: x = D x~ (exact); F = df/dx(x, u, dt), f(x, u, dt), Q(dt) in physical units;
//            then x~ = D^-1 f (one rounding), F~ = D^-1 F D, P~ = F~ P~ F~^T + Q~;
//   update:  H = dh/dx(x), y = z - h(x) (or residual(z, h(x))), R in physical units;
//            then y~ = E^-1 y, H~ = E^-1 H D, R~ = 2^c E^-1 R E^-1 and the Kalman update.
// Every linearisation enters as normalised constants (31-bit mantissas), so the units move by
// the rules of Scaled<KalmanFilter> unchanged (the Jacobians play F's and H's parts); a
// Jacobian whose entries change octave re-derives the measurement units (a shift of the words).
//
// Limits: one sensor shape per filter (Sensor::rows == M: the measurement units are the
// filter's); the linear steps of Scaled<KalmanFilter> are not offered (write F as a process).
// Every step returns the EKF's Status and leaves x, P, the units and the accumulated noise
// exactly as they were when it is not Status::ok.
#pragma once

#include "microkf/extended_kalman_filter.hpp"
#include "microkf/scaled_kalman_filter.hpp"
#include "microkf/scalar/integer_float.hpp"
#include "microkf/scalar/overflow_flag.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>

namespace microkf {

namespace detail {

/// The scalar a scaled EKF evaluates its models in: T itself where no unit moves, IntegerFloat
/// on fixed point (physical values of any size, no floating point).
template <class T, bool Scales = is_fixed_word_v<T>>
struct scaled_model_scalar {
  using type = T;
};
template <class T>
struct scaled_model_scalar<T, true> {
  using type = IntegerFloat;
};
template <class T>
using scaled_model_scalar_t = typename scaled_model_scalar<T>::type;

/// Moves between a model scalar and the scaling's normalised constants.
template <class S>
struct ModelScalarOps;

template <>
struct ModelScalarOps<double> {
  static double from_word(std::int32_t word, int exponent) noexcept {
    return std::ldexp(static_cast<double>(word), exponent);
  }
  static double from_double(double v) noexcept { return v; }
  static Normalised normalise(double v, bool& valid) noexcept {
    bool ok = true;
    const Normalised n = Normalised::from_double(v, &ok);
    valid = valid && ok;
    return n;
  }
};

template <>
struct ModelScalarOps<IntegerFloat> {
  static IntegerFloat from_word(std::int32_t word, int exponent) noexcept {
    return IntegerFloat::from_word(word, exponent);
  }
  static IntegerFloat from_double(double v) noexcept { return IntegerFloat::from_double(v); }
  static Normalised normalise(const IntegerFloat& v, bool& /*valid*/) noexcept {
    return v.to_normalised();  // always finite (saturation raises the overflow flag instead)
  }
};

} // namespace detail

/// A physical constant of a model in its scalar S, for models written once for every S:
/// IntegerFloat::from_double on IntegerFloat (constexpr: at compile time for a constant
/// expression), a plain conversion on float and double. Call it at set-up, not in f or h.
template <class S>
constexpr S model_constant(double v) noexcept {
  if constexpr (std::is_same_v<S, IntegerFloat>) {
    return IntegerFloat::from_double(v);
  } else {
    return static_cast<S>(v);
  }
}

template <class T, int N, int M, int Nu>
class Scaled<ExtendedKalmanFilter<T, N, M, Nu>> : protected Scaled<KalmanFilter<T, N, M, Nu>> {
  using Base = Scaled<KalmanFilter<T, N, M, Nu>>;

public:
  using Filter = ExtendedKalmanFilter<T, N, M, Nu>;
  using ModelScalar = detail::scaled_model_scalar_t<T>;
  using ModelState = Eigen::Matrix<ModelScalar, N, 1>;
  using ModelInput = Eigen::Matrix<ModelScalar, Nu, 1>;
  using ModelMeasurement = Eigen::Matrix<ModelScalar, M, 1>;

  using typename Base::Covariance;
  using typename Base::Input;
  using typename Base::Measurement;
  using typename Base::MeasurementNoise;
  using typename Base::Model;
  using typename Base::PhysicalCovariance;
  using typename Base::PhysicalInput;
  using typename Base::PhysicalMeasurement;
  using typename Base::PhysicalState;
  using typename Base::Scalar;
  using typename Base::State;
  using Base::inputs;
  using Base::measurements;
  using Base::scales;
  using Base::states;

  /// A physical prior; the measurement units follow the first update's Jacobian and R.
  /// status() as for Scaled<KalmanFilter>: invalid_input for a NaN/Inf or a negative variance,
  /// saturated when the prior does not fit the format.
  Scaled(const PhysicalState& x0, const PhysicalCovariance& P0,
         const FilterOptions& options = FilterOptions{},
         const ScalingOptions& scaling = ScalingOptions{}) noexcept
      : Base(Model{}, x0, P0, options, scaling) {}
  /// As above, with a nominal linear model (typical F, Q, H, R) for the units of the first
  /// steps; the Jacobians and noises of the steps replace it.
  Scaled(const Model& nominal, const PhysicalState& x0, const PhysicalCovariance& P0,
         const FilterOptions& options = FilterOptions{},
         const ScalingOptions& scaling = ScalingOptions{}) noexcept
      : Base(nominal, x0, P0, options, scaling) {}

  using Base::status;
  using Base::reset;
  using Base::set_x;
  using Base::x;
  using Base::P;
  using Base::x_stored;
  using Base::P_stored;
  using Base::state_exponent;
  using Base::covariance_exponent;
  using Base::measurement_exponent;
  using Base::input_exponent;
  using Base::F_stored;
  using Base::H_stored;
  using Base::filter;
  using Base::fix_state_exponent;
  using Base::release_state_exponent;
  using Base::scaling_warnings;
  using Base::clear_scaling_warnings;
  using Base::scaling_options;

  /// The state in physical units as the model scalar (exact: a word and its unit's exponent).
  ModelState x_model() const noexcept {
    ModelState v;
    for (int i = 0; i < N; ++i) {
      if constexpr (scales) {
        v(i) = Ops::from_word(this->filter_.x()(i).raw(), this->exponent_of(i) - T::frac_bits);
      } else {
        v(i) = this->filter_.x()(i);
      }
    }
    return v;
  }

  // ---- steps ------------------------------------------------------------------------------

  /// Model-based predict with u and dt in physical units (host convenience: converts them).
  /// invalid_input for a NaN/Inf in u or dt, or dt <= 0.
  template <class Process>
  Status predict(const Process& process, const PhysicalInput& u, double dt) noexcept {
    if (this->status_ != Status::ok) return this->status_;
    if (!std::isfinite(dt) || !(dt > 0.0)) return Status::invalid_input;
    for (int l = 0; l < Nu; ++l) {
      if (!std::isfinite(u(l))) return Status::invalid_input;
    }
    if constexpr (!scales) {
      return this->filter_.predict(process, u.template cast<T>().eval(), T(dt));
    } else {
      ModelInput us;
      for (int l = 0; l < Nu; ++l) us(l) = Ops::from_double(u(l));
      return predict_model(process, us, Ops::from_double(dt));
    }
  }
  template <class Process, int Nu_ = Nu, std::enable_if_t<Nu_ == 0, int> = 0>
  Status predict(const Process& process, double dt) noexcept {
    return predict(process, PhysicalInput{}, dt);
  }

  /// Model-based predict with u as words (physical u_l = u(l) 2^u_exponent) and dt in the
  /// model scalar: no floating point on fixed point. invalid_input for dt <= 0.
  template <class Process>
  Status predict_raw(const Process& process, const Input& u, int u_exponent,
                     const ModelScalar& dt) noexcept {
    if (this->status_ != Status::ok) return this->status_;
    if constexpr (!scales) {
      if (u_exponent == 0) return this->filter_.predict(process, u, dt);
      return this->filter_.predict(process, (u * T(std::ldexp(1.0, u_exponent))).eval(), dt);
    } else {
      if (!(dt > ModelScalar(0))) return Status::invalid_input;
      ModelInput us;
      for (int l = 0; l < Nu; ++l) us(l) = Ops::from_word(u(l).raw(), u_exponent - T::frac_bits);
      return predict_model(process, us, dt);
    }
  }
  template <class Process, int Nu_ = Nu, std::enable_if_t<Nu_ == 0, int> = 0>
  Status predict_raw(const Process& process, const ModelScalar& dt) noexcept {
    return predict_raw(process, Input{}, 0, dt);
  }

  /// Model-based update, z in physical units (host convenience).
  template <class Sensor>
  UpdateResult<T, M> update(const Sensor& sensor, const PhysicalMeasurement& z) noexcept {
    static_assert(Sensor::rows == M, "a scaled EKF's sensors have M rows (its measurement units)");
    if (this->status_ != Status::ok) return this->invalid_update_with(this->status_);
    for (int k = 0; k < M; ++k) {
      if (!std::isfinite(z(k))) return this->invalid_update();
    }
    if constexpr (!scales) {
      return this->filter_.update(sensor, z.template cast<T>().eval());
    } else {
      ModelMeasurement zs;
      for (int k = 0; k < M; ++k) zs(k) = Ops::from_double(z(k));
      return update_model(sensor, zs);
    }
  }

  /// Model-based update with z as words (physical z_k = z(k) 2^z_exponent).
  template <class Sensor>
  UpdateResult<T, M> update_raw(const Sensor& sensor, const Measurement& z, int z_exponent = 0) noexcept {
    static_assert(Sensor::rows == M, "a scaled EKF's sensors have M rows (its measurement units)");
    if (this->status_ != Status::ok) return this->invalid_update_with(this->status_);
    if constexpr (!scales) {
      if (z_exponent == 0) return this->filter_.update(sensor, z);
      return this->filter_.update(sensor, (z * T(std::ldexp(1.0, z_exponent))).eval());
    } else {
      ModelMeasurement zs;
      for (int k = 0; k < M; ++k) zs(k) = Ops::from_word(z(k).raw(), z_exponent - T::frac_bits);
      return update_model(sensor, zs);
    }
  }

private:
  using Ops = detail::ModelScalarOps<ModelScalar>;
  static constexpr std::size_t idx(int i, int j) noexcept { return static_cast<std::size_t>(i * N + j); }

  template <class Process>
  Status predict_model(const Process& process, const ModelInput& u, const ModelScalar& dt) noexcept {
    std::array<detail::Normalised, N * N> nF{}, nQ{};
    std::array<detail::Normalised, N> nx{};
    bool valid = true;
    {
      OverflowScope scope;  // the model's own arithmetic (IntegerFloat saturates like Fixed)
      const ModelState xs = x_model();
      const Eigen::Matrix<ModelScalar, N, N> F = process.jacobian(xs, u, dt);  // at x_{k-1|k-1}
      const ModelState f = process.f(xs, u, dt);
      const Eigen::Matrix<ModelScalar, N, N> Q = process.noise(dt);
      if (scope.saturated()) return Status::saturated;
      for (int i = 0; i < N; ++i) {
        nx[static_cast<std::size_t>(i)] = Ops::normalise(f(i), valid);
        for (int j = 0; j < N; ++j) {
          nF[idx(i, j)] = Ops::normalise(F(i, j), valid);
          nQ[idx(i, j)] = Ops::normalise(Q(i, j), valid);
        }
        if (nQ[idx(i, i)].mantissa < 0) valid = false;
      }
    }
    if (!valid) return Status::invalid_input;
    // The Jacobian is this step's F: its words now, the coefficient rules when an octave moved.
    // Q's diagonal bounds the covariance exponent (the bound is cached with the units).
    const bool F_moved = !Base::same_octaves(nF, this->nF_);
    this->nF_ = nF;
    convert_transition();
    if (F_moved) this->cache_unit_bounds();
    if (!Base::same_octaves(nQ, this->nQ_)) {
      this->nQ_ = nQ;
      this->noise_limit_ = this->noise_covariance_limit(this->unit_R_);
    }
    return this->template predict_core<false>(nullptr, 0, nullptr, &nQ, &nx);
  }

  template <class Sensor>
  UpdateResult<T, M> update_model(const Sensor& sensor, const ModelMeasurement& z) noexcept {
    std::array<detail::Normalised, M * N> nH{};
    std::array<detail::Normalised, M * M> nR{};
    std::array<detail::Normalised, M> ny{};
    bool valid = true;
    {
      OverflowScope scope;
      const ModelState xs = x_model();
      const Eigen::Matrix<ModelScalar, M, N> H = sensor.jacobian(xs);  // at x_{k|k-1}
      const ModelMeasurement zhat = sensor.h(xs);
      ModelMeasurement y;
      if constexpr (detail::has_residual<Sensor, ModelMeasurement>::value) {
        y = sensor.residual(z, zhat);
      } else {
        y = z - zhat;
      }
      const Eigen::Matrix<ModelScalar, M, M> R = sensor.noise();
      if (scope.saturated()) return this->invalid_update_with(Status::saturated);
      for (int k = 0; k < M; ++k) {
        ny[static_cast<std::size_t>(k)] = Ops::normalise(y(k), valid);
        for (int j = 0; j < N; ++j) nH[static_cast<std::size_t>(k * N + j)] = Ops::normalise(H(k, j), valid);
        for (int l = 0; l < M; ++l) nR[static_cast<std::size_t>(k * M + l)] = Ops::normalise(R(k, l), valid);
        if (nR[static_cast<std::size_t>(k * M + k)].mantissa < 0) valid = false;
      }
    }
    if (!valid) return this->invalid_update();
    if constexpr (kUnitRange) scale_rows(nH, nR, ny);
    // The Jacobian is this update's H. An entry that changed octave may move a row's unit
    // (derive_units): the words are then re-expressed; otherwise only H~ is converted.
    const bool H_moved = !Base::same_octaves(nH, this->nH_);
    this->nH_ = nH;
    if (H_moved) this->rederive_measurement_units();
    convert_measurement_matrix();
    return this->template update_core<false>(nullptr, 0, nullptr, nullptr, 0, nullptr, &ny, &nR);
  }

  /// Q1.31 (a range of 1): the gain of the state that sets a row's unit is bounded only by
  /// |K~_ij H~_ji| = |K_ij H_ji| < 1, and a power-of-two unit leaves that row's largest H~ in
  /// (1/2, 1], so K~ alone may reach 2 and saturate (a precise measurement: K H near 1). Each
  /// row is therefore also scaled by s_k in [1, 2) (an exact similarity, E = diag(2^f s)), so
  /// that its largest |H~| is 1 - 2^-20: then |K~| < 1 whenever K H < 1 - 2^-20, i.e. while
  /// H P H^T / R stays below about 10^6 (a prior 1000 times the measurement's sigma). The
  /// innovation and S of the UpdateResult carry s_k (and s_k s_l) besides the units; the NIS
  /// does not.
  static constexpr bool kUnitRange = scales && T::frac_bits >= 31;
  void scale_rows(std::array<detail::Normalised, M * N>& nH, std::array<detail::Normalised, M * M>& nR,
                  std::array<detail::Normalised, M>& ny) const noexcept {
    std::array<detail::Normalised, M> s{};
    for (int k = 0; k < M; ++k) {
      // The largest |H_kj 2^e_j| (the entry that sets f_k): compare exponents, then mantissas.
      std::uint32_t top = 0;
      int top_exponent = 0;
      for (int j = 0; j < N; ++j) {
        const auto& h = nH[static_cast<std::size_t>(k * N + j)];
        if (h.is_zero()) continue;
        const std::uint32_t m = detail::magnitude32(h.mantissa);
        const int ex = h.exponent + this->exponent_of(j);
        if (top == 0 || ex > top_exponent || (ex == top_exponent && m > top)) {
          top = m;
          top_exponent = ex;
        }
      }
      detail::Normalised& sk = s[static_cast<std::size_t>(k)];
      if (top == 0) {
        sk.mantissa = std::int32_t{1} << 30;  // 1
        sk.exponent = -30;
        continue;
      }
      // s = (2^31 - 2^11) / top in (1, 2): as m 2^-30 with m in [2^30, 2^31).
      constexpr std::uint64_t target = (std::uint64_t{1} << 31) - (std::uint64_t{1} << 11);
      sk.mantissa = static_cast<std::int32_t>((target << 30) / top);
      sk.exponent = -30;
    }
    // Products of normalised constants, each rounded once to 31 bits (IntegerFloat's *).
    const auto times = [](const detail::Normalised& a, const detail::Normalised& b) {
      return (IntegerFloat::from_normalised(a) * IntegerFloat::from_normalised(b)).to_normalised();
    };
    for (int k = 0; k < M; ++k) {
      const auto& sk = s[static_cast<std::size_t>(k)];
      ny[static_cast<std::size_t>(k)] = times(ny[static_cast<std::size_t>(k)], sk);
      for (int j = 0; j < N; ++j) {
        auto& h = nH[static_cast<std::size_t>(k * N + j)];
        h = times(h, sk);
      }
      for (int l = 0; l < M; ++l) {
        auto& r = nR[static_cast<std::size_t>(k * M + l)];
        r = times(times(r, sk), s[static_cast<std::size_t>(l)]);
      }
    }
  }

  /// F~_ij = F_ij 2^(e_j - e_i) from the normalised Jacobian.
  void convert_transition() noexcept {
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) {
        this->F_(i, j) = T::from_raw(
            this->nF_[idx(i, j)].template to_raw<T::frac_bits>(this->exponent_of(i) - this->exponent_of(j)).raw);
      }
    }
  }
  /// H~_kj = H_kj 2^(e_j - f_k).
  void convert_measurement_matrix() noexcept {
    for (int k = 0; k < M; ++k) {
      for (int j = 0; j < N; ++j) {
        this->H_(k, j) = T::from_raw(this->nH_[static_cast<std::size_t>(k * N + j)]
                                         .template to_raw<T::frac_bits>(this->f_[static_cast<std::size_t>(k)] -
                                                                        this->exponent_of(j))
                                         .raw);
      }
    }
  }
};

} // namespace microkf
