// The range-bearing reference case (ekf_range.json) and a damped pendulum, written once in
// physical units, templated on the model scalar S, as a user of Scaled<ExtendedKalmanFilter> writes a model: constants
// built at set-up (microkf::model_constant), plain arithmetic and sqrt/atan2 found by ADL in the steps.
// S = double, float or microkf::IntegerFloat (the scaled fixed-point filters' model scalar).
#pragma once

#include <microkf/scaled_extended_kalman_filter.hpp>  // microkf::model_constant

#include <Eigen/Core>

#include <cmath>
#include <type_traits>

namespace microkf_test {

template <class S, int R, int C>
Eigen::Matrix<S, R, C> model_matrix(const Eigen::Matrix<double, R, C>& m) {
  Eigen::Matrix<S, R, C> out;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) out(i, j) = microkf::model_constant<S>(m(i, j));
  }
  return out;
}

/// x = F(dt) x with F = blockdiag([[1, dt], [0, 1]] x 2), state [px, vx, py, vy]; fixed Q.
template <class S>
struct PhysicalConstantVelocity {
  using State = Eigen::Matrix<S, 4, 1>;
  using Input = Eigen::Matrix<S, 0, 1>;
  Eigen::Matrix<S, 4, 4> Q;

  Eigen::Matrix<S, 4, 4> jacobian(const State&, const Input&, const S& dt) const {
    Eigen::Matrix<S, 4, 4> F = Eigen::Matrix<S, 4, 4>::Zero();
    for (int i = 0; i < 4; ++i) F(i, i) = S(1);
    F(0, 1) = dt;
    F(2, 3) = dt;
    return F;
  }
  State f(const State& x, const Input&, const S& dt) const {
    State next;
    next(0) = x(0) + dt * x(1);
    next(1) = x(1);
    next(2) = x(2) + dt * x(3);
    next(3) = x(3);
    return next;
  }
  Eigen::Matrix<S, 4, 4> noise(const S&) const { return Q; }
};

/// z = [hypot(px, py), atan2(py, px)] (metres, radians) from a sensor at the origin;
/// H = [[dx/r, 0, dy/r, 0], [-dy/r^2, 0, dx/r^2, 0]] (FilterPy's HJacobian).
template <class S>
struct PhysicalRangeBearing {
  static constexpr int rows = 2;
  using State = Eigen::Matrix<S, 4, 1>;
  Eigen::Matrix<S, 2, 2> R;

  static S range(const S& dx, const S& dy) {
    using std::sqrt;
    return sqrt(dx * dx + dy * dy);
  }
  Eigen::Matrix<S, 2, 1> h(const State& x) const {
    using std::atan2;
    Eigen::Matrix<S, 2, 1> z;
    z(0) = range(x(0), x(2));
    z(1) = atan2(x(2), x(0));
    return z;
  }
  Eigen::Matrix<S, 2, 4> jacobian(const State& x) const {
    const S dx = x(0), dy = x(2);
    const S r = range(dx, dy);
    const S r2 = r * r;
    Eigen::Matrix<S, 2, 4> H = Eigen::Matrix<S, 2, 4>::Zero();
    H(0, 0) = dx / r;
    H(0, 2) = dy / r;
    H(1, 0) = -dy / r2;
    H(1, 2) = dx / r2;
    return H;
  }
  Eigen::Matrix<S, 2, 2> noise() const { return R; }
};

/// A damped pendulum, x = [theta (rad), omega (rad/s)], no input:
///   theta' = theta + dt omega,  omega' = omega - dt (g / L sin theta + c omega).
/// F couples the two states both ways (F_01 = dt, F_10 = -dt g / L cos theta): with dt = 0.01
/// their product is 2e-3, so on Q16.16 the two cannot both keep 12 significant bits.
template <class S>
struct PhysicalPendulum {
  using State = Eigen::Matrix<S, 2, 1>;
  using Input = Eigen::Matrix<S, 0, 1>;
  S g_over_L = microkf::model_constant<S>(9.81 / 0.5);
  S damping = microkf::model_constant<S>(0.1);
  Eigen::Matrix<S, 2, 2> Q;

  State f(const State& x, const Input&, const S& dt) const {
    using std::sin;
    State next;
    next(0) = x(0) + dt * x(1);
    next(1) = x(1) - dt * (g_over_L * sin(x(0)) + damping * x(1));
    return next;
  }
  Eigen::Matrix<S, 2, 2> jacobian(const State& x, const Input&, const S& dt) const {
    using std::cos;
    Eigen::Matrix<S, 2, 2> F;
    F(0, 0) = S(1);
    F(0, 1) = dt;
    F(1, 0) = -(dt * g_over_L * cos(x(0)));
    F(1, 1) = S(1) - dt * damping;
    return F;
  }
  Eigen::Matrix<S, 2, 2> noise(const S&) const { return Q; }
};

/// The pendulum bob's horizontal position z = L sin theta (m), L = 0.5 m.
template <class S>
struct PhysicalBobPosition {
  static constexpr int rows = 1;
  S length = microkf::model_constant<S>(0.5);
  Eigen::Matrix<S, 1, 1> R;

  Eigen::Matrix<S, 1, 1> h(const Eigen::Matrix<S, 2, 1>& x) const {
    using std::sin;
    Eigen::Matrix<S, 1, 1> z;
    z(0) = length * sin(x(0));
    return z;
  }
  Eigen::Matrix<S, 1, 2> jacobian(const Eigen::Matrix<S, 2, 1>& x) const {
    using std::cos;
    Eigen::Matrix<S, 1, 2> H;
    H(0, 0) = length * cos(x(0));
    H(0, 1) = S(0);
    return H;
  }
  Eigen::Matrix<S, 1, 1> noise() const { return R; }
};

} // namespace microkf_test
