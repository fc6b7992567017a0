// Measurement update of a square-root covariance, one scalar row at a time.
//
// One row z = h x + v, v ~ N(0, rho^2), with P = S S^T (S lower triangular, n x n). The array
// algorithm (Kailath, Sayed & Hassibi, "Linear Estimation", sec. 12.3; Grewal & Andrews,
// "Kalman Filtering", 4th ed., sec. 6.5.2, the "triangularization" form of the Potter/Carlson
// update) rotates the (n + 1) x (n + 1) pre-array to a lower-triangular post-array:
//   [ rho  h S ]  G  =  [ sigma  0  ]        sigma^2 = h P h^T + rho^2   (innovation variance)
//   [  0    S  ]        [   g    S+ ]        g = P h^T / sigma,  K = g / sigma
//                                            S+ S+^T = P - g g^T = (I - K h) P
// (multiply each array by its transpose: G is orthogonal). Column 0 is rotated with columns
// n, n-1, ..., 1 in that order, which keeps S+ lower triangular: when column j of S is rotated,
// column 0 is non-zero only in rows > j, where column j is too. n rotations, applied to
// n (n + 1) / 2 (row, column) pairs in all.
//
// Every quantity stays in the standard deviations' range: sigma, g and S+ are square roots of
// covariances, K = g / sigma and the normalised innovation e / sigma are ratios of two of them.
// Neither h P h^T nor P h^T is formed (the KF's S and P H^T, the square of the state's range on
// fixed point); the reported innovation covariance H P H^T + R is computed for the caller only
// and cannot fail the step.
//
// Several rows: sequential (Simon, "Optimal State Estimation", sec. 6.1), which is exact for a
// diagonal R. A full R = L_R L_R^T (L_R lower triangular, from its Cholesky factor) is first
// decorrelated by the unit lower-triangular U = L_R diag(L_R)^-1 (Bierman 1977, ch. V.1,
// "decorrelating the measurements"): z' = U^-1 z, H' = U^-1 H, R' = diag(L_R)^2, whose
// standard deviations are the diagonal of L_R. A unit-triangular U keeps the transformed
// measurement in the original units (the decorrelation by L_R itself would normalise it to
// variance 1, which Q1.31 cannot hold). det U = 1, so ln det S = sum ln sigma_i^2 and
// NIS = sum (e_i / sigma_i)^2 are the batch values.
#pragma once

#include "microkf/detail/chi_square_gate.hpp"
#include "microkf/detail/givens_rotation.hpp"
#include "microkf/detail/log_likelihood.hpp"
#include "microkf/detail/scalar_ops.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/status.hpp"
#include "microkf/update_result.hpp"

#include <Eigen/Core>

