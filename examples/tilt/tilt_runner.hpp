// Tilt runners: one filter step per IMU sample, for each filter kind, on any scalar.
//
//   tilt::TiltRunner<tilt::FilterKind::ekf, microkf::q16_16, float> runner{params, 1.0 / 26.0};
//   microkf::Status s = runner.step(sample, dt);    // sample: tilt::ImuSample<float>, SI units
//   float theta = runner.angle();                   // rad, wrapped to (-pi, pi]
//
// Kinds (all with the process model of tilt_model.hpp):
//   kf      linear KF, measurement (a): the accelerometer angle atan2(a_y, a_z)
//   ekf     EKF, measurement (b): the gravity projection g [sin, cos], with its Jacobian
//   ukf     UKF: unscented predict through f and unscented update through h
//   hybrid  linear predict (F, B, Q) and unscented update: exact for the linear motion model,
//           unscented where the model is nonlinear (the measurement)
//
// The first step() initialises the state from that sample's accelerometer angle (no predict);
// later steps predict over dt with the in-plane rate and update with the accelerometer.
// After each step the angle is wrapped to one turn (the models themselves never wrap, so sigma
// points and innovations stay continuous). For the linear KF the accelerometer angle is first
// brought to within half a turn of the predicted angle, so the innovation is the short way round.
//
// Process noise below Units::min_noise (stored units) would round to zero on fixed point and
// freeze P; it is accumulated in `Real` and added once it is large enough, with the rounding
// remainder carried over. Variances add, so P follows the same path in expectation.
//
// Bias unit schedule (Units::bias_shift_max > 0: q16_16 and q1_31). Start-up needs a coarse
// bias unit: on q1_31 the stored bias gain K'_b = P'_tb / (P'_t + R') must stay below 1 while
// P_b is still the turn-on (3 deg/s)^2 (it reaches sqrt(P'_b / R') / 2 = 0.7 there), and on
// q16_16 that P_b must fit. At rest P_b is ~2^18 times smaller and in the start-up unit only a
// few LSB (q1_31) or a few dozen (q16_16): the covariance has no resolution left, P_b stalls
// above the double filter's and the angle keeps following more accelerometer noise. So between
// predict and update the runner picks the finest unit b_unit / 2^k (0 <= k <= bias_shift_max)
// in which, for the predicted P and this step's R' (i.e. for the gain this very update uses),
//   (i)   |K'_b| = |P'_tb| / (P'_t + R') <= bias_gain_max (q1_31: 1/2, so the divide and the
//         update stay in range),
//   (ii)  |b'| <= bias_value_max (q1_31: 3/8, room for the gain times the innovation),
//   (iii) P'_b <= bias_var_max (q1_31: 1/16, so sigma points b' +- sqrt(3 P'_b) fit), and
//   (iv)  |F'(0,1)| = dt b_unit 2^-k / A >= bias_coefficient_min: F'(0,1) is rounded to the
//         format, a relative error of the bias coefficient (the filter then estimates b' off by
//         that fraction; the angle does not see it at a constant rate),
// and it refines only while the next level meets them with a factor 2 (4 for P'_b) to spare,
// so that it does not switch back and forth (k = 0, the start-up unit, is always allowed).
// A change of k is an exact change of units, the diagonal similarity D = diag(1, 2^-d) of
// docs/fixed_point.md: b' and P'_tb scale by 2^d, P'_b by 4^d, F'(0,1) and the bias process
// noise with them; the filter's equations, gain and estimate are the same. Refining doubles
// (exact); coarsening halves (rounded once). (Setting x and P between predict and update is
// harmless for the UKF kinds: by default they redraw their sigma points before the update.)
//
// Header-only, no heap, no exceptions, no iostream; compiles for the Cortex-M0+ (Real = float).
#pragma once

#include "tilt_input.hpp"
#include "tilt_model.hpp"
#include "tilt_params.hpp"
#include "tilt_units.hpp"

