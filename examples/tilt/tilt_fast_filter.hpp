// The tilt EKF of tilt_model.hpp (process model, gravity measurement (b)) as one
// structure-aware step on a 2-state filter: the same equations, the same units
// (TiltUnits<T>) and the same runner conventions as TiltRunner<FilterKind::ekf, T>
// (tilt_runner.hpp), with no work on known zeros and ones, P stored as its three distinct
// numbers and no matrix inverse.
//
//   constexpr auto config = tilt::make_fast_tilt_config<microkf::q16_16>(params, 1.0 / 26.0);
//   tilt::FastTiltFilter<microkf::q16_16> f{config};
//   microkf::Status s = f.step(in);    // in: FastTiltInput<T> (tilt_fast_input.hpp makes it)
//
// Stored units (tilt_units.hpp, the start-up units): theta' = theta / A, b' = b / Bb,
// covariances times c; the accelerometer enters as its in-plane direction times 1/A (below).
// The step period dt is fixed at construction (the firmware runs at the IMU's output rate), so
// F and the bias noise are constants, and the gyro input u is the angle increment of one step
// in stored units (B = 1). Where the runner refines the stored bias unit at rest (its bias unit
// schedule), this step keeps the unit and holds P11 with 16 and the gains with 8 more fraction
// bits than T (tilt_fast_scalar.hpp): on q16_16 the bias variance and gain at rest are then
// resolved to 2^-32 and 2^-24 instead of a few LSB.
//
// Predict (F = [[1, f], [0, 1]], f = -dt Bb / A; Q = diag(q_theta, q_b)):
//   theta' <- theta' + u + f b',                                                         (P1)
//   t = P01 + f P11;   P00 <- P00 + f (P01 + t) + q_theta;   P01 <- t;   P11 <- P11 + q_b,  (P2)
// i.e. F P F^T + Q with the products by 1 and 0 left out; q_theta is clipped to the room
// below the angle-variance ceiling and q_b raised to the bias-variance floor, both judged on
// the prior P (as the runner does).
//
// Update with the gravity projection z = g [sin theta, cos theta] in the frame turned by the
// predicted angle theta_c (GravityMeasurement in tilt_model.hpp): z_c = Rot(-theta_c) z,
// h_c(x) = g [sin(theta - theta_c), cos(theta - theta_c)]. At the linearisation point
// theta = theta_c, h_c = g [0, 1] and H_c = slope [[1, 0], [0, 0]] (slope = g A / G): the
// radial row has a zero Jacobian, so with R = r I its gain column is exactly zero and it
// changes neither x nor P. Both rows are taken in units of slope (z / slope, R / slope^2: a
// change of the measurement's unit, which leaves K y and P+ unchanged), so the in-plane
// accelerometer enters as its direction times 1/A and the tangential row has H = [1, 0] and
// R = c r_angle / A^2 (the accelerometer angle's variance, eq. (3)). The scalar update:
//   y = z_y cos theta_c - z_z sin theta_c               (innovation; h_c tangential = 0)   (U1)
//   S = P00 + r,  k = [P00, P01] / S                    (P h^T = the first column of P)    (U2)
//   theta' += k0 y,  b' += k1 y,                                                            (U3)
//   P00 -= k0 P00,  P01 -= k0 P01,  P11 -= k1 P01       (P - k h P, symmetric by storage)   (U4)
// (U4) is the Joseph form (I - k h) P (I - k h)^T + k r k^T of this scalar update with the
// optimal gain written out (the two agree identically; the Joseph form's only other merit,
// symmetry, holds by storage): P00 r / S, P01 r / S and det(P+) = det(P) r / S >= 0.
// One sin/cos pair and one reciprocal per step; the angle is then wrapped to one turn.
//
// Status discipline as in the library (status.hpp): a step that does not return ok leaves x,
// P and the noise accumulators bit-identical. invalid_input: NaN/Inf in an input (IEEE) or a
// negative variance; not_positive_definite: S <= 0 or a posterior variance <= 0; saturated: a
// fixed-point result saturated. Unlike the runner (which keeps a successful predict when the
// update fails), a step is applied whole or not at all.
#pragma once

#include "tilt_fast_scalar.hpp"
#include "tilt_params.hpp"
#include "tilt_units.hpp"
#include "tilt_units_fixed.hpp"

#include <microkf/scalar/overflow_flag.hpp>
#include <microkf/status.hpp>

#include <cmath>
#include <cstdint>

