// The measurement update shared by the KalmanFilter and the ExtendedKalmanFilter.
//
// Given the prior (x, P), a (linearised) measurement matrix H, the noise R and the innovation
// y = z - h(x), it computes the posterior into separate outputs, so the filters commit it only
// when every check passed (a failed step leaves x and P bit-identical).
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/covariance_checks.hpp"
#include "microkf/detail/covariance_kernels.hpp"
#include "microkf/detail/ldlt.hpp"
#include "microkf/detail/log_likelihood.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

#include <type_traits>

namespace microkf {
namespace detail {

template <class T, int N, int Mz>
bool is_diagonal(const Eigen::Matrix<T, Mz, Mz>& R) noexcept {
  for (Eigen::Index j = 0; j < Mz; ++j) {
    for (Eigen::Index i = j + 1; i < Mz; ++i) {
      if (!(R.coeff(i, j) == T(0)) || !(R.coeff(j, i) == T(0))) return false;
    }
  }
  return true;
}

/// Everything the update computes, for the caller to commit.
template <class T, int N, int Mz>
struct LinearUpdateOutput {
  Eigen::Matrix<T, N, 1> x;
  Eigen::Matrix<T, N, N> P;
};

/// Batch update (Simon eqs. 5.19): S = H (P H^T) + R as FilterPy associates it, S = L D L^T,
/// K = (P H^T) S^-1 by substitution (no inverse), x+ = x + K y, P+ by update_covariance.
/// `gain`, if not null, receives K.
template <class T, int N, int Mz>
UpdateResult<T, Mz> batch_update(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, N, N>& P,
                                 const Eigen::Matrix<T, Mz, N>& H,
                                 const Eigen::Matrix<T, Mz, Mz>& R,
                                 const Eigen::Matrix<T, Mz, 1>& y, const FilterOptions& options,
                                 const T& gate, LinearUpdateOutput<T, N, Mz>& out,
                                 Eigen::Matrix<T, N, Mz>* gain) noexcept {
  UpdateResult<T, Mz> r;
  r.innovation = y;
  r.log_likelihood = log_likelihood_not_computed<T>();
  const Eigen::Matrix<T, N, Mz> U = kernel_product(P, H.transpose());
  if (options.symmetrize && vectorised_products_v<T>) {
    // IEEE types: the full product (FilterPy's association, H (P H^T) + R), whose lower
    // triangle is the result; r.S gets it mirrored.
    Eigen::Matrix<T, Mz, Mz> S;
    S.noalias() = kernel_product(H, U);
    S += R;
    store_lower_mirrored(r.S, S);
  } else if (options.symmetrize) {
    for (Eigen::Index j = 0; j < Mz; ++j) {
      for (Eigen::Index i = j; i < Mz; ++i) {
        T s = R.coeff(i, j);
        for (Eigen::Index k = 0; k < N; ++k) s = s + H.coeff(i, k) * U.coeff(k, j);
        r.S.coeffRef(i, j) = s;
      }
    }
    mirror_lower(r.S);
  } else {
    r.S.noalias() = H * U;
    r.S += R;
  }
  Ldlt<T, Mz> f;
  if (f.compute(r.S) != Status::ok) {
    // A NaN or infinity in S (from H or R) also fails a pivot; tell it apart only here, off
    // the hot path.
    r.status = all_finite(r.S) ? Status::not_positive_definite : Status::invalid_input;
    return r;
  }
  r.nis = without_overflow_flag<T>([&] { return f.quadratic_form(y); });
  if (options.compute_log_likelihood) r.log_likelihood = gaussian_log_likelihood<T, Mz>(f.d, r.nis);
  if (gate_rejects(r.nis, gate, gate_enabled(options.gate_threshold))) {
    r.status = Status::rejected_by_gate;
    return r;
  }
  Eigen::Matrix<T, N, Mz> K = U;
  f.solve_right_in_place(K);  // K S = P H^T, i.e. K = P H^T S^-1
  out.x = x;
  out.x.noalias() += kernel_product(K, y);
  update_covariance<T, N, Mz>(P, H, R, U, r.S, K, options, out.P);
  if (gain != nullptr) *gain = K;
  r.status = Status::ok;
  return r;
}

/// Sequential update for a diagonal R (Simon sec. 6.1; PX4's scalar fusion): rows are fused
/// one by one, each with one division and no factorisation. Row i uses the state and
/// covariance after rows < i; its innovation is y_i - h_i (x^(i-1) - x_prior), which for a
/// linear h equals z_i - h_i x^(i-1) and for the EKF keeps the linearisation at the prior,
/// as the batch update does. The reported S, NIS and log-likelihood are the batch ones: the
/// row variances s_i are the pivots D_i of S = L D L^T, and with c_ji = h_j P^(i-1) h_i^T
/// (L D)_ji = c_ji, so S_jk = c_jk + sum_{i<k} c_ji c_ki / s_i and NIS = sum y'_i^2 / s_i.
/// `gain` (if not null) receives K for Mz == 1 only (the batch K is never formed otherwise).
template <class T, int N, int Mz>
UpdateResult<T, Mz> sequential_update(const Eigen::Matrix<T, N, 1>& x,
                                      const Eigen::Matrix<T, N, N>& P,
                                      const Eigen::Matrix<T, Mz, N>& H,
                                      const Eigen::Matrix<T, Mz, Mz>& R,
                                      const Eigen::Matrix<T, Mz, 1>& y,
                                      const FilterOptions& options, const T& gate,
                                      LinearUpdateOutput<T, N, Mz>& out,
                                      Eigen::Matrix<T, N, Mz>* gain) noexcept {
  UpdateResult<T, Mz> r;
  r.innovation = y;
  r.log_likelihood = log_likelihood_not_computed<T>();
  const bool joseph = options.covariance_form == CovarianceForm::joseph;
  out.P = P;
  Eigen::Matrix<T, N, 1> dx = Eigen::Matrix<T, N, 1>::Zero();
  Eigen::Matrix<T, Mz, 1> pivots;
  PivotDivider<T> pivot_div[Mz];  // one reciprocal per row on floating types, reused for S
  Eigen::Matrix<T, Mz, Mz> C;  // lower: C_ji = h_j P^(i-1) h_i^T (C_ii = s_i includes R_ii)
  T nis = T(0);
  Status status = Status::ok;  // float and double: the first row that failed
  for (Eigen::Index row = 0; row < Mz; ++row) {
    Eigen::Matrix<T, N, 1> u;
    T s = R.coeff(row, row);
    if constexpr (vectorised_products_v<T>) {
      u.noalias() = kernel_product(out.P, H.row(row).transpose());
      s += H.row(row).dot(u);
    } else {
      for (Eigen::Index i = 0; i < N; ++i) {
        T acc = T(0);
        for (Eigen::Index k = 0; k < N; ++k) acc = acc + out.P.coeff(i, k) * H.coeff(row, k);
        u.coeffRef(i) = acc;
      }
      for (Eigen::Index k = 0; k < N; ++k) s = s + H.coeff(row, k) * u.coeff(k);
    }
    const Status row_status = !is_finite(s)            ? Status::invalid_input
                              : !is_positive_pivot(s) ? Status::not_positive_definite
                                                      : Status::ok;
    if constexpr (std::is_floating_point_v<T>) {
      // Keep the first failing row's verdict and go on (as Ldlt::compute does, to keep the
      // row loop free of early exits, which lets the compiler unroll it); IEEE arithmetic on a
      // bad pivot is defined, and nothing computed here is committed.
      status = status == Status::ok ? row_status : status;
    } else if (row_status != Status::ok) {
      r.status = row_status;
      r.S.setZero();
      return r;
    }
    pivots.coeffRef(row) = s;
    C.coeffRef(row, row) = s;
    T yr = y.coeff(row);
    if constexpr (vectorised_products_v<T>) {
      for (Eigen::Index j = row + 1; j < Mz; ++j) C.coeffRef(j, row) = H.row(j).dot(u);
      if (row > 0) yr -= H.row(row).dot(dx);
    } else {
      for (Eigen::Index j = row + 1; j < Mz; ++j) {
        T c = T(0);
        for (Eigen::Index k = 0; k < N; ++k) c = c + H.coeff(j, k) * u.coeff(k);
        C.coeffRef(j, row) = c;
      }
      for (Eigen::Index k = 0; k < N; ++k) yr = yr - H.coeff(row, k) * dx.coeff(k);
    }
    pivot_div[row] = PivotDivider<T>(s);
    const PivotDivider<T>& div = pivot_div[row];
    Eigen::Matrix<T, N, 1> k;
    for (Eigen::Index i = 0; i < N; ++i) k.coeffRef(i) = div(u.coeff(i));
    nis = without_overflow_flag<T>([&] { return nis + nis_term(yr, s, div); });
    for (Eigen::Index i = 0; i < N; ++i) dx.coeffRef(i) = dx.coeff(i) + k.coeff(i) * yr;
    update_covariance_row<T, N>(u, s, k, joseph, row + 1 < Mz, out.P);
    if constexpr (Mz == 1) {
      if (gain != nullptr && status == Status::ok) gain->col(0) = k;
    }
  }
  if (status != Status::ok) {
    r.status = status;
    r.S.setZero();
    return r;
  }
  if constexpr (Mz != 1) {
    if (gain != nullptr) gain->setZero();
  }
  // S = L D L^T from the row quantities (exact; see above).
  for (Eigen::Index kk = 0; kk < Mz; ++kk) {
    for (Eigen::Index j = kk; j < Mz; ++j) {
      T s = C.coeff(j, kk);
      for (Eigen::Index i = 0; i < kk; ++i) s = s + C.coeff(j, i) * pivot_div[i](C.coeff(kk, i));
      r.S.coeffRef(j, kk) = s;
    }
  }
  mirror_lower(r.S);
  r.nis = nis;
  if (options.compute_log_likelihood) r.log_likelihood = gaussian_log_likelihood<T, Mz>(pivots, nis);
  if (gate_rejects(r.nis, gate, gate_enabled(options.gate_threshold))) {
    r.status = Status::rejected_by_gate;
    return r;
  }
  out.x = x + dx;
  r.status = Status::ok;
  return r;
}

/// Chooses the update path and applies the checks every filter shares (saturation, then
/// posterior_status: a finite x and P, no negative variance). On Status::ok the posterior is
/// in `out`; the caller commits it (with symmetrisation on, out.P's lower
/// triangle: store_lower_mirrored).
template <class T, int N, int Mz>
UpdateResult<T, Mz> linear_update(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, N, N>& P,
                                  const Eigen::Matrix<T, Mz, N>& H,
                                  const Eigen::Matrix<T, Mz, Mz>& R,
                                  const Eigen::Matrix<T, Mz, 1>& y, const FilterOptions& options,
                                  const T& gate, LinearUpdateOutput<T, N, Mz>& out,
                                  Eigen::Matrix<T, N, Mz>* gain) noexcept {
  StepOverflowScope<T> scope;
  const bool sequential =
      options.symmetrize && (Mz == 1 || (options.sequential_update && is_diagonal<T, N, Mz>(R)));
  UpdateResult<T, Mz> r = sequential
                              ? sequential_update<T, N, Mz>(x, P, H, R, y, options, gate, out, gain)
                              : batch_update<T, N, Mz>(x, P, H, R, y, options, gate, out, gain);
  if (r.status == Status::ok) {
    r.status = scope.saturated() ? Status::saturated
                                 : posterior_status<T, N>(out.x, out.P, options.symmetrize);
  } else if (r.status == Status::rejected_by_gate && scope.saturated()) {
    r.status = Status::saturated;  // S itself did not fit: the gate decision is meaningless
  }
  return r;
}

} // namespace detail
} // namespace microkf
