// The bad-input matrix, shared by test_bad_input_<filter>.cpp: one adapter per filter kind gives
// every filter the same two calls (predict with an input over dt, update with a sensor), and the
// checks below run unchanged on the KF, EKF, UKF and hybrid filter and on every scalar.
//
// The contract under test (status.hpp, kalman_filter.hpp, unscented_kalman_filter.hpp,
// filter_options.hpp): a step that does not return Status::ok leaves x and P bit-identical
// (compared here with memcmp, so even a NaN written and overwritten would show); NaN/Inf in an
// input and dt <= 0 are invalid_input; an innovation covariance that cannot be factorised is
// not_positive_definite; an innovation above the gate is rejected_by_gate; a fixed-point result
// that does not fit is saturated (the floating-point analogue, a result that overflows to
// infinity, is invalid_input); with symmetrize on (the default) only the lower triangles of P,
// Q and R are read, and P stays exactly symmetric.
//
// The model is linear and the same on every scalar: x = [position, rate],
//   F(dt) = [[1 - dt/8, dt/2], [0, 1 - dt/4]],  B(dt) = [[dt/4], [dt/2]],  Q(dt) = Q0 dt,
// with dt = 1/2, so F = [[15/16, 1/4], [0, 7/8]] and B = [[1/8], [1/4]]: every coefficient is
// exact in binary and below 1 (Q1.31 has no 1). Values are in units of s (the measurement
// standard deviation) and covariances carry a scale c, per scalar (Scale<T> below), so that the
// same physical problem sits inside each format and the chi-square gate thresholds (NIS scales
// as 1/c) are representable.
#pragma once

#include <microkf_test/catch.hpp>
#include <microkf_test/scalar_limits.hpp>

#include <microkf/detail/chi_square_gate.hpp>
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/eigen.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/math.hpp>
#include <microkf/scalar/traits.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace bad_input {

using microkf::Status;
using microkf::q16_16;
using microkf::q1_31;

/// Units of the test problem per scalar: s = measurement standard deviation (the value unit),
/// c = covariance scale. Q1.31 holds values below 1 and NIS below 1: s = 2^-12 keeps 1e3-sigma
/// outliers (0.24) inside the range, c = 2^8 puts the 99.9 % gate (10.8 / 256) inside it.
template <class T>
struct Scale {
  static constexpr double s = 1.0;
  static constexpr double c = 1.0;
};
template <>
struct Scale<q1_31> {
  static constexpr double s = 1.0 / 4096.0;
  static constexpr double c = 256.0;
};

template <class T>
constexpr double var() {  // stored variance of one unit of s
  return Scale<T>::c * Scale<T>::s * Scale<T>::s;
}

using microkf_test::largest;

/// T(v) without leaving the caller's overflow flag raised (test set-up, not a filter step).
template <class T>
T make(double v) {
  const bool raised = microkf::overflow_flag();
  const T t(v);
  microkf::set_overflow_flag(raised);
  return t;
}

template <class T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <class T>
using Mat2 = Eigen::Matrix<T, 2, 2>;
template <class T>
using Input = Eigen::Matrix<T, 1, 1>;

template <class T>
Mat2<T> mat2(double a, double b, double c, double d) {
  Mat2<T> m;
  m(0, 0) = make<T>(a);
  m(0, 1) = make<T>(b);
  m(1, 0) = make<T>(c);
  m(1, 1) = make<T>(d);
  return m;
}
template <class T>
Vec2<T> vec2(double a, double b) {
  Vec2<T> v;
  v(0) = make<T>(a);
  v(1) = make<T>(b);
  return v;
}

/// The linear model, usable as an EKF/UKF process (f, jacobian, noise) and as (F, B, Q).
template <class T>
struct Process {
  Mat2<T> q0 = mat2<T>(0.02 * var<T>(), 0.0, 0.0, 0.08 * var<T>());  ///< Q per unit dt