namespace tilt {

/// What one fast step consumes, in stored units.
template <class T>
struct FastTiltInput {
  using Variance = typename FastTiltScalar<T>::Variance;
  T u = T(0);                    ///< angle increment of the step from the in-plane gyro rate
  Variance q_angle = Variance(0);  ///< angle process noise of the step (c / A^2 rad^2), eq. (2)
  T z_y = T(0);                  ///< in-plane accelerometer direction (a_y, a_z) / |a_yz| / A
  T z_z = T(0);
  T r = T(0);                    ///< variance of the tangential row: c r_angle / A^2, eq. (3)
};

/// Constants of the fast step for one step period, formed once (at compile time when the
/// result initialises a constexpr variable: no floating point then reaches the firmware).
template <class T>
struct FastTiltConfig {
  using Scalar = FastTiltScalar<T>;
  using Variance = typename Scalar::Variance;
  T f_bias = T(0);               ///< F'(0,1) = -dt Bb / A
  Variance q_bias = Variance(0);   ///< c (K / Bb)^2 dt per step
  Variance min_noise = Variance(0);  ///< Units::min_noise: smallest Q entry worth adding
  T angle_var_cap = T(0);        ///< c (max_angle_state_sigma / A)^2
  Variance bias_var_floor = Variance(0);  ///< c (min_bias_sigma / Bb)^2
  T half_turn = T(0);            ///< pi / A: the wrap limit
  T full_turn = T(0);            ///< 2 pi / A
  T initial_bias = T(0);
  T initial_angle_var = T(0);
  T initial_bias_var = T(0);
  std::uint64_t phase_per_raw = 0;  ///< binary-angle units per raw stored angle (fixed point)
  Units units{};
};

template <class T>
constexpr FastTiltConfig<T> make_fast_tilt_config(const TiltParams& p, double dt) {
  using Scalar = FastTiltScalar<T>;
  const Units u = TiltUnits<T>::make(dt, p.gravity, false);
  const double A = u.angle, Bb = u.bias, c = u.cov_scale;
  FastTiltConfig<T> k{};
  k.units = u;
  k.f_bias = T(-dt * Bb / A);  // |F'(0,1)| < 1 (the step multiplies by it with mul_unit)
  const double kb = p.bias_random_walk / Bb;
  k.q_bias = Scalar::variance(c * kb * kb * dt);
  k.min_noise = Scalar::min_noise(u.min_noise);
  const double cap = p.max_angle_state_sigma / A;
  k.angle_var_cap = T(c * cap * cap);
  const double floor = p.min_bias_sigma / Bb;
  k.bias_var_floor = Scalar::variance(c * floor * floor);
  k.half_turn = T(kPi / A);
  k.full_turn = T(2.0 * kPi / A);
  k.initial_bias = T(p.initial_bias / Bb);
  const double sa = p.initial_angle_sigma / A, sb = p.initial_bias_sigma / Bb;
  k.initial_angle_var = T(c * sa * sa);
  k.initial_bias_var = T(c * sb * sb);
  k.phase_per_raw = Scalar::phase_per_raw(A);
  return k;
}

template <class T>
class FastTiltFilter {
 public:
  using Scalar = FastTiltScalar<T>;
  using Variance = typename Scalar::Variance;

  /// The filter refers to `config`, which must outlive it: firmware keeps it constexpr in
  /// flash (no RAM, no copy at start-up).
  explicit FastTiltFilter(const FastTiltConfig<T>& config) : k_(config) {}
  /// A temporary config would dangle.
  explicit FastTiltFilter(const FastTiltConfig<T>&&) = delete;

  /// One sample: the first initialises theta from the accelerometer angle atan2(z_y, z_z)
  /// (no predict, as the runner); every later one predicts (P1, P2) and updates (U1-U4).
  microkf::Status step(const FastTiltInput<T>& in) {
    if (!Scalar::finite(in.u) || !Scalar::finite(in.z_y) || !Scalar::finite(in.z_z) ||
        !Scalar::finite(in.r) || !Scalar::finite_variance(in.q_angle) || in.r < T(0) ||
        in.q_angle < Variance(0)) {
      return microkf::Status::invalid_input;
    }
    if (!initialised_) return initialise(in);
    microkf::OverflowScope overflow;

    // ---- predict (P1, P2) ---------------------------------------------------------------
    using M = Scalar;
    Variance pending_angle = pending_angle_ + in.q_angle;
    T q_angle = M::release(pending_angle, k_.min_noise);
    const T room = M::sub(k_.angle_var_cap, p00_);  // variance ceiling (max_angle_state_sigma)
    if (q_angle > room) q_angle = room > T(0) ? room : T(0);
    // P11 is held at the accumulator's resolution: its per-step changes (the bias noise, 0.4
    // LSB of q16_16 at 26 Hz, and the update's k1 P01, as small) are added exactly instead of
    // being rounded, which would hold P11 off its steady state by a systematic LSB.
    Variance p11 = p11_ + k_.q_bias;
    if (k_.bias_var_floor > p11) p11 = k_.bias_var_floor;  // variance floor (min_bias_sigma)

    // Products by |.| <= 1 (F'(0,1), sin, cos, k0) cannot leave the range: mul_unit, mul_gain_unit.
    T theta = M::add(M::add(theta_, in.u), M::mul_unit(bias_, k_.f_bias));                 // (P1)
    T bias = bias_;
    const T t = M::add(p01_, M::mul_unit_by_fine(k_.f_bias, p11_));                         // (P2)
    T p00 = M::add(M::add(p00_, M::mul_unit(M::add(p01_, t), k_.f_bias)), q_angle);
    T p01 = t;

    // ---- update in the frame of the predicted angle (U1-U4) ------------------------------
    T s, c;
    M::sin_cos(theta, k_.phase_per_raw, s, c);
    const T y = M::sub(M::mul_unit(in.z_y, c), M::mul_unit(in.z_z, s));                     // (U1)
    const T innovation_var = M::add(p00, in.r);                                             // (U2)
    if (!(innovation_var > T(0))) return microkf::Status::not_positive_definite;
    T k0, k1;
    M::gains(p00, p01, innovation_var, k0, k1);
    // k0 = P00 / (P00 + r) lies in [0, 1]; k1 has no such bound.
    theta = M::add(theta, M::mul_gain_unit(y, k0));                                         // (U3)
    bias = M::add(bias, M::mul_gain(y, k1));
    p11 = p11 - M::mul_gain_fine(p01, k1);   // (U4), with the prior P01
    p00 = M::sub(p00, M::mul_gain_unit(p00, k0));
    p01 = M::sub(p01, M::mul_gain_unit(p01, k0));

    if (overflow.saturated()) return microkf::Status::saturated;
    if (!(p00 > T(0)) || !(p11 > Variance(0)) || !Scalar::finite(theta) || !Scalar::finite(bias) ||
        !Scalar::finite(p01) || !Scalar::finite_variance(p11)) {
      return microkf::Status::not_positive_definite;
    }

    // ---- commit, angle within one turn -------------------------------------------------
    theta_ = wrap(theta);
    bias_ = bias;
    p00_ = p00;
    p01_ = p01;
    p11_ = p11;
    pending_angle_ = pending_angle;
    return microkf::Status::ok;
  }