namespace microkf {
namespace detail {

/// The array update of one row: S (lower) becomes S+, and sigma, g as in the file comment.
/// hS = h S (1 x n) is consumed.
template <class T, int N>
void square_root_row_update(Eigen::Matrix<T, N, N>& S, Eigen::Matrix<T, 1, N>& hS, const T& rho,
                            T& sigma, Eigen::Matrix<T, N, 1>& g) noexcept {
  T top = rho;
  g.setZero();
  for (Eigen::Index j = N - 1; j >= 0; --j) {
    const GivensRotation<T> rot = GivensRotation<T>::make(top, hS.coeff(j));
    if (rot.identity) continue;
    top = rot.r;
    for (Eigen::Index k = j; k < N; ++k) rot.apply(g.coeffRef(k), S.coeffRef(k, j));
  }
  sigma = top;
  make_diagonal_non_negative<T, N>(S);
}

/// h S for S lower triangular: (h S)_j = sum_{k >= j} h_k S_kj.
template <class T, int N, class Row>
Eigen::Matrix<T, 1, N> row_times_lower(const Row& h, const Eigen::Matrix<T, N, N>& S) noexcept {
  Eigen::Matrix<T, 1, N> out;
  for (Eigen::Index j = 0; j < N; ++j) {
    T acc = h.coeff(j) * S.coeff(j, j);
    for (Eigen::Index k = j + 1; k < N; ++k) acc = acc + h.coeff(k) * S.coeff(k, j);
    out.coeffRef(j) = acc;
  }
  return out;
}

template <class T, int N>
struct SquareRootUpdateOutput {
  Eigen::Matrix<T, N, 1> x;
  Eigen::Matrix<T, N, N> S;
};

/// The update of the prior (x, S) with z = H x + v, v ~ N(0, R), R = Rs Rs^T (Rs lower
/// triangular; `diagonal`: Rs is diagonal, and no decorrelation is needed), given the
/// innovation y = z - H x. R_lower: R itself (lower triangle read), for the reported
/// S = H P H^T + R only. On Status::ok the posterior is in `out`. `gain` (if not null)
/// receives K for Mz == 1; for Mz > 1 the batch gain is not formed and it is set to zero.
template <class T, int N, int Mz>
UpdateResult<T, Mz> square_root_update(const Eigen::Matrix<T, N, 1>& x,
                                       const Eigen::Matrix<T, N, N>& S,
                                       const Eigen::Matrix<T, Mz, N>& H,
                                       const Eigen::Matrix<T, Mz, Mz>& Rs,
                                       const Eigen::Matrix<T, Mz, Mz>& R_lower, bool diagonal,
                                       const Eigen::Matrix<T, Mz, 1>& y,
                                       const FilterOptions& options, const T& gate,
                                       SquareRootUpdateOutput<T, N>& out,
                                       Eigen::Matrix<T, N, Mz>* gain) noexcept {
  StepOverflowScope<T> scope;
  UpdateResult<T, Mz> r;
  r.innovation = y;
  r.log_likelihood = log_likelihood_not_computed<T>();
  // H S (row 0 is also the first row's h S), and the reported S = (H S)(H S)^T + R.
  Eigen::Matrix<T, Mz, N> HS;
  for (Eigen::Index i = 0; i < Mz; ++i) HS.row(i) = row_times_lower<T, N>(H.row(i), S);
  without_overflow_flag<T>([&] {
    for (Eigen::Index j = 0; j < Mz; ++j) {
      for (Eigen::Index i = j; i < Mz; ++i) {
        T s = R_lower.coeff(i, j);
        for (Eigen::Index k = 0; k < N; ++k) s = s + HS.coeff(i, k) * HS.coeff(j, k);
        r.S.coeffRef(i, j) = s;
      }
    }
    mirror_lower(r.S);
    return T(0);
  });
  // Decorrelation (Mz > 1 with a full R): y' = U^-1 y, H' = U^-1 H, U_ik = Rs_ik / Rs_kk.
  Eigen::Matrix<T, Mz, 1> yd = y;
  Eigen::Matrix<T, Mz, N> Hd = H;
  if constexpr (Mz > 1) {
    if (!diagonal) {
      for (Eigen::Index k = 0; k + 1 < Mz; ++k) {
        const PivotDivider<T> div(Rs.coeff(k, k));
        for (Eigen::Index i = k + 1; i < Mz; ++i) {
          const T u = div(Rs.coeff(i, k));
          yd.coeffRef(i) = yd.coeff(i) - u * yd.coeff(k);
          for (Eigen::Index c = 0; c < N; ++c) Hd.coeffRef(i, c) = Hd.coeff(i, c) - u * Hd.coeff(k, c);
        }
      }
    }
  } else {
    (void)diagonal;
  }
  out.S = S;
  Eigen::Matrix<T, N, 1> dx = Eigen::Matrix<T, N, 1>::Zero();
  Eigen::Matrix<T, Mz, 1> sigmas;
  Eigen::Matrix<T, N, 1> first_gain;  // K for Mz == 1
  T nis = T(0);
  for (Eigen::Index row = 0; row < Mz; ++row) {
    Eigen::Matrix<T, 1, N> hS;
    T e = yd.coeff(row);
    if (row == 0) {
      hS = HS.row(0);
    } else {
      hS = row_times_lower<T, N>(Hd.row(row), out.S);
      for (Eigen::Index k = 0; k < N; ++k) e = e - Hd.coeff(row, k) * dx.coeff(k);
    }
    T sigma;
    Eigen::Matrix<T, N, 1> g;
    square_root_row_update<T, N>(out.S, hS, Rs.coeff(row, row), sigma, g);
    if (!is_finite(sigma) || !is_positive_pivot(sigma)) {
      r.status = is_finite(sigma) ? Status::not_positive_definite : Status::invalid_input;
      if (r.status == Status::not_positive_definite && scope.saturated()) r.status = Status::saturated;
      return r;
    }
    sigmas.coeffRef(row) = sigma;
    const PivotDivider<T> div(sigma);
    for (Eigen::Index i = 0; i < N; ++i) {
      const T k = div(g.coeff(i));
      dx.coeffRef(i) = dx.coeff(i) + k * e;
      if constexpr (Mz == 1) first_gain.coeffRef(i) = k;
    }
    nis = without_overflow_flag<T>([&] {
      const T t = div(e);
      return nis + t * t;
    });
  }
  r.nis = nis;
  if constexpr (!is_fixed_point_v<T>) {
    if (options.compute_log_likelihood) {
      Eigen::Matrix<T, Mz, 1> variances;
      for (Eigen::Index i = 0; i < Mz; ++i) variances.coeffRef(i) = sigmas.coeff(i) * sigmas.coeff(i);
      r.log_likelihood = gaussian_log_likelihood<T, Mz>(variances, nis);
    }
  }
  if (gate_rejects(r.nis, gate, gate_enabled(options.gate_threshold))) {
    // A saturated step's NIS is meaningless: report the saturation instead.
    r.status = scope.saturated() ? Status::saturated : Status::rejected_by_gate;
    return r;
  }
  for (Eigen::Index i = 0; i < N; ++i) out.x.coeffRef(i) = x.coeff(i) + dx.coeff(i);
  if (scope.saturated()) {
    r.status = Status::saturated;
  } else if (!all_finite(out.x, out.S)) {
    r.status = Status::invalid_input;
  } else {
    r.status = Status::ok;
    if (gain != nullptr) {
      if constexpr (Mz == 1) {
        gain->col(0) = first_gain;
      } else {
        gain->setZero();
      }
    }
  }
  return r;
}

} // namespace detail
} // namespace microkf