#include <microkf/filter_options.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/merwe_sigma_points.hpp>
#include <microkf/scalar/traits.hpp>
#include <microkf/status.hpp>
#include <microkf/unscented_kalman_filter.hpp>
#if __has_include(<microkf/extended_kalman_filter.hpp>)
#include <microkf/extended_kalman_filter.hpp>
#define TILT_HAVE_EKF 1
#endif

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace tilt {

enum class FilterKind { kf, ekf, ukf, hybrid };

inline const char* to_string(FilterKind k) {
  switch (k) {
    case FilterKind::kf: return "kf";
    case FilterKind::ekf: return "ekf";
    case FilterKind::ukf: return "ukf";
    case FilterKind::hybrid: return "hybrid";
  }
  return "?";
}

/// Whether T is a fixed-point word with raw() and frac_bits (microkf::Fixed; not a wrapper such
/// as Counted<Fixed>): the bias unit schedule and the noise release work on its raw words.
template <class T, class = void>
struct HasRawWord : std::false_type {};
template <class T>
struct HasRawWord<T, std::void_t<decltype(std::declval<const T&>().raw()), decltype(T::frac_bits)>>
    : std::true_type {};

/// The library filter each kind runs on.
template <FilterKind K, class T>
struct FilterFor;
template <class T>
struct FilterFor<FilterKind::kf, T> {
  using type = microkf::KalmanFilter<T, 2, 1, 1>;
};
#ifdef TILT_HAVE_EKF
template <class T>
struct FilterFor<FilterKind::ekf, T> {
  using type = microkf::ExtendedKalmanFilter<T, 2, 2, 1>;
};
#endif
template <class T>
struct FilterFor<FilterKind::ukf, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 2, 1>;
};
template <class T>
struct FilterFor<FilterKind::hybrid, T> {
  using type = microkf::UnscentedKalmanFilter<T, 2, 2, 1>;
};

/// Sigma points for every scalar: alpha = 1, beta = 0, kappa = 3 - n = 1 (Julier's original
/// unscented transform): weights 1/3 and 1/6, all in [0, 1] so q1_31 holds them, and no
/// cancellation. beta only weights the central point's covariance term, which carries nothing
/// on a model this close to linear over the spread.
template <class T>
constexpr microkf::MerweSigmaPoints<T> tilt_sigma_points() {
  return microkf::MerweSigmaPoints<T>{1.0, 0.0, 1.0};
}

template <FilterKind K, class T, class Real = double>
class TiltRunner {
 public:
  using Filter = typename FilterFor<K, T>::type;
  using State = TiltState<T>;
  using Covariance = TiltMatrix<T>;
  static constexpr FilterKind kind = K;

  TiltRunner(const TiltParams& params, double dt_nominal,
             const microkf::FilterOptions& options = microkf::FilterOptions{})
      : params_(params),
        units_(TiltUnits<T>::make(dt_nominal, params.gravity,
                                   K == FilterKind::ukf || K == FilterKind::hybrid)),
        filter_(make_filter(options)),
        gravity_(params.gravity, units_) {
    // Unit conversions, formed once in double (stored = SI / unit; covariances times c).
    const double A = units_.angle, c = units_.cov_scale, G = units_.accel, g = params.gravity;
    bias_unit_ = units_.bias;
    k_angle_ = Real(1.0 / A);
    k_angle_var_ = Real(c / (A * A));
    k_input_ = Real(units_.dt_nominal / A);
    k_accel_ = Real(g / G);
    k_accel_var_ = Real(c * g * g / (G * G));
    const double cap = params.max_angle_state_sigma / A;
    angle_var_cap_ = T(c * cap * cap);
    if constexpr (HasRawWord<T>::value) {
      const double lsb = 1.0 / static_cast<double>(std::int64_t{1} << T::frac_bits);
      bias_value_max_raw_ = static_cast<std::int64_t>(units_.bias_value_max / lsb);
      bias_var_max_raw_ = static_cast<std::int64_t>(units_.bias_var_max / lsb);
      int e = 0;  // bias_gain_max = 2^e (a power of two)
      for (double v = units_.bias_gain_max; v < 1.0 && e > -30; v *= 2.0) --e;
      for (double v = units_.bias_gain_max; v >= 2.0 && e < 30; v *= 0.5) ++e;
      gain_shift_ = e;
      k_angle_var_raw_ = Real(c / (A * A) / lsb);
      raw_per_unit_ = Real(1.0 / lsb);
      unit_per_raw_ = Real(lsb);
    }
    min_noise_ = Real(units_.min_noise);
    const double kb = params.bias_random_walk / bias_unit_;
    k_bias_var_rate_0_ = Real(c * kb * kb);
    const double floor = params.min_bias_sigma / bias_unit_;
    bias_var_floor_0_ = T(c * floor * floor);
    set_bias_shift(0);
  }