  Mat2<T> F(const T& dt) const {
    Mat2<T> m;
    m(0, 1) = dt * T(0.5);
    m(1, 0) = T(0);
    if constexpr (microkf::is_fixed_point_v<T>) {
      // Q1.31 cannot hold 1 (T(1) saturates and raises the flag inside the step): build
      // 1 - dt/8 as 7/8 + (1/8 - dt/8), exact for dt in (0, 1).
      m(0, 0) = T(0.875) + (T(0.125) - dt * T(0.125));
      m(1, 1) = T(0.75) + (T(0.25) - dt * T(0.25));
    } else {
      m(0, 0) = T(1) - dt * T(0.125);
      m(1, 1) = T(1) - dt * T(0.25);
    }
    return m;
  }
  Eigen::Matrix<T, 2, 1> B(const T& dt) const {
    Eigen::Matrix<T, 2, 1> m;
    m(0) = dt * T(0.25);
    m(1) = dt * T(0.5);
    return m;
  }
  Mat2<T> Q(const T& dt) const { return q0 * dt; }

  // EKF / UKF process interface.
  Vec2<T> f(const Vec2<T>& x, const Input<T>& u, const T& dt) const {
    Vec2<T> out = F(dt) * x;
    out += B(dt) * u;
    return out;
  }
  Mat2<T> jacobian(const Vec2<T>&, const Input<T>&, const T& dt) const { return F(dt); }
  Mat2<T> noise(const T& dt) const { return Q(dt); }
};

/// A linear sensor z = H x + v, v ~ N(0, R), usable as an EKF/UKF measurement and as (H, R).
template <class T, int Rows>
struct Sensor {
  static constexpr int rows = Rows;
  Eigen::Matrix<T, Rows, 2> H;
  Eigen::Matrix<T, Rows, Rows> R;

  Eigen::Matrix<T, Rows, 1> h(const Vec2<T>& x) const {
    Eigen::Matrix<T, Rows, 1> z = H * x;
    return z;
  }
  Eigen::Matrix<T, Rows, 2> jacobian(const Vec2<T>&) const { return H; }
  Eigen::Matrix<T, Rows, Rows> noise() const { return R; }
};

/// Position sensor, variance 1 s^2.
template <class T>
Sensor<T, 1> position_sensor() {
  Sensor<T, 1> s;
  s.H(0, 0) = T(0.5) + T(0.5);  // 1 on every format but Q1.31, where it is 1 - 2^-31
  s.H(0, 1) = T(0);
  if constexpr (std::is_same_v<T, q1_31>) s.H(0, 0) = q1_31::max();
  s.R(0, 0) = make<T>(var<T>());
  return s;
}

/// Position and rate sensor, variances 1 and 2 s^2 (correlated 0.5 s^2). H = 7/8 I keeps the
/// gain (about P H / (H^2 P + R) = 0.9) below 1 for Q1.31.
template <class T>
Sensor<T, 2> pair_sensor() {
  Sensor<T, 2> s;
  s.H = mat2<T>(0.875, 0.0, 0.0, 0.875);
  s.R = mat2<T>(var<T>(), 0.5 * var<T>(), 0.5 * var<T>(), 2.0 * var<T>());
  return s;
}

template <class T>
Vec2<T> x0() {
  return vec2<T>(1.0 * Scale<T>::s, -0.5 * Scale<T>::s);
}
template <class T>
Mat2<T> P0() {
  return mat2<T>(4.0 * var<T>(), 0.5 * var<T>(), 0.5 * var<T>(), 1.0 * var<T>());
}
template <class T>
Input<T> u0() {
  Input<T> u;
  u(0) = make<T>(0.2 * Scale<T>::s);
  return u;
}
template <class T>
T dt0() {
  return T(0.5);
}

// ---- adapters: one interface for every filter ----------------------------------------------

template <class T>
microkf::MerweSigmaPoints<T> sigma_points() {
  // alpha = 1, beta = 0, kappa = 1: weights 1/3 and 1/6, all representable on Q1.31.
  return microkf::MerweSigmaPoints<T>{1.0, 0.0, 1.0};
}

