// Replays a FilterPy KF reference file (see oracle.hpp) through microkf::KalmanFilter on any
// scalar and records the worst deviation of every quantity over the run.
#pragma once

#include <microkf_test/oracle.hpp>

#include <microkf/kalman_filter.hpp>

#include <microkf_test/catch.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

namespace microkf_test {

/// Worst norm-wise relative deviations over a run (README rule: max|A - A_ref| / max|A_ref|;
/// y against max(|z|, |H x_prior|)), plus NIS and log-likelihood deviations normalised by their bounds.
struct ReplayReport {
  WorstDeviation x_prior, P_prior, x_post, P_post, y, S, K;
  WorstDeviation nis_over_bound, log_likelihood_over_bound;
  int updates = 0;
  int not_ok = 0;                    // updates or predicts that did not return Status::ok
  std::vector<microkf::Status> statuses;  // of the updates, in order
};

/// Smallest eigenvalue of the symmetric reference S (for the NIS sensitivity bound).
inline double min_eigenvalue(const Eigen::MatrixXd& S) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

/// Replays the file with the state scaled by `a`: x' = a x, P' = a^2 P, z' = a z, B' = a B,
/// Q' = a^2 Q, R' = a^2 R; F and H and hence K and the NIS are unchanged (a uniform change of
/// units). `rel` is the norm-wise relative tolerance used to normalise the NIS and
/// log-likelihood deviations by their first-order bounds:
///   |dNIS| <= 2 sqrt(NIS) |dy| / sqrt(lambda_min(S)) + rel NIS,  |dy| <= rel max|z|
/// (NIS = w^T w with w = L^-1 y), and |d ln N| <= 1/2 (m rel cond(S) + |dNIS|).
template <class T, int N, int M, int Nu>
ReplayReport replay_kf(const OracleCase& c, const microkf::FilterOptions& options, double a,
                       double rel) {
  using KF = microkf::KalmanFilter<T, N, M, Nu>;
  ReplayReport rep;
  KF kf(to_scalar<T, N, 1>(c.x0, a), to_scalar<T, N, N>(c.P0, a * a), options);
  const auto F = to_scalar<T, N, N>(*c.F);
  const auto H = to_scalar<T, M, N>(*c.H);
  const auto Q = to_scalar<T, N, N>(c.Q, a * a);
  typename KF::InputMatrix B;
  if constexpr (Nu > 0) B = to_scalar<T, N, Nu>(*c.B, a);
  for (const OracleStep& s : c.steps) {
    microkf::Status ps;
    if constexpr (Nu > 0) {
      ps = kf.predict(F, B, to_scalar<T, Nu, 1>(*s.u), Q);
    } else {
      ps = kf.predict(F, Q);
    }
    if (ps != microkf::Status::ok) ++rep.not_ok;
    rep.x_prior.add(relative_deviation(to_double(kf.x(), a), s.x_prior, max_abs(s.x_prior)), s.k);
    rep.P_prior.add(relative_deviation(to_double(kf.P(), a * a), s.P_prior, max_abs(s.P_prior)), s.k);
    if (s.z) {
      const Eigen::MatrixXd& Rd = s.R_override ? *s.R_override : c.R;
      typename KF::template Gain<M> K;
      const auto r = kf.update(H, to_scalar<T, M, M>(Rd, a * a), to_scalar<T, M, 1>(*s.z, a), K);
      ++rep.updates;
      rep.statuses.push_back(r.status);
      if (r.status != microkf::Status::ok) ++rep.not_ok;
      // y = z - H x cancels: its error scales with the larger of |z| and |H x_prior|.
      const double zscale = std::max(max_abs(*s.z), max_abs(*s.z - s.y));
      rep.y.add(relative_deviation(to_double(r.innovation, a), s.y, zscale), s.k);
      rep.S.add(relative_deviation(to_double(r.S, a * a), s.S, max_abs(s.S)), s.k);
      if (!(options.sequential_update && M > 1 && options.symmetrize)) {
        rep.K.add(relative_deviation(to_double(K), s.K, max_abs(s.K)), s.k);
      }
      const double lmin = min_eigenvalue(s.S);
      const double nis_bound =
          2.0 * std::sqrt(s.nis) * rel * zscale / std::sqrt(lmin) + rel * s.nis + 1e-300;
      const double dnis = std::fabs(microkf::to_double(r.nis) - s.nis);
      rep.nis_over_bound.add(dnis / nis_bound, s.k);
      if (options.compute_log_likelihood && s.log_likelihood_plain) {
        const double cond = max_abs(s.S) / lmin;
        const double ll_bound = 0.5 * (M * rel * cond + nis_bound);
        // The file's FilterPy value; FilterPy and the plain formula agree to ~1e-13 here.
        rep.log_likelihood_over_bound.add(
            std::fabs(microkf::to_double(r.log_likelihood) - s.log_likelihood) / ll_bound, s.k);
      }
    }
    rep.x_post.add(relative_deviation(to_double(kf.x(), a), s.x_post, max_abs(s.x_post)), s.k);
    rep.P_post.add(relative_deviation(to_double(kf.P(), a * a), s.P_post, max_abs(s.P_post)), s.k);
  }
  return rep;
}

/// The README's rule on x_prior, P_prior, x_post, P_post (each file's tolerance_hint times
/// `factor`), `rel` on y, S, K, the NIS and log-likelihood within their first-order bounds.
inline void require_within(const ReplayReport& r, const OracleCase& c, double rel, bool check_ll,
                           double factor = 1.0) {
  INFO("case " << c.name << ", worst at steps x_prior " << r.x_prior.step << ", P_prior "
               << r.P_prior.step << ", x_post " << r.x_post.step << ", P_post " << r.P_post.step
               << ", y " << r.y.step << ", S " << r.S.step << ", K " << r.K.step << ", NIS "
               << r.nis_over_bound.step);
  CHECK(r.not_ok == 0);
  CHECK(r.x_prior.value <= factor * c.rel_x_prior);
  CHECK(r.P_prior.value <= factor * c.rel_P_prior);
  CHECK(r.x_post.value <= factor * c.rel_x_post);
  CHECK(r.P_post.value <= factor * c.rel_P_post);
  CHECK(r.y.value <= rel);
  CHECK(r.S.value <= rel);
  CHECK(r.K.value <= rel);
  CHECK(r.nis_over_bound.value <= 1.0);
  if (check_ll) CHECK(r.log_likelihood_over_bound.value <= 1.0);
  // Printed so a run documents the agreement actually achieved (test logs, the report).
  WARN(c.name << ": max rel dev x_prior " << r.x_prior.value << " P_prior " << r.P_prior.value
              << " x_post " << r.x_post.value << " P_post " << r.P_post.value << " y "
              << r.y.value << " S " << r.S.value << " K " << r.K.value << " NIS/bound "
              << r.nis_over_bound.value << " ll/bound " << r.log_likelihood_over_bound.value);
}

} // namespace microkf_test