  /// One sample: equations (1)-(3) of tilt_input.hpp, then step(StepInput).
  microkf::Status step(const ImuSample<Real>& sample, Real dt) {
    return step(make_step_input(sample, dt, params_));
  }

  /// One filter step on a prepared (possibly decimated) input.
  microkf::Status step(const StepInput<Real>& in) {
    using std::atan2;
    if (!initialised_) {
      initialise(atan2(in.acc_y, in.acc_z));
      return microkf::Status::ok;
    }

    // ---- predict: theta += dt (u - b), P = F P F^T + Q -----------------------------------
    if (!(in.dt == last_dt_)) { // F and B change only with dt (decimated or jittering rates)
      process_.set_dt(static_cast<double>(in.dt), units_);
      set_coefficient_shift_limit(static_cast<double>(in.dt));
      last_dt_ = in.dt;
    }
    pending_q_angle_ += k_angle_var_ * in.q_angle;
    pending_q_bias_ += k_bias_var_rate_ * in.dt;
    process_.q.setZero();
    process_.q(0, 0) = release(pending_q_angle_);
    process_.q(1, 1) = release(pending_q_bias_);
    // Variance ceiling of the angle (TiltParams::max_angle_state_sigma): add no more than the
    // room left below it; the excess is dropped, not carried over.
    const T room = angle_var_cap_ - filter_.P()(0, 0);
    if (process_.q(0, 0) > room) process_.q(0, 0) = room > T(0) ? room : T(0);
    // Variance floor of the bias (TiltParams::min_bias_sigma).
    const T lack = bias_var_floor_ - filter_.P()(1, 1);
    if (lack > process_.q(1, 1)) process_.q(1, 1) = lack;
    Eigen::Matrix<T, 1, 1> u;
    u(0) = T(k_input_ * in.rate);
    microkf::Status predicted;
    if constexpr (K == FilterKind::kf || K == FilterKind::hybrid) {
      predicted = filter_.predict(process_.F(), process_.B(), u, process_.q);
    } else {
      predicted = filter_.predict(process_, u, T(in.dt));
    }

    // ---- update with the accelerometer ---------------------------------------------------
    const Real r_angle = angle_variance(in, params_);
    schedule_bias_unit(r_angle);
    microkf::Status updated;
    if constexpr (K == FilterKind::kf) {
      // (a) z = theta: the accelerometer angle, brought within half a turn of the prediction
      // (the difference of two wrapped angles is within one turn, so nothing saturates; the
      // prediction itself may lie just beyond half a turn, so it is wrapped for the difference:
      // on q1_31, 0.5002 - (-0.4999) would not fit).
      const T measured = T(k_angle_ * atan2(in.acc_y, in.acc_z));
      const T prior = filter_.x()(0);
      Eigen::Matrix<T, 1, 1> z, R;
      z(0) = prior + TiltUnits<T>::wrap(measured - TiltUnits<T>::wrap(prior, units_), units_);
      R(0) = T(k_angle_var_ * r_angle);
      updated = filter_.update(AngleMeasurement<T>::H(), R, z).status;
    } else {
      // (b) z = g [sin theta, cos theta]: the in-plane accelerometer scaled to magnitude g
      // (tilt_input.hpp, (3)), per-axis variance g^2 r.
      using std::sqrt;
      const Real norm = sqrt(in.acc_y * in.acc_y + in.acc_z * in.acc_z);
      const Real k = norm > Real(0) ? k_accel_ / norm : Real(0);
      Eigen::Matrix<T, 2, 1> z;
      z(0) = T(k * in.acc_y);
      z(1) = T(k * in.acc_z);
      gravity_.r.setZero();
      gravity_.r(0, 0) = T(k_accel_var_ * r_angle);
      gravity_.r(1, 1) = gravity_.r(0, 0);
      gravity_.center = filter_.x()(0);  // the frame of the update: the predicted angle
      updated = filter_.update(gravity_, gravity_.rotate_measurement(z)).status;
    }

    // ---- keep the angle within one turn ----------------------------------------------------
    State x = filter_.x();
    const T wrapped = TiltUnits<T>::wrap(x(0), units_);
    if (wrapped != x(0)) {
      x(0) = wrapped;
      filter_.set_x(x);
    }
    if (predicted != microkf::Status::ok) return predicted;
    return updated;
  }