/// KalmanFilter: linear predict (F(dt), B(dt), u, Q(dt)), update(H, R, z).
template <class T>
struct Kf {
  using Scalar = T;
  using Filter = microkf::KalmanFilter<T, 2, 1, 1>;
  static constexpr bool checks_dt = false;       ///< dt reaches a linear predict only inside F, B, Q
  static constexpr bool factors_P = false;       ///< does a step need a Cholesky factor of P?
  Filter f;
  explicit Kf(const Vec2<T>& x, const Mat2<T>& P, const microkf::FilterOptions& o = {})
      : f(x, P, o) {}
  Status predict(const Process<T>& m, const Input<T>& u, const T& dt) {
    return f.predict(m.F(dt), m.B(dt), u, m.Q(dt));
  }
  template <int Rows>
  microkf::UpdateResult<T, Rows> update(const Sensor<T, Rows>& s,
                                        const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s.H, s.R, z);
  }
};

/// ExtendedKalmanFilter with model-based steps (f, jacobian, noise; h, jacobian, noise).
template <class T>
struct Ekf {
  using Scalar = T;
  using Filter = microkf::ExtendedKalmanFilter<T, 2, 1, 1>;
  static constexpr bool checks_dt = true;
  static constexpr bool factors_P = false;
  Filter f;
  explicit Ekf(const Vec2<T>& x, const Mat2<T>& P, const microkf::FilterOptions& o = {})
      : f(x, P, o) {}
  Status predict(const Process<T>& m, const Input<T>& u, const T& dt) { return f.predict(m, u, dt); }
  template <int Rows>
  microkf::UpdateResult<T, Rows> update(const Sensor<T, Rows>& s,
                                        const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s, z);
  }
};

/// UnscentedKalmanFilter: unscented predict through f and unscented update through h.
template <class T>
struct Ukf {
  using Scalar = T;
  using Filter = microkf::UnscentedKalmanFilter<T, 2, 1, 1>;
  static constexpr bool checks_dt = true;
  static constexpr bool factors_P = true;
  Filter f;
  explicit Ukf(const Vec2<T>& x, const Mat2<T>& P, const microkf::FilterOptions& o = {})
      : f(x, P, sigma_points<T>(), o) {}
  Status predict(const Process<T>& m, const Input<T>& u, const T& dt) { return f.predict(m, u, dt); }
  template <int Rows>
  microkf::UpdateResult<T, Rows> update(const Sensor<T, Rows>& s,
                                        const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s, z);
  }
};

/// The hybrid filter: the UKF's linear predict (F, B, u, Q) and its unscented update.
template <class T>
struct Hybrid {
  using Scalar = T;
  using Filter = microkf::UnscentedKalmanFilter<T, 2, 1, 1>;
  static constexpr bool checks_dt = false;
  static constexpr bool factors_P = true;  // the unscented update draws from P
  Filter f;
  explicit Hybrid(const Vec2<T>& x, const Mat2<T>& P, const microkf::FilterOptions& o = {})
      : f(x, P, sigma_points<T>(), o) {}
  Status predict(const Process<T>& m, const Input<T>& u, const T& dt) {
    return f.predict(m.F(dt), m.B(dt), u, m.Q(dt));
  }
  template <int Rows>
  microkf::UpdateResult<T, Rows> update(const Sensor<T, Rows>& s,
                                        const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s, z);
  }
};

// ---- state comparison ------------------------------------------------------------------------

/// x and P as bytes, before a step.
template <class A>
struct Snapshot {
  using T = typename A::Scalar;
  Vec2<T> x;
  Mat2<T> P;
  explicit Snapshot(const A& a) : x(a.f.x()), P(a.f.P()) {}
  bool unchanged(const A& a) const {
    return std::memcmp(x.data(), a.f.x().data(), 2 * sizeof(T)) == 0 &&
           std::memcmp(P.data(), a.f.P().data(), 4 * sizeof(T)) == 0;
  }
};

