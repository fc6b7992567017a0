// The cost of the library's scaling on the host: one step (predict + update) of
// Scaled<KalmanFilter<T, ...>> with word inputs (predict_raw, update_raw: no floating point)
// against the same KalmanFilter<T, ...> step on matrices already in stored units (what a user
// who scales by hand runs). Both loops in one run, each timed 15 times; the minimum counts.
//
//   bench_scaled [steps per run, default 200000]
//
// Cases: the 2-state tilt KF (angle, gyro bias, gyro input; the scaling's worst ratio, its
// bookkeeping is O(N) against an O(N^3) step), the 4-state constant-velocity KF with an
// input and a correlated 2-row R (the FilterPy kf_cv2d_ctrl model), and the tilt EKF with the
// gravity measurement (examples/tilt/tilt_scaled_ekf.hpp): Scaled<ExtendedKalmanFilter>
// evaluating the SI model in IntegerFloat against ExtendedKalmanFilter<q16_16> evaluating the
// same model code in q16_16 (the SI values happen to fit q16_16 for this model).
#include "tilt_scaled_ekf.hpp"

#include <microkf/scaled_extended_kalman_filter.hpp>
#include <microkf/scaled_kalman_filter.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace {

using microkf::q16_16;
using Clock = std::chrono::steady_clock;

template <class Step>
double best_ns(int steps, Step&& step) {
  double best = 1e30;
  for (int rep = 0; rep < 15; ++rep) {
    const auto t0 = Clock::now();
    for (int i = 0; i < steps; ++i) step(i);
    const auto t1 = Clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / steps);
  }
  return best;
}

/// A scaled filter and its unscaled twin on the scaled one's stored model.
template <int N, int M, int Nu>
void compare(const char* name, const microkf::LinearModel<N, M, Nu>& model,
             const Eigen::Matrix<double, N, 1>& x0, const Eigen::Matrix<double, N, N>& P0, int steps) {
  using Scaled = microkf::Scaled<microkf::KalmanFilter<q16_16, N, M, Nu>>;
  using Plain = microkf::KalmanFilter<q16_16, N, M, Nu>;
  Scaled scaled(model, x0, P0);
  Plain plain(scaled.x_stored(), scaled.P_stored());
  // The unscaled filter runs the scaled one's stored model (its units at set-up; Q~ rounded
  // and added every step instead of accumulated): the same arithmetic without the units.
  const auto F = scaled.F_stored();
  const auto B = scaled.B_stored();
  const auto Q = scaled.Q_stored();
  const auto H = scaled.H_stored();
  const auto R = scaled.R_stored();
  auto inputs = [](int i, Eigen::Matrix<q16_16, Nu, 1>& u, Eigen::Matrix<q16_16, M, 1>& z) {
    for (int l = 0; l < Nu; ++l) u(l) = q16_16::from_raw(1000 + (i & 63));
    for (int k = 0; k < M; ++k) z(k) = q16_16::from_raw(((i * 37 + 11 * k) & 1023) - 512);
  };
  const double scaled_ns = best_ns(steps, [&](int i) {
    Eigen::Matrix<q16_16, Nu, 1> u;
    Eigen::Matrix<q16_16, M, 1> z;
    inputs(i, u, z);
    if constexpr (Nu > 0) {
      scaled.predict_raw(u, -4);
    } else {
      scaled.predict();
    }
    scaled.update_raw(z, -6);
  });
  const double plain_ns = best_ns(steps, [&](int i) {
    Eigen::Matrix<q16_16, Nu, 1> u;
    Eigen::Matrix<q16_16, M, 1> z;
    inputs(i, u, z);
    if constexpr (Nu > 0) {
      plain.predict(F, B, u, Q);
    } else {
      plain.predict(F, Q);
    }
    plain.update(H, R, z);
  });
  std::printf("%-28s scaled %7.1f ns/step   unscaled %7.1f ns/step   ratio %.2f\n", name, scaled_ns,
              plain_ns, scaled_ns / plain_ns);
}