  bool initialised() const { return initialised_; }
  /// Angle in rad, in (-pi, pi].
  Real angle() const { return Real(microkf::to_double(filter_.x()(0)) * units_.angle); }
  /// Gyro bias in rad/s.
  Real bias() const { return Real(microkf::to_double(filter_.x()(1)) * units_.bias); }
  /// Standard deviations of angle (rad) and bias (rad/s) from the stored covariance.
  Real angle_sigma() const { return sigma(0, units_.angle); }
  Real bias_sigma() const { return sigma(1, units_.bias); }

  const Filter& filter() const { return filter_; }
  /// The units in use; units().bias is the current bias unit (bias_unit_shift() below).
  const Units& units() const { return units_; }
  /// k of the bias unit schedule: the stored bias is in units of (start-up bias unit) / 2^k.
  int bias_unit_shift() const { return bias_shift_; }
  /// Re-expresses x and P in the bias unit (start-up unit) / 2^k, k clamped to
  /// [0, Units::bias_shift_max]; the schedule does this itself between predict and update.
  /// Refining is exact (doublings); coarsening rounds the bias entries once.
  void set_bias_unit_shift(int k) {
    if (k > units_.bias_shift_max) k = units_.bias_shift_max;
    if (k < 0) k = 0;
    if (k != bias_shift_) rescale_bias(k);
  }
  const TiltParams& params() const { return params_; }

 private:
  Filter make_filter(const microkf::FilterOptions& options) const {
    const State x0 = State::Zero();
    const Covariance p0 = Covariance::Identity();
    if constexpr (K == FilterKind::ukf || K == FilterKind::hybrid) {
      return Filter(x0, p0, tilt_sigma_points<T>(), options);
    } else {
      return Filter(x0, p0, options);
    }
  }

  void initialise(Real acc_angle_rad) {
    set_bias_shift(0);  // start-up: the coarse bias unit (bias unit schedule)
    pending_q_bias_ = 0;
    const double A = units_.angle, Bb = units_.bias, c = units_.cov_scale;
    State x0;
    x0(0) = TiltUnits<T>::wrap(T(static_cast<double>(acc_angle_rad) / A), units_);
    x0(1) = T(params_.initial_bias / Bb);
    Covariance p0 = Covariance::Zero();
    const double sa = params_.initial_angle_sigma / A, sb = params_.initial_bias_sigma / Bb;
    p0(0, 0) = T(c * sa * sa);
    p0(1, 1) = T(c * sb * sb);
    filter_.reset(x0, p0);
    initialised_ = true;
  }