/// What every ok step must leave: x and P finite, P exactly symmetric, diagonal >= 0.
template <class A>
void require_sane(const A& a) {
  using T = typename A::Scalar;
  const auto& x = a.f.x();
  const auto& P = a.f.P();
  for (int i = 0; i < 2; ++i) {
    REQUIRE(microkf::ScalarTraits<T>::is_finite(x(i)));
    for (int j = 0; j < 2; ++j) REQUIRE(microkf::ScalarTraits<T>::is_finite(P(i, j)));
    INFO("P(" << i << "," << i << ") = " << microkf::to_double(P(i, i)));
    REQUIRE(microkf::to_double(P(i, i)) >= 0.0);
  }
  REQUIRE(std::memcmp(&P(0, 1), &P(1, 0), sizeof(T)) == 0);
}

/// A filter that rejected a step must still work: a nominal predict and update succeed.
template <class A>
void require_still_works(A& a) {
  using T = typename A::Scalar;
  const Process<T> m;
  REQUIRE(a.predict(m, u0<T>(), dt0<T>()) == Status::ok);
  require_sane(a);
  const Sensor<T, 1> s = position_sensor<T>();
  Eigen::Matrix<T, 1, 1> z;
  z(0) = make<T>(microkf::to_double(a.f.x()(0)) + 0.5 * Scale<T>::s);
  REQUIRE(a.update(s, z).status == Status::ok);
  require_sane(a);
}

inline std::string name(Status s) { return microkf::to_string(s); }

// ---- the checks --------------------------------------------------------------------------------

/// NaN, +Inf, -Inf in each row of z (1- and 2-row sensors): invalid_input, nothing changed.
template <class A>
void nan_inf_in_z() {
  using T = typename A::Scalar;
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (double b : bad) {
    CAPTURE(b);
    {
      A a(x0<T>(), P0<T>());
      const Snapshot<A> before(a);
      Eigen::Matrix<T, 1, 1> z;
      z(0) = T(b);
      const auto r = a.update(position_sensor<T>(), z);
      CHECK(name(r.status) == name(Status::invalid_input));
      CHECK(before.unchanged(a));
      require_still_works(a);
    }
    for (int row = 0; row < 2; ++row) {
      CAPTURE(row);
      A a(x0<T>(), P0<T>());
      const Snapshot<A> before(a);
      Eigen::Matrix<T, 2, 1> z = vec2<T>(0.5, -0.25);
      z(row) = T(b);
      const auto r = a.update(pair_sensor<T>(), z);
      CHECK(name(r.status) == name(Status::invalid_input));
      CHECK(before.unchanged(a));
    }
  }
}

/// NaN/Inf in u: invalid_input, nothing changed.
template <class A>
void nan_inf_in_u() {
  using T = typename A::Scalar;
  for (double b : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    CAPTURE(b);
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Input<T> u;
    u(0) = T(b);
    CHECK(name(a.predict(Process<T>{}, u, dt0<T>())) == name(Status::invalid_input));
    CHECK(before.unchanged(a));
    require_still_works(a);
  }
}

/// NaN/Inf in dt: invalid_input, nothing changed. For the linear predicts (KF, hybrid) dt is
/// the caller's: it reaches the filter inside F(dt), B(dt) and Q(dt).
template <class A>
void nan_inf_in_dt() {
  using T = typename A::Scalar;
  for (double b : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    CAPTURE(b);
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    CHECK(name(a.predict(Process<T>{}, u0<T>(), T(b))) == name(Status::invalid_input));
    CHECK(before.unchanged(a));
    require_still_works(a);
  }
}