/// The tilt EKF, scaled (model in IntegerFloat, word inputs) against unscaled (model in q16_16).
void compare_tilt_ekf(int steps) {
  using Scaled = microkf::Scaled<microkf::ExtendedKalmanFilter<q16_16, 2, 2, 1>>;
  using S = Scaled::ModelScalar;
  using Plain = microkf::ExtendedKalmanFilter<q16_16, 2, 2, 1>;
  const double dt = 1.0 / 285.7, g = 9.81, r = g * g * 7.6e-5;
  Eigen::Matrix2d P0;
  P0 << 0.03, 0, 0, 0.0027;
  Scaled scaled(Eigen::Vector2d::Zero(), P0);
  Plain plain(Eigen::Matrix<q16_16, 2, 1>::Zero(), P0.cast<q16_16>());
  tilt::SiTiltProcess<S> sp;
  tilt::SiGravity<S> sg;
  sp.q << S::from_double(1e-9), S(0), S(0), S::from_double(3e-11);
  sg.g = S::from_double(g);
  sg.r << S::from_double(r), S(0), S(0), S::from_double(r);
  const S sdt = S::from_double(dt);
  tilt::SiTiltProcess<q16_16> pp;
  tilt::SiGravity<q16_16> pg;
  pp.q << q16_16(1e-9), q16_16(0), q16_16(0), q16_16(3e-11);
  pg.g = q16_16(g);
  pg.r << q16_16(r), q16_16(0), q16_16(0), q16_16(r);
  const q16_16 pdt(dt);
  // z = g [sin d, cos d] near the frame angle (d small), as the rotated measurement is.
  auto inputs = [](int i, Eigen::Matrix<q16_16, 1, 1>& u, Eigen::Matrix<q16_16, 2, 1>& z) {
    u(0) = q16_16::from_raw(1000 + (i & 63));
    z(0) = q16_16::from_raw(((i * 37) & 1023) - 512);
    z(1) = q16_16::from_raw(642908 + ((i * 11) & 255));  // about 9.81
  };
  const double scaled_ns = best_ns(steps, [&](int i) {
    Eigen::Matrix<q16_16, 1, 1> u;
    Eigen::Matrix<q16_16, 2, 1> z;
    inputs(i, u, z);
    scaled.predict_raw(sp, u, 0, sdt);
    scaled.update_raw(sg, z, 0);
  });
  const double plain_ns = best_ns(steps, [&](int i) {
    Eigen::Matrix<q16_16, 1, 1> u;
    Eigen::Matrix<q16_16, 2, 1> z;
    inputs(i, u, z);
    plain.predict(pp, u, pdt);
    plain.update(pg, z);
  });
  std::printf("%-28s scaled %7.1f ns/step   unscaled %7.1f ns/step   ratio %.2f\n", "tilt EKF (2 states, 2 rows)",
              scaled_ns, plain_ns, scaled_ns / plain_ns);
}

} // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 200000;
  std::printf("q16_16 KF step (predict + update), min of 15 runs of %d steps\n", steps);
  {
    const double dt = 1.0 / 285.7;
    microkf::LinearModel<2, 1, 1> m;
    m.F << 1, -dt, 0, 1;
    m.B << dt, 0;
    m.Q << 1e-9, 0, 0, 3e-11;
    m.H << 1, 0;
    m.R << 7.6e-5;
    Eigen::Matrix2d P0;
    P0 << 0.03, 0, 0, 0.0027;
    compare<2, 1, 1>("tilt KF (2 states, 1 input)", m, Eigen::Vector2d::Zero(), P0, steps);
  }
  {
    const double dt = 0.1;
    microkf::LinearModel<4, 2, 2> m;
    m.F << 1, dt, 0, 0, 0, 1, 0, 0, 0, 0, 1, dt, 0, 0, 0, 1;
    m.B << dt * dt / 2, 0, dt, 0, 0, dt * dt / 2, 0, dt;
    const double q = 0.04;
    m.Q << q * dt * dt * dt * dt / 4, q * dt * dt * dt / 2, 0, 0, q * dt * dt * dt / 2, q * dt * dt, 0, 0, 0, 0,
        q * dt * dt * dt * dt / 4, q * dt * dt * dt / 2, 0, 0, q * dt * dt * dt / 2, q * dt * dt;
    m.H << 1, 0, 0, 0, 0, 0, 1, 0;
    m.R << 0.25, 0.05, 0.05, 0.36;
    const Eigen::Vector4d P0d(4, 1, 4, 1);
    compare<4, 2, 2>("constant velocity (4, 2, 2)", m, Eigen::Vector4d::Zero(), P0d.asDiagonal(), steps);
  }
  std::printf("q16_16 EKF step (model-based predict + update)\n");
  compare_tilt_ekf(steps);
  return 0;
}