  /// Uses the bias unit bias_unit_ / 2^k: the model's F'(0,1) (at the next predict), the bias
  /// process noise rate c (K / unit)^2 and the bias variance floor follow it, scaled from their
  /// start-up values by powers of two (exact; no conversion to T).
  void set_bias_shift(int k) {
    bias_shift_ = k;
    double unit = bias_unit_;
    Real rate = k_bias_var_rate_0_;
    T floor = bias_var_floor_0_;
    for (int i = 0; i < k; ++i) {
      unit *= 0.5;
      rate *= Real(4);
      floor = floor + floor;
      floor = floor + floor;
    }
    units_.bias = unit;
    k_bias_var_rate_ = rate;
    bias_var_floor_ = floor;
    last_dt_ = Real(0);  // F'(0,1) = -dt unit / A: recomputed at the next predict
  }

  /// v 2^-d, rounded once to nearest with ties away from zero (as the fixed-point multiply).
  static T scale_down(const T& v, int d) {
    if constexpr (HasRawWord<T>::value) {
      const std::int64_t r = v.raw();
      std::int64_t m = r < 0 ? -r : r;
      m = (m + (std::int64_t{1} << (d - 1))) >> d;
      return T::from_raw(static_cast<std::int32_t>(r < 0 ? -m : m));
    } else {
      T out = v;
      for (int i = 0; i < d; ++i) out = out * T(0.5);  // exact on IEEE types
      return out;
    }
  }

  /// The bias unit schedule of the header comment, on the predicted P and this step's
  /// accelerometer angle variance r (rad^2). Fixed point only (IEEE types keep their unit:
  /// bias_shift_max = 0); the comparisons are on raw words, R' = c r / A^2 enters as one
  /// Real-to-integer conversion (no soft double on the MCU).
  void schedule_bias_unit(Real r_angle) {
    if constexpr (HasRawWord<T>::value) {
      if (units_.bias_shift_max <= 0) return;
      const auto& P = filter_.P();
      const auto r_stored = static_cast<std::int64_t>(k_angle_var_raw_ * r_angle);  // R' raw
      // At level k (d = k - shift): P'_tb 2^d, P'_b 4^d, b' 2^d; P'_t and R' unchanged.
      std::int64_t p_tb = P(0, 1).raw(), b = filter_.x()(1).raw();
      if (p_tb < 0) p_tb = -p_tb;
      if (b < 0) b = -b;
      std::int64_t p_b = P(1, 1).raw();
      const std::int64_t s = std::int64_t{P(0, 0).raw()} + r_stored;  // P'_t + R'
      // |K'_b| <= 2^gain_shift_ at level k: |P'_tb| 2^d <= 2^gain_shift_ s (both < 2^45).
      const auto gain_ok = [&](std::int64_t tb, int margin) {
        return gain_shift_ >= 0 ? (tb << margin) <= (s << gain_shift_)
                                : (tb << (margin - gain_shift_)) <= s;
      };
      int k = bias_shift_;
      // Coarsen while a bound is broken: the gain, |b'|, P'_b or |F'(0,1)| (level limit).
      while (k > 0 && (!gain_ok(p_tb, 0) || b > bias_value_max_raw_ || p_b > bias_var_max_raw_ ||
                       k > coefficient_shift_limit_)) {
        --k;
        p_tb >>= 1;
        p_b >>= 2;
        b >>= 1;
      }
      // Refine while the next level keeps them with a factor 2 (4 for P'_b) to spare.
      while (k < units_.bias_shift_max && gain_ok(p_tb, 2) && (b << 2) <= bias_value_max_raw_ &&
             (p_b << 4) <= bias_var_max_raw_ && k + 2 <= coefficient_shift_limit_) {
        ++k;
        p_tb <<= 1;
        p_b <<= 2;
        b <<= 1;
      }
      if (k != bias_shift_) rescale_bias(k);
    } else {
      (void)r_angle;
    }
  }

  /// The largest level k at which |F'(0,1)| = dt b_unit 2^-k / A >= bias_coefficient_min
  /// (formed when dt changes, with F'(0,1) itself; counted up to bias_shift_max + 2, what the
  /// refinement's margin looks at).
  void set_coefficient_shift_limit(double dt) {
    const double min = units_.bias_coefficient_min;
    const int top = units_.bias_shift_max + 2;
    double f = dt * bias_unit_ / units_.angle;
    int k = 0;
    if (!(min > 0.0)) k = top;
    while (k < top && f * 0.5 >= min) {
      f *= 0.5;
      ++k;
    }
    coefficient_shift_limit_ = k;
  }

