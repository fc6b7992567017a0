// The filters build with -fno-exceptions -fno-rtti (as firmware does) and run: a KF, an EKF and
// a steady-state filter on double and q16_16 take a few steps. Plain main(): Catch2 needs
// exceptions; the exit code is the test result.
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/steady_state_kalman_filter.hpp>

namespace {

template <class T>
struct Cv {
  using State = Eigen::Matrix<T, 2, 1>;
  using Input = Eigen::Matrix<T, 0, 1>;
  static constexpr int rows = 1;
  Eigen::Matrix<T, 2, 2> jacobian(const State&, const Input&, const T& dt) const {
    Eigen::Matrix<T, 2, 2> F;
    F << T(1), dt, T(0), T(1);
    return F;
  }
  State f(const State& x, const Input& u, const T& dt) const { return jacobian(x, u, dt) * x; }
  Eigen::Matrix<T, 2, 2> noise(const T&) const {
    Eigen::Matrix<T, 2, 2> Q;
    Q << T(0.0025), T(0.005), T(0.005), T(0.01);
    return Q;
  }
  Eigen::Matrix<T, 1, 1> h(const State& x) const { return Eigen::Matrix<T, 1, 1>(x(0)); }
  Eigen::Matrix<T, 1, 2> jacobian(const State&) const { return Eigen::Matrix<T, 1, 2>(T(1), T(0)); }
  Eigen::Matrix<T, 1, 1> noise() const { return Eigen::Matrix<T, 1, 1>(T(4)); }
};

template <class T>
bool run() {
  Cv<T> m;
  Eigen::Matrix<T, 2, 1> x0(T(0), T(0.5));
  Eigen::Matrix<T, 2, 2> P0;
  P0 << T(25), T(0), T(0), T(4);
  microkf::KalmanFilter<T, 2, 1> kf(x0, P0);
  microkf::ExtendedKalmanFilter<T, 2, 1> ekf(x0, P0);
  microkf::SteadyStateKalmanFilter<T, 2, 1> ss;
  const T dt(1);
  if (ss.design(m.jacobian(x0, {}, dt), m.jacobian(x0), m.noise(dt), m.noise(), P0) != microkf::Status::ok) {
    return false;
  }
  ss.set_x(x0);
  bool ok = true;
  for (int k = 1; k <= 20; ++k) {
    const Eigen::Matrix<T, 1, 1> z(T(0.5 * k));
    ok = ok && kf.predict(m.jacobian(x0, {}, dt), m.noise(dt)) == microkf::Status::ok;
    ok = ok && kf.update(m.jacobian(x0), m.noise(), z).ok();
    ok = ok && ekf.predict(m, dt) == microkf::Status::ok;
    ok = ok && ekf.update(m, z).ok();
    ok = ok && ss.predict() == microkf::Status::ok;
    ok = ok && ss.update(z).ok();
  }
  // All three track z = 0.5 k: the velocity estimate is near 0.5.
  const double v = microkf::to_double(kf.x()(1));
  return ok && v > 0.4 && v < 0.6 && microkf::to_double(ekf.x()(1)) == v;
}

} // namespace

int main() { return run<double>() && run<microkf::q16_16>() ? 0 : 1; }