/// NaN/Inf inside Q (predict) and R (update): invalid_input, nothing changed.
template <class A>
void nan_inf_in_q_and_r() {
  using T = typename A::Scalar;
  for (double b : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    for (int k = 0; k < 3; ++k) {  // (0,0), (1,0), (1,1): the entries every filter reads
      CAPTURE(b, k);
      const int i = k == 0 ? 0 : 1, j = k == 2 ? 1 : 0;
      {
        A a(x0<T>(), P0<T>());
        const Snapshot<A> before(a);
        Process<T> m;
        m.q0(i, j) = T(b);
        m.q0(j, i) = T(b);
        CHECK(name(a.predict(m, u0<T>(), dt0<T>())) == name(Status::invalid_input));
        CHECK(before.unchanged(a));
      }
      {
        A a(x0<T>(), P0<T>());
        const Snapshot<A> before(a);
        Sensor<T, 2> s = pair_sensor<T>();
        s.R(i, j) = T(b);
        s.R(j, i) = T(b);
        CHECK(name(a.update(s, vec2<T>(0.5 * Scale<T>::s, 0.0)).status) ==
              name(Status::invalid_input));
        CHECK(before.unchanged(a));
      }
    }
  }
}

/// dt = 0 and dt < 0 in a model-based predict (EKF, UKF): invalid_input, nothing changed.
template <class A>
void dt_not_positive() {
  using T = typename A::Scalar;
  static_assert(A::checks_dt, "only model-based predicts take dt");
  for (double d : {0.0, -0.5, -1e-9}) {
    CAPTURE(d);
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    CHECK(name(a.predict(Process<T>{}, u0<T>(), make<T>(d))) == name(Status::invalid_input));
    CHECK(before.unchanged(a));
  }
  // A tiny positive dt is a valid step (8 lsb on fixed point: with fewer, the model's
  // 1 - dt/8 would round to 1, which Q1.31 cannot hold).
  A a(x0<T>(), P0<T>());
  T tiny;
  if constexpr (microkf::is_fixed_point_v<T>) {
    tiny = T::from_raw(8);
  } else {
    tiny = std::numeric_limits<T>::denorm_min();
  }
  CHECK(name(a.predict(Process<T>{}, u0<T>(), tiny)) == name(Status::ok));
  require_sane(a);
}

/// With symmetrize on, only the lower triangles of Q and R are read (filter_options.hpp): a
/// Q or R with garbage above the diagonal gives bit for bit the result of its lower triangle
/// mirrored, and P stays exactly symmetric.
template <class A>
void non_symmetric_q_and_r() {
  using T = typename A::Scalar;
  Process<T> sym, skew;
  skew.q0(0, 1) = make<T>(0.07 * var<T>());  // lower (1,0) stays 0
  A a(x0<T>(), P0<T>()), b(x0<T>(), P0<T>());
  REQUIRE(a.predict(skew, u0<T>(), dt0<T>()) == Status::ok);
  REQUIRE(b.predict(sym, u0<T>(), dt0<T>()) == Status::ok);
  CHECK(Snapshot<A>(b).unchanged(a));
  require_sane(a);

  Sensor<T, 2> s = pair_sensor<T>(), t = pair_sensor<T>();
  t.R(0, 1) = make<T>(-0.9 * var<T>());  // would make R indefinite if it were read
  const Vec2<T> z = vec2<T>(0.6 * Scale<T>::s, -0.2 * Scale<T>::s);
  const auto ra = a.update(t, z);
  const auto rb = b.update(s, z);
  CHECK(name(ra.status) == name(Status::ok));
  CHECK(name(rb.status) == name(Status::ok));
  CHECK(Snapshot<A>(b).unchanged(a));
  require_sane(a);
}

/// The same for P0: the contract says only the lower triangle of P is read.
template <class A>
void non_symmetric_p0() {
  using T = typename A::Scalar;
  Mat2<T> skew = P0<T>();
  skew(0, 1) = make<T>(-2.5 * var<T>());  // lower (1,0) = 0.5 var; the upper one is indefinite
  A a(x0<T>(), skew), b(x0<T>(), P0<T>());
  const Status sa = a.predict(Process<T>{}, u0<T>(), dt0<T>());
  const Status sb = b.predict(Process<T>{}, u0<T>(), dt0<T>());
  CHECK(name(sa) == name(sb));
  CHECK(Snapshot<A>(b).unchanged(a));
}

