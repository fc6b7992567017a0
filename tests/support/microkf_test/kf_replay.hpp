// Replays a FilterPy reference file (see oracle.hpp) through a microkf filter on any scalar and
// records the worst deviation of every quantity over the run.
#pragma once

#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>

#include <microkf/kalman_filter.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

namespace microkf_test {

/// Absolute error bounds of one step, in the filter's (scaled) units.
struct StepBound {
  double x_prior = 0, P_prior = 0, x_post = 0, P_post = 0, y = 0, S = 0, K = 0;
};

/// Tolerances of one replay. Without per_step: the README's norm-wise relative rule
/// max|A - A_ref| <= rel * max|A_ref| (y against max(|z|, |H x_prior|), since y = z - H x
/// cancels). With per_step: |A - A_ref| <= bound_k at every step k (derived_tolerance.hpp);
/// the report then holds the worst ratio deviation / bound, which must be <= 1.
struct ReplayTolerance {
  double x_prior = 1e-9, P_prior = 1e-9, x_post = 1e-9, P_post = 1e-9, y = 1e-9, S = 1e-9, K = 1e-9;
  const std::vector<StepBound>* per_step = nullptr;
  double nis_abs = 0.0;       // rounding of the NIS itself (fixed point)
  double nis_max = INFINITY;  // NIS values the format cannot hold are not compared

  /// The README's rule for a double replay: the file's tolerance_hint, `rel` for y, S, K.
  static ReplayTolerance from_hint(const OracleCase& c, double rel) {
    ReplayTolerance t;
    t.x_prior = c.rel_x_prior;
    t.P_prior = c.rel_P_prior;
    t.x_post = c.rel_x_post;
    t.P_post = c.rel_P_post;
    t.y = t.S = t.K = rel;
    return t;
  }
};

/// Worst deviations over a run (relative, or deviation / bound with per-step bounds), and the
/// NIS and log-likelihood deviations divided by their first-order bounds.
struct ReplayReport {
  WorstDeviation x_prior, P_prior, x_post, P_post, y, S, K;
  WorstDeviation nis_over_bound, log_likelihood_over_bound;
  int updates = 0;
  int not_ok = 0;                         // steps that did not return Status::ok
  std::vector<microkf::Status> statuses;  // of the updates, in order
  bool per_step = false;
};

/// Smallest eigenvalue of a symmetric reference S.
inline double min_eigenvalue(const Eigen::MatrixXd& S) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues()(0);
}

/// The reference of one step in the filter's units: x' = a x, P' = a^2 P, z' = D z,
/// y' = D y, S' = D S D, K' = a K D^-1.
struct ScaledStep {
  Eigen::MatrixXd x_prior, P_prior, x_post, P_post, z, y, S, K;
  ScaledStep(const OracleStep& s, double a, const Eigen::MatrixXd& D) {
    x_prior = a * s.x_prior;
    P_prior = a * a * s.P_prior;
    x_post = a * s.x_post;
    P_post = a * a * s.P_post;
    if (s.z) {
      z = D * *s.z;
      y = D * s.y;
      S = D * s.S * D;
      K = a * s.K * D.inverse();
    }
  }
};

