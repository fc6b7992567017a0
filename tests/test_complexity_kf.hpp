// KalmanFilter on Counted<double> against microkf/complexity.hpp: predict with and without
// input, and the four update variants (batch Joseph and short form, sequential rows in either
// form), at one (n, m, p) point of the sweep. Included by the test_complexity_kf_*.cpp slices.
#pragma once

#include "test_complexity_sweep.hpp"

#include <microkf/kalman_filter.hpp>

namespace complexity_test {

struct KalmanFilterCounts {
  template <int N, int M, int P>
  void run() {
    Lcg g(static_cast<std::uint32_t>(1000 * N + 100 * M + P));
    using Filter = microkf::KalmanFilter<C, N, M, P>;
    const Eigen::Matrix<C, N, 1> x0 = random_matrix<N, 1>(g);
    const Eigen::Matrix<C, N, N> P0 = random_spd<N>(g, 1.0, 0.5);
    Eigen::Matrix<C, N, N> F = random_matrix<N, N>(g, 0.2);
    for (int i = 0; i < N; ++i) F(i, i) = F(i, i) + C(1.0);
    const Eigen::Matrix<C, N, P> B = random_matrix<N, P>(g);
    const Eigen::Matrix<C, P, 1> u = random_matrix<P, 1>(g);
    const Eigen::Matrix<C, N, N> Q = random_spd<N>(g, 0.01, 0.01);
    const Eigen::Matrix<C, M, N> H = random_matrix<M, N>(g);
    const Eigen::Matrix<C, M, M> R_dense = random_spd<M>(g, 0.5, 0.2);
    const Eigen::Matrix<C, M, M> R_diag = random_diagonal<M>(g, 0.2, 1.0);
    const Eigen::Matrix<C, M, 1> z = random_matrix<M, 1>(g);

    {
      Filter kf(x0, P0);
      microkf::CountingScope scope;
      require_ok(kf.predict(F, Q), describe("step status", N, M, P));
      require_counts(scope.counts(), cx::kf_predict(N, 0).total(),
                             describe("KF predict(F, Q)", N, M, 0));
    }
    if constexpr (P > 0) {
      Filter kf(x0, P0);
      microkf::CountingScope scope;
      require_ok(kf.predict(F, B, u, Q), describe("step status", N, M, P));
      require_counts(scope.counts(), cx::kf_predict(N, P).total(),
                             describe("KF predict(F, B, u, Q)", N, M, P));
    }
    const cx::UpdateForm forms[] = {cx::UpdateForm::joseph, cx::UpdateForm::short_form,
                                    cx::UpdateForm::sequential_joseph,
                                    cx::UpdateForm::sequential_short};
    for (const auto form : forms) {
      microkf::FilterOptions o;
      const bool sequential = form == cx::UpdateForm::sequential_joseph ||
                              form == cx::UpdateForm::sequential_short;
      o.covariance_form = (form == cx::UpdateForm::joseph ||
                           form == cx::UpdateForm::sequential_joseph)
                              ? microkf::CovarianceForm::joseph
                              : microkf::CovarianceForm::short_form;
      o.sequential_update = sequential;
      const Eigen::Matrix<C, M, M>& R = sequential ? R_diag : R_dense;
      Filter kf(x0, P0, o);
      require_ok(kf.predict(F, B, u, Q), describe("step status", N, M, P));
      microkf::CountingScope scope;
      const auto r = kf.template update<M>(H, R, z);
      require_ok(r.status, describe("step status", N, M, P));
      require_counts(scope.counts(), cx::kf_update(N, M, form).total(),
                             describe(sequential ? "KF sequential update" : "KF batch update", N,
                                      M, P) +
                                 (o.covariance_form == microkf::CovarianceForm::joseph
                                      ? " (Joseph)"
                                      : " (short form)"));
    }
    {
      // One whole step, against the step formula the benchmark uses.
      Filter kf(x0, P0);
      microkf::CountingScope scope;
      require_ok(kf.predict(F, B, u, Q), describe("step status", N, M, P));
      require_ok(kf.template update<M>(H, R_dense, z).status, describe("step status", N, M, P));
      require_counts(scope.counts(), cx::step(cx::Filter::kf, N, M, P).total(),
                             describe("KF predict + update", N, M, P));
    }
    ++points;
  }
  int points = 0;
};
} // namespace complexity_test