/// A step must never return ok with a negative variance on P's diagonal: an indefinite P0,
/// Q or R has to be reported (not_positive_definite, or invalid_input: an argument outside its
/// domain; saturated on fixed point when the indefinite products overflow), with nothing changed.
template <class A>
void require_rejected_or_sane(A& a, const Snapshot<A>& before, Status s) {
  CAPTURE(name(s));
  if (s == Status::ok) {
    require_sane(a);
  } else {
    // On fixed point the products of an indefinite matrix can leave the format's range before
    // the covariance is formed: the step then reports saturated, which is as final a rejection.
    const bool fixed_saturated =
        microkf::ScalarTraits<typename A::Scalar>::is_fixed_point && s == Status::saturated;
    CHECK((s == Status::not_positive_definite || s == Status::invalid_input || fixed_saturated));
    CHECK(before.unchanged(a));
  }
}

template <class A>
void non_positive_definite_p0() {
  using T = typename A::Scalar;
  // Negative variance, and a valid-looking diagonal with |correlation| > 1.
  for (const Mat2<T>& p : {mat2<T>(-1.0 * var<T>(), 0.0, 0.0, var<T>()),
                           mat2<T>(var<T>(), 2.0 * var<T>(), 2.0 * var<T>(), var<T>())}) {
    {
      A a(x0<T>(), p);
      const Snapshot<A> before(a);
      const Status s = a.predict(Process<T>{}, u0<T>(), dt0<T>());
      if (A::factors_P && A::checks_dt) {
        CHECK(name(s) == name(Status::not_positive_definite));  // the UKF factors P to draw
        CHECK(before.unchanged(a));
      } else {
        require_rejected_or_sane(a, before, s);
      }
    }
    {
      A a(x0<T>(), p);
      const Snapshot<A> before(a);
      Eigen::Matrix<T, 2, 1> z = vec2<T>(0.5 * Scale<T>::s, 0.0);
      const auto r = a.update(pair_sensor<T>(), z);
      require_rejected_or_sane(a, before, r.status);
      if (A::factors_P) CHECK(name(r.status) == name(Status::not_positive_definite));
    }
  }
}

template <class A>
void non_positive_definite_q() {
  using T = typename A::Scalar;
  for (const Mat2<T>& q : {mat2<T>(-40.0 * var<T>(), 0.0, 0.0, 0.08 * var<T>()),
                           mat2<T>(0.02 * var<T>(), 0.0, 0.0, -10.0 * var<T>())}) {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Process<T> m;
    m.q0 = q;
    require_rejected_or_sane(a, before, a.predict(m, u0<T>(), dt0<T>()));
  }
}

template <class A>
void non_positive_definite_r() {
  using T = typename A::Scalar;
  // (1) S = H P H^T + R not positive definite: not_positive_definite.
  {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Sensor<T, 1> s = position_sensor<T>();
    s.R(0, 0) = make<T>(-8.0 * var<T>());
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(0.5 * Scale<T>::s);
    const auto r = a.update(s, z);
    CHECK(name(r.status) == name(Status::not_positive_definite));
    CHECK(before.unchanged(a));
    require_still_works(a);
  }
  {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Sensor<T, 2> s = pair_sensor<T>();
    s.R = mat2<T>(var<T>(), 0.0, 0.0, -8.0 * var<T>());
    const auto r = a.update(s, vec2<T>(0.5 * Scale<T>::s, 0.0));
    CHECK(name(r.status) == name(Status::not_positive_definite));
    CHECK(before.unchanged(a));
  }
  // (2) R indefinite but S still positive definite: the posterior variance P R / (P + R) is
  // negative; the step must not report ok with it.
  {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Sensor<T, 1> s = position_sensor<T>();
    s.R(0, 0) = make<T>(-1.0 * var<T>());
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(0.5 * Scale<T>::s);
    require_rejected_or_sane(a, before, a.update(s, z).status);
  }
}