  /// Re-expresses x and P in the bias unit of level k (exact when refining).
  void rescale_bias(int k) {
    State x = filter_.x();
    Covariance P = filter_.P();
    Real pending = pending_q_bias_;
    for (int i = bias_shift_; i < k; ++i) {
      x(1) = x(1) + x(1);
      P(1, 0) = P(1, 0) + P(1, 0);
      P(1, 1) = P(1, 1) + P(1, 1);
      P(1, 1) = P(1, 1) + P(1, 1);
      pending *= Real(4);
    }
    if (k < bias_shift_) {  // by 2^-d (4^-d), rounded once
      const int d = bias_shift_ - k;
      x(1) = scale_down(x(1), d);
      P(1, 0) = scale_down(P(1, 0), d);
      P(1, 1) = scale_down(P(1, 1), 2 * d);
      for (int i = 0; i < d; ++i) pending *= Real(0.25);
    }
    P(0, 1) = P(1, 0);
    filter_.set_x(x);
    filter_.set_P(P);
    pending_q_bias_ = pending;
    set_bias_shift(k);
  }

  /// Takes the representable part of an accumulated variance once it reaches min_noise. On
  /// fixed point that is the whole number of LSB (truncated; the remainder, below 1 LSB, stays
  /// pending), formed with one Real-to-integer conversion: with the bias unit schedule the bias
  /// noise is released every step, and a soft-double conversion there would cost the MCU more
  /// than the rest of the schedule.
  T release(Real& pending) const {
    if (!(pending >= min_noise_)) return T(0);
    if constexpr (HasRawWord<T>::value) {
      constexpr std::int64_t top = 0x7fffffff;
      std::int64_t raw = static_cast<std::int64_t>(pending * raw_per_unit_);
      if (raw > top) raw = top;
      pending -= Real(static_cast<std::int32_t>(raw)) * unit_per_raw_;
      return T::from_raw(static_cast<std::int32_t>(raw));
    } else {
      const T q = T(static_cast<double>(pending));
      pending -= Real(microkf::to_double(q));
      return q;
    }
  }

  Real sigma(int i, double unit) const {
    using std::sqrt;
    const double v = microkf::to_double(filter_.P()(i, i)) / units_.cov_scale;
    return Real(v > 0 ? sqrt(v) * unit : 0.0);
  }

  TiltParams params_;
  Units units_;
  Filter filter_;
  TiltProcess<T> process_{};
  GravityMeasurement<T> gravity_;
  Real k_angle_ = 0, k_angle_var_ = 0, k_bias_var_rate_ = 0, k_input_ = 0, k_accel_ = 0,
       k_accel_var_ = 0;
  Real last_dt_ = 0;
  T angle_var_cap_ = T(0);
  T bias_var_floor_ = T(0);
  double bias_unit_ = 1.0;  ///< the start-up bias unit (rad/s); the current one is units_.bias
  Real k_bias_var_rate_0_ = 0;   ///< k_bias_var_rate_ in the start-up unit
  T bias_var_floor_0_ = T(0);    ///< bias_var_floor_ in the start-up unit
  int bias_shift_ = 0;
  int gain_shift_ = -1;                  ///< log2 Units::bias_gain_max
  Real k_angle_var_raw_ = 0;             ///< c / A^2 in raw words per rad^2
  Real raw_per_unit_ = 0, unit_per_raw_ = 0, min_noise_ = 0;  ///< release()
  std::int64_t bias_value_max_raw_ = 0;  ///< Units::bias_value_max, bias_var_max as raw words
  std::int64_t bias_var_max_raw_ = 0;
  int coefficient_shift_limit_ = 0;      ///< see set_coefficient_shift_limit()
  Real pending_q_angle_ = 0;
  Real pending_q_bias_ = 0;
  bool initialised_ = false;
};

} // namespace tilt
