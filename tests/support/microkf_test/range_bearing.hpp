// Test models for the range-bearing reference case (ekf_range.json): a constant-velocity
// target [px, vx, py, vy] seen by a range-bearing sensor at the origin, generic over the scalar.
#pragma once

#include <microkf/scalar/traits.hpp>

#include <Eigen/Core>

#include <cmath>
#include <type_traits>

namespace microkf_test {

/// True for scalars whose atan2 returns angle / pi (Q1.31: pi is out of range).
template <class T, class = void>
struct angles_pi_scaled : std::false_type {};
template <class T>
struct angles_pi_scaled<T, std::void_t<decltype(microkf::ScalarTraits<T>::angles_pi_scaled)>>
    : std::integral_constant<bool, microkf::ScalarTraits<T>::angles_pi_scaled> {};

/// h(x) = [hypot(px, py), c * atan2(py, px)] in the filter's units: positions in whatever
/// scale the state uses (the range then has the same scale), the bearing in units of 1/c rad.
/// `bearing_per_native` converts the scalar's native atan2 unit (rad, or pi rad on Q1.31) to
/// the bearing unit; the Jacobian is FilterPy's [[dx/r, 0, dy/r, 0], [-dy/r^2, 0, dx/r^2, 0]]
/// times c.
template <class T>
struct RangeBearingSensor {
  static constexpr int rows = 2;
  using State = Eigen::Matrix<T, 4, 1>;
  double bearing_units_per_rad = 1.0;  // c
  Eigen::Matrix<T, 2, 2> R;

  Eigen::Matrix<T, 2, 1> h(const State& x) const {
    using std::atan2;
    using std::sqrt;
    Eigen::Matrix<T, 2, 1> z;
    const T dx = x(0), dy = x(2);
    if constexpr (std::is_floating_point_v<T>) {
      z(0) = std::hypot(dx, dy);  // as numpy.hypot
    } else {
      z(0) = sqrt(dx * dx + dy * dy);
    }
    const T native = atan2(dy, dx);
    const double native_rad = angles_pi_scaled<T>::value ? 3.14159265358979323846 : 1.0;
    const double c = bearing_units_per_rad * native_rad;
    z(1) = (c == 1.0) ? native : T(c) * native;
    return z;
  }

  Eigen::Matrix<T, 2, 4> jacobian(const State& x) const {
    using std::sqrt;
    const T dx = x(0), dy = x(2);
    T r;
    if constexpr (std::is_floating_point_v<T>) {
      r = std::hypot(dx, dy);
    } else {
      r = sqrt(dx * dx + dy * dy);
    }
    Eigen::Matrix<T, 2, 4> H = Eigen::Matrix<T, 2, 4>::Zero();
    H(0, 0) = dx / r;
    H(0, 2) = dy / r;
    if (bearing_units_per_rad == 1.0) {
      const T r2 = r * r;
      H(1, 0) = -dy / r2;
      H(1, 2) = dx / r2;
    } else {
      // c dy / r^2 as (c dy / r) / r: no intermediate outside [-1, 1) on Q1.31.
      const T c(bearing_units_per_rad);
      H(1, 0) = -((c * dy) / r) / r;
      H(1, 2) = ((c * dx) / r) / r;
    }
    return H;
  }

  Eigen::Matrix<T, 2, 2> noise() const { return R; }
};

/// Constant velocity with step dt: x = F(dt) x, F = blockdiag([[1, dt], [0, 1]] x 2), and a
/// fixed Q (the reference files use one dt and one Q).
template <class T>
struct ConstantVelocity4 {
  using State = Eigen::Matrix<T, 4, 1>;
  using Input = Eigen::Matrix<T, 0, 1>;
  Eigen::Matrix<T, 4, 4> Q;

  Eigen::Matrix<T, 4, 4> jacobian(const State&, const Input&, const T& dt) const {
    Eigen::Matrix<T, 4, 4> F = Eigen::Matrix<T, 4, 4>::Identity();
    F(0, 1) = dt;
    F(2, 3) = dt;
    return F;
  }
  State f(const State& x, const Input& u, const T& dt) const { return jacobian(x, u, dt) * x; }
  Eigen::Matrix<T, 4, 4> noise(const T&) const { return Q; }
};

} // namespace microkf_test