/// Singular innovation covariance: not_positive_definite, nothing changed.
template <class A>
void singular_innovation_covariance() {
  using T = typename A::Scalar;
  // Two identical rows and R = 0: S = [[a, a], [a, a]] has rank 1.
  {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Sensor<T, 2> s;
    s.H = mat2<T>(0.5, 0.0, 0.5, 0.0);
    s.R.setZero();
    const auto r = a.update(s, vec2<T>(0.25 * Scale<T>::s, 0.25 * Scale<T>::s));
    CAPTURE(microkf::to_double(r.S(0, 0)), microkf::to_double(r.S(1, 1)));
    if (std::is_same_v<T, q1_31> && r.status == Status::saturated) {
      // S = L D L^T with L21 = S21 / S11 = 1 exactly: Q1.31 cannot hold it, and the step
      // reports the saturation (the documented status of any step whose arithmetic clipped).
      SUCCEED("Q1.31: L21 = 1 saturates");
    } else {
      CHECK(name(r.status) == name(Status::not_positive_definite));
    }
    CHECK(before.unchanged(a));
    require_still_works(a);
  }
  // A sensor that sees nothing (H = 0) with R = 0: S = 0.
  {
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Sensor<T, 1> s;
    s.H.setZero();
    s.R.setZero();
    Eigen::Matrix<T, 1, 1> z;
    z(0) = T(0);
    CHECK(name(a.update(s, z).status) == name(Status::not_positive_definite));
    CHECK(before.unchanged(a));
  }
  // P = 0 and R = 0 (linear filters; the unscented ones cannot draw from P = 0 at all).
  {
    A a(x0<T>(), Mat2<T>::Zero());
    const Snapshot<A> before(a);
    Sensor<T, 1> s = position_sensor<T>();
    s.R.setZero();
    Eigen::Matrix<T, 1, 1> z;
    z(0) = T(0);
    CHECK(name(a.update(s, z).status) == name(Status::not_positive_definite));
    CHECK(before.unchanged(a));
  }
}

/// z = H x + k s for k sigma (s^2 = R, the prior variance adds 4 s^2: S = 5 s^2).
/// Returns z(0) as a double; the caller converts (a 1e12-sigma value does not fit fixed point).
template <class T>
double outlier(double k) {
  return microkf::to_double(x0<T>()(0)) + k * Scale<T>::s;
}

/// Outliers without the gate are fused when the step's results fit the format; a 1e12-sigma
/// value on fixed point does not even fit the measurement (the caller's conversion clips it):
/// the filter sees the clipped value, and reports ok or saturated.
template <class A>
void outliers_without_gate() {
  using T = typename A::Scalar;
  for (double k : {10.0, 1e3, 1e12, -1e12}) {
    CAPTURE(k);
    A a(x0<T>(), P0<T>());
    const Snapshot<A> before(a);
    Eigen::Matrix<T, 1, 1> z;
    const bool fits = std::abs(outlier<T>(k)) < largest<T>();
    z(0) = make<T>(outlier<T>(k));
    const auto r = a.update(position_sensor<T>(), z);
    CAPTURE(name(r.status), microkf::to_double(r.nis));
    if (fits && !(microkf::is_fixed_point_v<T> && std::abs(k) > 1e6)) {
      CHECK(name(r.status) == name(Status::ok));
      require_sane(a);
      if constexpr (!microkf::is_fixed_point_v<T>) {
        // The update moved the estimate by K y = 4/5 k s.
        const double expect = microkf::to_double(x0<T>()(0)) + 0.8 * k * Scale<T>::s;
        CHECK(std::abs(microkf::to_double(a.f.x()(0)) - expect) <= 1e-4 * std::abs(expect));
      }
    } else {
      CHECK((r.status == Status::ok || r.status == Status::saturated));
      if (r.ok()) require_sane(a);
      else CHECK(before.unchanged(a));
    }
  }
}

