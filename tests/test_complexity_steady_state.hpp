// SteadyStateKalmanFilter on Counted<double> against microkf/complexity.hpp: one constant-gain
// step (predict(u), update(z)) at one (n, m, p) point of the sweep. Included by the
// test_complexity_steady_state_*.cpp slices.
#pragma once

#include "test_complexity_sweep.hpp"

#include <microkf/steady_state_kalman_filter.hpp>

namespace complexity_test {

struct SteadyStateCounts {
  template <int N, int M, int P>
  void run() {
    Lcg g(static_cast<std::uint32_t>(3000 + 1000 * N + 100 * M + P));
    Eigen::Matrix<C, N, N> F = random_matrix<N, N>(g, 0.2);
    for (int i = 0; i < N; ++i) F(i, i) = F(i, i) + C(0.5);
    const Eigen::Matrix<C, N, P> B = random_matrix<N, P>(g);
    const Eigen::Matrix<C, N, N> Q = random_spd<N>(g, 0.01, 0.01);
    const Eigen::Matrix<C, M, N> H = random_matrix<M, N>(g);
    const Eigen::Matrix<C, M, M> R = random_spd<M>(g, 0.5, 0.2);
    const Eigen::Matrix<C, N, N> P0 = random_spd<N>(g, 1.0, 0.5);
    const Eigen::Matrix<C, P, 1> u = random_matrix<P, 1>(g);
    const Eigen::Matrix<C, M, 1> z = random_matrix<M, 1>(g);
    microkf::SteadyStateKalmanFilter<C, N, M, P> ss;
    // The gain's value does not change what a step executes: a few Riccati iterations are
    // enough (an infinite tolerance stops at the second).
    require_ok(ss.design(F, B, H, Q, R, P0, 4, 1e300), describe("steady-state design", N, M, P));
    ss.set_x(random_matrix<N, 1>(g));
    microkf::CountingScope scope;
    require_ok(ss.predict(u), describe("steady-state predict", N, M, P));
    require_ok(ss.update(z).status, describe("steady-state update", N, M, P));
    require_counts(scope.counts(), cx::steady_state_step(N, M, P).total(),
                   describe("steady-state step", N, M, P));
    ++points;
  }
  int points = 0;
};

} // namespace complexity_test