/// Drives one replay. `predict(filter, step)` returns the predict Status; `update(filter,
/// step, z_scaled, K)` returns the UpdateResult. Everything is compared in the filter's units.
template <class Filter, class Predict, class Update>
ReplayReport replay(Filter& filter, const OracleCase& c, const microkf::FilterOptions& options,
                    double a, const Eigen::MatrixXd& D, const ReplayTolerance& tol,
                    Predict&& predict, Update&& update) {
  constexpr int M = Filter::measurements;
  ReplayReport rep;
  rep.per_step = tol.per_step != nullptr;
  const bool compare_K = !(options.sequential_update && options.symmetrize && M > 1);
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    const OracleStep& s = c.steps[i];
    const ScaledStep ref(s, a, D);
    const StepBound* b = tol.per_step ? &(*tol.per_step)[i] : nullptr;
    auto dev = [&](const Eigen::MatrixXd& got, const Eigen::MatrixXd& want, double rel_scale,
                   double bound) { return max_abs_diff(got, want) / (b ? bound : rel_scale); };
    if (predict(filter, s) != microkf::Status::ok) ++rep.not_ok;
    rep.x_prior.add(dev(microkf_test::to_double(filter.x()), ref.x_prior, max_abs(ref.x_prior), b ? b->x_prior : 0), s.k);
    rep.P_prior.add(dev(microkf_test::to_double(filter.P()), ref.P_prior, max_abs(ref.P_prior), b ? b->P_prior : 0), s.k);
    if (s.z) {
      Eigen::Matrix<typename Filter::Scalar, Filter::states, M> K;
      const auto r = update(filter, s, ref.z, K);
      ++rep.updates;
      rep.statuses.push_back(r.status);
      if (r.status != microkf::Status::ok) ++rep.not_ok;
      const double zscale = std::max(max_abs(ref.z), max_abs(ref.z - ref.y));
      rep.y.add(dev(microkf_test::to_double(r.innovation), ref.y, zscale, b ? b->y : 0), s.k);
      rep.S.add(dev(microkf_test::to_double(r.S), ref.S, max_abs(ref.S), b ? b->S : 0), s.k);
      if (compare_K) rep.K.add(dev(microkf_test::to_double(K), ref.K, max_abs(ref.K), b ? b->K : 0), s.k);
      // NIS = w^T w, w = L^-1 y (S = L L^T): |dNIS| <= 2 sqrt(NIS) |dy| / sqrt(lambda_min)
      // + NIS |dS| / lambda_min + the rounding of the NIS itself.
      const double lmin = min_eigenvalue(ref.S), Smax = max_abs(ref.S);
      const double dy = b ? b->y : tol.y * zscale, dS = b ? b->S : tol.S * Smax;
      const double nis_bound =
          2.0 * std::sqrt(s.nis) * dy / std::sqrt(lmin) + s.nis * dS / lmin + tol.nis_abs + 1e-300;
      if (s.nis < tol.nis_max) {
        rep.nis_over_bound.add(std::fabs(microkf::to_double(r.nis) - s.nis) / nis_bound, s.k);
      }
      if (options.compute_log_likelihood && s.log_likelihood_plain) {
        // |d ln N| <= 1/2 (|d ln det S| + |dNIS|), |d ln det S| <= m |dS| / lambda_min. The
        // file holds FilterPy's value (equal to the plain formula to ~1e-13 for these S); the
        // scaling z' = D z shifts ln N by -ln det D.
        const double ll_bound = 0.5 * (M * dS / lmin + nis_bound);
        const double ll = microkf::to_double(r.log_likelihood) + std::log(D.determinant());
        rep.log_likelihood_over_bound.add(std::fabs(ll - s.log_likelihood) / ll_bound, s.k);
      }
    }
    rep.x_post.add(dev(microkf_test::to_double(filter.x()), ref.x_post, max_abs(ref.x_post), b ? b->x_post : 0), s.k);
    rep.P_post.add(dev(microkf_test::to_double(filter.P()), ref.P_post, max_abs(ref.P_post), b ? b->P_post : 0), s.k);
  }
  return rep;
}