/// With the 99.9 % gate, 10, 1e3 and 1e12 sigma are rejected_by_gate (nothing changed) and a
/// 1-sigma measurement is fused.
template <class A>
void outliers_with_gate() {
  using T = typename A::Scalar;
  microkf::FilterOptions o;
  o.gate_threshold = microkf::chi_square_999[1] / Scale<T>::c;
  {
    A a(x0<T>(), P0<T>(), o);
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(outlier<T>(1.0));
    const auto r = a.update(position_sensor<T>(), z);
    CHECK(name(r.status) == name(Status::ok));
    require_sane(a);
  }
  for (double k : {10.0, -10.0, 1e3, -1e3, 1e12, -1e12}) {
    CAPTURE(k);
    A a(x0<T>(), P0<T>(), o);
    const Snapshot<A> before(a);
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(outlier<T>(k));
    const auto r = a.update(position_sensor<T>(), z);
    CAPTURE(microkf::to_double(r.nis), microkf::to_double(r.innovation(0)));
    if (std::abs(outlier<T>(k)) < largest<T>()) {
      CHECK(name(r.status) == name(Status::rejected_by_gate));
    } else {
      // z was clipped to the format's bound by the caller's conversion; z - H x may then not
      // fit either (x > 0, z = -max): saturated is the documented status of that step.
      CHECK((r.status == Status::rejected_by_gate || r.status == Status::saturated));
    }
    CHECK(before.unchanged(a));
    require_still_works(a);
  }
  // Two rows, one of them an outlier.
  {
    microkf::FilterOptions o2;
    o2.gate_threshold = microkf::chi_square_999[2] / Scale<T>::c;
    A a(x0<T>(), P0<T>(), o2);
    const Snapshot<A> before(a);
    const auto r = a.update(pair_sensor<T>(), vec2<T>(0.5 * Scale<T>::s, 1e3 * Scale<T>::s * 0.2));
    CHECK(name(r.status) == name(Status::rejected_by_gate));
    CHECK(before.unchanged(a));
  }
}

/// Results beyond the format: saturated on fixed point, invalid_input (an infinity) on
/// floating point; nothing changed.
template <class A>
void overflowing_values() {
  using T = typename A::Scalar;
  const double big = largest<T>();
  const Status expected = microkf::is_fixed_point_v<T> ? Status::saturated : Status::invalid_input;
  // Predict: P + Q beyond the range.
  {
    A a(x0<T>(), mat2<T>(0.9 * big, 0.0, 0.0, 0.9 * big));
    const Snapshot<A> before(a);
    Process<T> m;
    m.q0 = mat2<T>(0.9 * big, 0.0, 0.0, 0.9 * big);
    CHECK(name(a.predict(m, u0<T>(), dt0<T>())) == name(expected));
    CHECK(before.unchanged(a));
  }
  // Predict: the state leaves the range through B u.
  {
    A a(vec2<T>(0.9 * big, 0.9 * big), P0<T>());
    const Snapshot<A> before(a);
    Input<T> u;
    u(0) = make<T>(0.9 * big);
    CHECK(name(a.predict(Process<T>{}, u, dt0<T>())) == name(expected));
    CHECK(before.unchanged(a));
  }
  // Update: the innovation z - H x does not fit (x near the bottom, z near the top).
  {
    A a(vec2<T>(-0.75 * big, 0.0), P0<T>());
    const Snapshot<A> before(a);
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(0.75 * big);
    const auto r = a.update(position_sensor<T>(), z);
    CHECK(name(r.status) == name(expected));
    CHECK(before.unchanged(a));
  }
  // Update: S = H P H^T + R does not fit.
  {
    A a(x0<T>(), mat2<T>(0.75 * big, 0.0, 0.0, var<T>()));
    const Snapshot<A> before(a);
    Sensor<T, 1> s = position_sensor<T>();
    s.R(0, 0) = make<T>(0.75 * big);
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(0.5 * Scale<T>::s);
    const auto r = a.update(s, z);
    CHECK(name(r.status) == name(expected));
    CHECK(before.unchanged(a));
  }
}

} // namespace bad_input

/// One TEMPLATE_TEST_CASE per check; the variadic part is the list of adapters.
#define MICROKF_BAD_INPUT_CASE(title, check, tags, ...) \
  TEMPLATE_TEST_CASE(title, tags, __VA_ARGS__) { bad_input::check<TestType>(); }
