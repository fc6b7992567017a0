// Models of the UKF reference cases, written once for every scalar type.
//
// Range case (ukf_range_a0.1_b2_k3mn.json): constant velocity, state [px, vx, py, vy],
// f(x) = F(dt) x, a range-bearing sensor at the origin, h(x) = [hypot(px, py), atan2(py, px)].
// Tilt case (the paper's estimator): state [theta, gyro bias], input the gyro rate,
// f(x) = [theta + dt (u - bias), bias], h(x) = g [sin theta, cos theta].
#pragma once

#include <microkf/scalar/traits.hpp>

#include <Eigen/Core>

#include <cmath>
#include <type_traits>

namespace ukf_models {

/// F(dt) of the constant-velocity model, state [px, vx, py, vy].
template <class T>
Eigen::Matrix<T, 4, 4> cv_transition(const T& dt) {
  Eigen::Matrix<T, 4, 4> F;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) F(i, j) = T(i == j ? 1.0 : 0.0);
  F(0, 1) = dt;
  F(2, 3) = dt;
  return F;
}

/// f(x) = F(dt) x = [px + dt vx, vx, py + dt vy, vy]. Identical to FilterPy's np.dot(F, x) in
/// every bit: its other products are 1 * x (exact) and 0 * x, whose addition is exact; written
/// out because Q1.31 has no 1.
template <class T>
struct RangeProcess {
  using State = Eigen::Matrix<T, 4, 1>;
  Eigen::Matrix<T, 4, 4> q;
  State f(const State& x, const Eigen::Matrix<T, 0, 1>&, const T& dt) const {
    State out;
    out(0) = x(0) + dt * x(1);
    out(1) = x(1);
    out(2) = x(2) + dt * x(3);
    out(3) = x(3);
    return out;
  }
  Eigen::Matrix<T, 4, 4> noise(const T&) const { return q; }
};

/// sqrt(a^2 + b^2) correctly rounded (barring double-rounding ties), as Python's math.hypot
/// (3.10+) computes it; glibc's hypot is within 1 ulp but not always correctly rounded, and the
/// reference's h used math.hypot (the two differ in the last bit at step 28 of the range case).
/// a^2 + b^2 is formed exactly as a double-double (products split by fma, sums by TwoSum), the
/// square root is refined by one Newton step on that exact residual. Assumes no overflow or
/// underflow of the squares (|a|, |b| within 1e-150 .. 1e150), which the test data satisfy.
inline double hypot_correctly_rounded(double a, double b) {
  const double pa = a * a, ea = std::fma(a, a, -pa);
  const double pb = b * b, eb = std::fma(b, b, -pb);
  const double s = pa + pb;                               // TwoSum(pa, pb) = s + t exactly
  const double bv = s - pa;
  const double t = (pa - (s - bv)) + (pb - bv);
  const double lo = t + (ea + eb);                        // a^2 + b^2 = s + lo (to ~2^-104)
  const double h = std::sqrt(s);
  const double hh = h * h, he = std::fma(h, h, -hh);     // h^2 = hh + he exactly
  const double residual = ((s - hh) - he) + lo;           // a^2 + b^2 - h^2
  return h + residual / (2.0 * h);
}

/// Range and bearing from the origin. On double this is a correctly rounded hypot (Python's
/// math.hypot, see above) and glibc's atan2 (Python's math.atan2). On other scalars sqrt(px^2 + py^2) and the scalar's atan2; for Q1.31 atan2
/// returns the angle divided by pi, so the bearing row is in units of pi there.
template <class T>
struct RangeMeasurement {
  static constexpr int rows = 2;
  using State = Eigen::Matrix<T, 4, 1>;
  Eigen::Matrix<T, 2, 2> r;
  Eigen::Matrix<T, 2, 1> h(const State& x) const {
    Eigen::Matrix<T, 2, 1> z;
    if constexpr (std::is_floating_point_v<T>) {
      if constexpr (std::is_same_v<T, double>)
        z(0) = hypot_correctly_rounded(x(0), x(2));
      else
        z(0) = std::hypot(x(0), x(2));
    } else {
      using std::sqrt;
      z(0) = sqrt(x(0) * x(0) + x(2) * x(2));
    }
    using std::atan2;
    z(1) = atan2(x(2), x(0));
    return z;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }
};

/// Tilt: theta_k = theta_{k-1} + dt (u_k - bias_{k-1}), bias constant.
template <class T>
struct TiltProcess {
  using State = Eigen::Matrix<T, 2, 1>;
  Eigen::Matrix<T, 2, 2> q;
  State f(const State& x, const Eigen::Matrix<T, 1, 1>& u, const T& dt) const {
    State out;
    out(0) = x(0) + dt * (u(0) - x(1));
    out(1) = x(1);
    return out;
  }
  Eigen::Matrix<T, 2, 2> noise(const T&) const { return q; }
};

/// Gravity seen by a two-axis accelerometer: z = g [sin theta, cos theta].
template <class T>
struct TiltMeasurement {
  static constexpr int rows = 2;
  using State = Eigen::Matrix<T, 2, 1>;
  T g;
  Eigen::Matrix<T, 2, 2> r;
  Eigen::Matrix<T, 2, 1> h(const State& x) const {
    using std::cos;
    using std::sin;
    Eigen::Matrix<T, 2, 1> z;
    z(0) = g * sin(x(0));
    z(1) = g * cos(x(0));
    return z;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }
};

/// A linear measurement z = H x (for the UKF = KF equivalences).
template <class T, int N, int Mz>
struct LinearMeasurement {
  static constexpr int rows = Mz;
  Eigen::Matrix<T, Mz, N> H;
  Eigen::Matrix<T, Mz, Mz> r;
  Eigen::Matrix<T, Mz, 1> h(const Eigen::Matrix<T, N, 1>& x) const {
    Eigen::Matrix<T, Mz, 1> z;
    for (int i = 0; i < Mz; ++i) {
      T acc = H(i, 0) * x(0);
      for (int k = 1; k < N; ++k) acc = acc + H(i, k) * x(k);
      z(i) = acc;
    }
    return z;
  }
  Eigen::Matrix<T, Mz, Mz> noise() const { return r; }
};

/// A linear process x' = F x + B u with a fixed Q (for the UKF = KF equivalences).
template <class T, int N, int P>
struct LinearProcess {
  Eigen::Matrix<T, N, N> F;
  Eigen::Matrix<T, N, P> B;
  Eigen::Matrix<T, N, N> q;
  Eigen::Matrix<T, N, 1> f(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, P, 1>& u,
                           const T&) const {
    Eigen::Matrix<T, N, 1> out;
    for (int i = 0; i < N; ++i) {
      T acc = F(i, 0) * x(0);
      for (int k = 1; k < N; ++k) acc = acc + F(i, k) * x(k);
      for (int k = 0; k < P; ++k) acc = acc + B(i, k) * u(k);
      out(i) = acc;
    }
    return out;
  }
  Eigen::Matrix<T, N, N> noise(const T&) const { return q; }
};

} // namespace ukf_models
