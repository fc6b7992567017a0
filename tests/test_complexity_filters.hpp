// EKF, UKF and hybrid (linear predict, unscented update) on Counted<double> against
// microkf/complexity.hpp at one (n, m, p) point of the sweep. The user's f, h, Jacobians, Q and R
// compute in plain double (not counted) and count their calls, which must equal the formulas'
// call counts. Included by the test_complexity_nonlinear_*.cpp slices.
#pragma once

#include "test_complexity_sweep.hpp"

#include <microkf/extended_kalman_filter.hpp>
#include <microkf/unscented_kalman_filter.hpp>

namespace complexity_test {

template <int N, int M, int P>
struct NonlinearCase {
  Lcg g{static_cast<std::uint32_t>(7000 + 1000 * N + 100 * M + P)};
  Eigen::Matrix<C, N, 1> x0 = random_matrix<N, 1>(g);
  Eigen::Matrix<C, N, N> P0 = random_spd<N>(g, 1.0, 0.5);
  LinearProcess<N, P> process;
  NonlinearMeasurement<M, N> dense;      // dense R: the batch update
  NonlinearMeasurement<M, N> diagonal;   // diagonal R: the sequential update
  NonlinearMeasurement<M, N> dominant;   // S diagonally dominant: the UKF inverse does no pivoting
  Eigen::Matrix<C, P, 1> u = random_matrix<P, 1>(g);
  Eigen::Matrix<C, M, 1> z = random_matrix<M, 1>(g);
  C dt{0.01};

  NonlinearCase() {
    Eigen::Matrix<double, N, N> F;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) F(i, j) = (i == j ? 1.0 : 0.0) + 0.2 * g.next();
    process.F = F;
    for (int j = 0; j < P; ++j)
      for (int i = 0; i < N; ++i) process.B(i, j) = g.next();
    process.Q = random_spd<N>(g, 0.01, 0.01);
    Eigen::Matrix<double, M, N> H;
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < M; ++i) H(i, j) = g.next();
    dense.H = diagonal.H = dominant.H = H;
    dense.R = random_spd<M>(g, 0.5, 0.2);
    diagonal.R = random_diagonal<M>(g, 0.2, 1.0);
    dominant.R = random_spd<M>(g, 100.0, 0.2);
  }
};

inline void require_calls(const cx::Calls& expected, int f, int fj, int q, int h, int hj, int r,
                          const std::string& label) {
  INFO(label);
  CHECK(expected.f == f);
  CHECK(expected.f_jacobian == fj);
  CHECK(expected.q == q);
  CHECK(expected.h == h);
  CHECK(expected.h_jacobian == hj);
  CHECK(expected.r == r);
}

struct ExtendedKalmanFilterCounts {
  template <int N, int M, int P>
  void run() {
    NonlinearCase<N, M, P> k;
    using Filter = microkf::ExtendedKalmanFilter<C, N, M, P>;
    {
      Filter ekf(k.x0, k.P0);
      microkf::CountingScope scope;
      require_ok(ekf.predict(k.process, k.u, k.dt), describe("step status", N, M, P));
      const auto c = cx::ekf_predict(N);
      require_counts(scope.counts(), c.total(), describe("EKF predict", N, M, P));
      require_calls(c.calls, k.process.f_calls, k.process.jacobian_calls, k.process.noise_calls,
                    0, 0, 0, describe("EKF predict calls", N, M, P));
    }
    const cx::UpdateForm forms[] = {cx::UpdateForm::joseph, cx::UpdateForm::short_form,
                                    cx::UpdateForm::sequential_joseph,
                                    cx::UpdateForm::sequential_short};
    for (const auto form : forms) {
      microkf::FilterOptions o;
      const bool sequential = form == cx::UpdateForm::sequential_joseph ||
                              form == cx::UpdateForm::sequential_short;
      const bool joseph = form == cx::UpdateForm::joseph || form == cx::UpdateForm::sequential_joseph;
      o.covariance_form = joseph ? microkf::CovarianceForm::joseph : microkf::CovarianceForm::short_form;
      o.sequential_update = sequential;
      const NonlinearMeasurement<M, N>& sensor = sequential ? k.diagonal : k.dense;
      Filter ekf(k.x0, k.P0, o);
      const int h0 = sensor.h_calls, hj0 = sensor.jacobian_calls, r0 = sensor.noise_calls;
      microkf::CountingScope scope;
      const auto r = ekf.update(sensor, k.z);
      require_ok(r.status, describe("step status", N, M, P));
      const auto c = cx::ekf_update(N, M, form);
      const std::string label = describe(sequential ? "EKF sequential update" : "EKF batch update",
                                         N, M, P) + (joseph ? " (Joseph)" : " (short form)");
      require_counts(scope.counts(), c.total(), label);
      require_calls(c.calls, 0, 0, 0, sensor.h_calls - h0, sensor.jacobian_calls - hj0,
                    sensor.noise_calls - r0, label + " calls");
    }
    ++points;
  }
  int points = 0;
};

struct UnscentedCounts {
  template <int N, int M, int P>
  void run() {
    NonlinearCase<N, M, P> k;
    using Filter = microkf::UnscentedKalmanFilter<C, N, M, P>;
    const microkf::MerweSigmaPoints<C> merwe{1.0, 2.0, 0.0};
    {
      // UKF: unscented predict through f, then the unscented update.
      Filter ukf(k.x0, k.P0, merwe);
      microkf::CountingScope scope;
      require_ok(ukf.predict(k.process, k.u, k.dt), describe("step status", N, M, P));
      const auto c = cx::ukf_predict(N);
      require_counts(scope.counts(), c.total(), describe("UKF predict", N, M, P));
      require_calls(c.calls, k.process.f_calls, 0, k.process.noise_calls, 0, 0, 0,
                    describe("UKF predict calls", N, M, P));
      microkf::CountingScope update_scope;
      const auto r = ukf.update(k.dominant, k.z);
      require_ok(r.status, describe("step status", N, M, P));
      const auto u = cx::ukf_update(N, M);
      require_counts(update_scope.counts(), u.total(), describe("UKF update", N, M, P));
      require_calls(u.calls, 0, 0, 0, k.dominant.h_calls, 0, k.dominant.noise_calls,
                    describe("UKF update calls", N, M, P));
    }
    {
      // Hybrid: linear predict (with input when P > 0), unscented update; the whole step.
      Filter hybrid(k.x0, k.P0, merwe);
      const Eigen::Matrix<C, N, N> F = k.process.F.template cast<C>();
      const Eigen::Matrix<C, N, P> B = k.process.B.template cast<C>();
      const int h0 = k.dominant.h_calls;
      microkf::CountingScope scope;
      {
        microkf::CountingScope predict_scope;
        require_ok(hybrid.predict(F, B, k.u, k.process.Q), describe("step status", N, M, P));
        require_counts(predict_scope.counts(), cx::ukf_linear_predict(N, P).total(),
                               describe("hybrid linear predict", N, M, P));
      }
      require_ok(hybrid.update(k.dominant, k.z).status, describe("step status", N, M, P));
      const auto c = cx::step(cx::Filter::hybrid, N, M, P);
      require_counts(scope.counts(), c.total(), describe("hybrid step", N, M, P));
      require_calls(c.calls(), 0, 0, 0, k.dominant.h_calls - h0, 0, 1, describe("hybrid step calls", N, M, P));
    }
    ++points;
  }
  int points = 0;
};

} // namespace complexity_test