/// A KF reference file replayed through a linear filter taking (F[, B, u], Q) and (H, R, z, K)
/// per call (the KalmanFilter, the SquareRootKalmanFilter), already constructed from the file's
/// x0 and P0 in scaled units, with the state scaled by a (z' = a z, B' = a B, Q' = a^2 Q,
/// R' = a^2 R; F and H and hence K and the NIS are unchanged: a uniform change of units).
template <class Filter>
ReplayReport replay_linear(Filter& filter, const OracleCase& c, const microkf::FilterOptions& options,
                           double a, const ReplayTolerance& tol) {
  using T = typename Filter::Scalar;
  constexpr int N = Filter::states, M = Filter::measurements, Nu = Filter::inputs;
  const auto F = to_scalar<T, N, N>(*c.F);
  const auto H = to_scalar<T, M, N>(*c.H);
  const auto Q = to_scalar<T, N, N>(c.Q, a * a);
  typename Filter::InputMatrix B;
  if constexpr (Nu > 0) B = to_scalar<T, N, Nu>(*c.B, a);
  const Eigen::MatrixXd D = a * Eigen::MatrixXd::Identity(M, M);
  return replay(
      filter, c, options, a, D, tol,
      [&](Filter& f, const OracleStep& s) {
        if constexpr (Nu > 0) {
          return f.predict(F, B, to_scalar<T, Nu, 1>(*s.u), Q);
        } else {
          (void)s;
          return f.predict(F, Q);
        }
      },
      [&](Filter& f, const OracleStep& s, const Eigen::MatrixXd& z,
          typename Filter::template Gain<M>& K) {
        const Eigen::MatrixXd& Rd = s.R_override ? *s.R_override : c.R;
        return f.update(H, to_scalar<T, M, M>(Rd, a * a), to_scalar<T, M, 1>(z), K);
      });
}

/// A KF reference file through the KalmanFilter, state scaled by a (replay_linear).
template <class T, int N, int M, int Nu>
ReplayReport replay_kf(const OracleCase& c, const microkf::FilterOptions& options, double a,
                       const ReplayTolerance& tol) {
  microkf::KalmanFilter<T, N, M, Nu> kf(to_scalar<T, N, 1>(c.x0, a), to_scalar<T, N, N>(c.P0, a * a),
                                         options);
  return replay_linear(kf, c, options, a, tol);
}

/// The README's rule on x_prior, P_prior, x_post, P_post, y, S, K (relative tolerances, or
/// ratio <= 1 with per-step bounds), the NIS and log-likelihood within their bounds.
inline void require_within(const ReplayReport& r, const OracleCase& c, const ReplayTolerance& t,
                           bool check_ll) {
  INFO("case " << c.name << ", worst at steps x_prior " << r.x_prior.step << ", P_prior "
               << r.P_prior.step << ", x_post " << r.x_post.step << ", P_post " << r.P_post.step
               << ", y " << r.y.step << ", S " << r.S.step << ", K " << r.K.step << ", NIS "
               << r.nis_over_bound.step);
  CHECK(r.not_ok == 0);
  CHECK(r.x_prior.value <= (r.per_step ? 1.0 : t.x_prior));
  CHECK(r.P_prior.value <= (r.per_step ? 1.0 : t.P_prior));
  CHECK(r.x_post.value <= (r.per_step ? 1.0 : t.x_post));
  CHECK(r.P_post.value <= (r.per_step ? 1.0 : t.P_post));
  CHECK(r.y.value <= (r.per_step ? 1.0 : t.y));
  CHECK(r.S.value <= (r.per_step ? 1.0 : t.S));
  CHECK(r.K.value <= (r.per_step ? 1.0 : t.K));
  CHECK(r.nis_over_bound.value <= 1.0);
  if (check_ll) CHECK(r.log_likelihood_over_bound.value <= 1.0);
  // Printed so a run documents the agreement actually achieved.
  WARN(c.name << (r.per_step ? ": worst deviation / derived bound: x_prior " : ": max rel dev x_prior ")
              << r.x_prior.value << " P_prior " << r.P_prior.value << " x_post " << r.x_post.value
              << " P_post " << r.P_post.value << " y " << r.y.value << " S " << r.S.value << " K "
              << r.K.value << " NIS/bound " << r.nis_over_bound.value << " ll/bound "
              << r.log_likelihood_over_bound.value);
}

} // namespace microkf_test