  bool initialised() const { return initialised_; }
  /// Stored units (theta / A, b / Bb, covariances times c).
  T angle() const { return theta_; }
  T bias() const { return bias_; }
  T p00() const { return p00_; }
  T p01() const { return p01_; }
  T p11() const { return Scalar::coarse(p11_); }
  const FastTiltConfig<T>& config() const { return k_; }

 private:
  /// Out of line and cold (built for size): it runs once, and keeping it out of step() keeps
  /// the hot path short (Thumb-1 conditional branches reach only 256 bytes).
  [[gnu::noinline, gnu::cold]] microkf::Status initialise(const FastTiltInput<T>& in) {
    theta_ = wrap(accelerometer_angle(in.z_y, in.z_z));
    bias_ = k_.initial_bias;
    p00_ = k_.initial_angle_var;
    p01_ = T(0);
    p11_ = Scalar::fine(k_.initial_bias_var);
    pending_angle_ = Variance(0);
    initialised_ = true;
    return microkf::Status::ok;
  }

  /// atan2(z_y, z_z) in stored units. IEEE: std::atan2. Fixed point: Newton's iteration on the
  /// update's own tangential innovation, theta <- theta + (z_y cos theta - z_z sin theta), which
  /// for |z| = 1/A is theta + sin(phi - theta) / A: the error e becomes e - sin e ~ e^3 / 6, so
  /// from the nearest quarter turn (|e| <= pi/4) four steps leave 0.08, 9e-5, 1e-13 rad and
  /// then the rounding of one step (the sine and cosine the step already has; no arctangent).
  [[gnu::cold]] T accelerometer_angle(T zy, T zz) const {
    if constexpr (!Scalar::is_fixed_point) {
      using std::atan2;
      return atan2(zy, zz);
    } else {
      const T quarter = T::from_raw(k_.half_turn.raw() / 2);
      const T abs_y = zy < T(0) ? -zy : zy, abs_z = zz < T(0) ? -zz : zz;
      T theta = abs_z >= abs_y ? (zz < T(0) ? k_.half_turn : T(0)) : (zy < T(0) ? -quarter : quarter);
      for (int i = 0; i < 4; ++i) {
        T s, c;
        Scalar::sin_cos(theta, k_.phase_per_raw, s, c);
        theta = Scalar::add(theta, Scalar::sub(Scalar::mul_unit(zy, c), Scalar::mul_unit(zz, s)));
      }
      return theta;
    }
  }

  /// Into (-half turn, half turn] (the runner's TiltUnits<T>::wrap, with the turn formed once:
  /// on fixed point 2 (pi / A) rounded once, which is what the runner subtracts in two halves).
  T wrap(T theta) const {
    while (theta > k_.half_turn) theta = Scalar::sub(theta, k_.full_turn);
    while (theta <= -k_.half_turn) theta = Scalar::add(theta, k_.full_turn);
    return theta;
  }

  const FastTiltConfig<T>& k_;
  T theta_ = T(0), bias_ = T(0), p00_ = T(0), p01_ = T(0);
  Variance p11_ = Variance(0);        ///< at the accumulator's resolution (see step())
  Variance pending_angle_ = Variance(0);
  bool initialised_ = false;
};

}  // namespace tilt
