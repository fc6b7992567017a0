// Covariance propagation and covariance-update kernels shared by the KF and EKF.
//
// Each kernel has two evaluations, chosen by FilterOptions::symmetrize:
// - symmetric: the result is the lower triangle of `out`; its upper triangle is left unmirrored
//   (IEEE types compute the full product, the triangle loops leave it unwritten) and the filter
//   stores the result with store_lower_mirrored (scalar_ops.hpp, which says why). P stays
//   exactly symmetric (so P H^T == (H P)^T holds bit for bit, which the update kernels rely
//   on) and the second product of F P F^T costs n^2 (n+1)/2 instead of n^3 multiplies.
// - full: the textbook products in FilterPy's association, for reproducing it to round-off.
#pragma once

#include "microkf/detail/scalar_ops.hpp"
#include "microkf/filter_options.hpp"
#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

namespace microkf {
namespace detail {

/// out = F P F^T + Q (Simon eq. 5.19, time update). out must not alias P.
template <class T, int N>
void propagate_covariance(const Eigen::Matrix<T, N, N>& F, const Eigen::Matrix<T, N, N>& P,
                          const Eigen::Matrix<T, N, N>& Q, bool symmetric,
                          Eigen::Matrix<T, N, N>& out) noexcept {
  const Eigen::Matrix<T, N, N> FP = kernel_product(F, P);
  if (symmetric && vectorised_products_v<T>) {
    out.noalias() = kernel_product(FP, F.transpose());
    out += Q;
  } else if (symmetric) {
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = j; i < N; ++i) {
        T s = Q.coeff(i, j);
        for (Eigen::Index k = 0; k < N; ++k) s = s + FP.coeff(i, k) * F.coeff(j, k);
        out.coeffRef(i, j) = s;
      }
    }
  } else {
    out.noalias() = FP * F.transpose();  // (F P) F^T, as numpy.dot(numpy.dot(F, P), F.T)
    out += Q;
  }
}

/// Posterior covariance after a batch update with gain K, given U = P H^T and S = H U + R.
///
/// Joseph form (I - K H) P (I - K H)^T + K R K^T. With P symmetric, H P = U^T and
/// H P H^T + R = S, so it expands exactly (for any K, not only the optimal one) to
///   P + W K^T - K U^T,  W = K S - U,
/// where W = (K - K_opt) S vanishes at the optimal gain: the gain error enters only as
/// (K - K_opt) S (K - K_opt)^T, which is the Joseph form's robustness (Bucy & Joseph;
/// Simon sec. 5.2). The symmetric evaluation needs n(n+1) m multiplies for the triangle
/// plus n m^2 for W, against about n^3 + 2 n^2 m for the textbook product.
/// Short form: P - K U^T (= (I - K H) P).
/// The full (unsymmetrised) evaluation is the textbook expression; on fixed point it avoids
/// forming I, which Q1.31 cannot represent, by writing (I - K H) P as P - K (H P).
template <class T, int N, int Mz>
void update_covariance(const Eigen::Matrix<T, N, N>& P, const Eigen::Matrix<T, Mz, N>& H,
                       const Eigen::Matrix<T, Mz, Mz>& R, const Eigen::Matrix<T, N, Mz>& U,
                       const Eigen::Matrix<T, Mz, Mz>& S, const Eigen::Matrix<T, N, Mz>& K,
                       const FilterOptions& options, Eigen::Matrix<T, N, N>& out) noexcept {
  const bool joseph = options.covariance_form == CovarianceForm::joseph;
  if (options.symmetrize && vectorised_products_v<T>) {
    out = P;
    if (joseph) {
      Eigen::Matrix<T, N, Mz> W = -U;
      W.noalias() += kernel_product(K, S);
      out.noalias() += kernel_product(W, K.transpose());
    }
    out.noalias() -= kernel_product(K, U.transpose());
    return;
  }
  if (options.symmetrize) {
    if (joseph) {
      Eigen::Matrix<T, N, Mz> W;
      for (Eigen::Index i = 0; i < N; ++i) {
        for (Eigen::Index c = 0; c < Mz; ++c) {
          T s = -U.coeff(i, c);
          for (Eigen::Index r = 0; r < Mz; ++r) s = s + K.coeff(i, r) * S.coeff(r, c);
          W.coeffRef(i, c) = s;
        }
      }
      for (Eigen::Index j = 0; j < N; ++j) {
        for (Eigen::Index i = j; i < N; ++i) {
          T s = P.coeff(i, j);
          for (Eigen::Index c = 0; c < Mz; ++c) {
            s = s + W.coeff(i, c) * K.coeff(j, c) - K.coeff(i, c) * U.coeff(j, c);
          }
          out.coeffRef(i, j) = s;
        }
      }
    } else {
      for (Eigen::Index j = 0; j < N; ++j) {
        for (Eigen::Index i = j; i < N; ++i) {
          T s = P.coeff(i, j);
          for (Eigen::Index c = 0; c < Mz; ++c) s = s - K.coeff(i, c) * U.coeff(j, c);
          out.coeffRef(i, j) = s;
        }
      }
    }
    return;
  }
  // Full evaluation, FilterPy's association: I_KH = I - K H; P = (I_KH P) I_KH^T + (K R) K^T.
  if constexpr (is_fixed_point_v<T>) {
    const Eigen::Matrix<T, Mz, N> HP = H * P;
    Eigen::Matrix<T, N, N> X = P;
    X.noalias() -= K * HP;  // (I - K H) P
    if (joseph) {
      const Eigen::Matrix<T, N, Mz> XHt = X * H.transpose();
      out = X;
      out.noalias() -= XHt * K.transpose();
      const Eigen::Matrix<T, N, Mz> KR = K * R;
      out.noalias() += KR * K.transpose();
    } else {
      out = X;
    }
  } else {
    Eigen::Matrix<T, N, N> I_KH = Eigen::Matrix<T, N, N>::Identity();
    I_KH.noalias() -= K * H;
    if (joseph) {
      const Eigen::Matrix<T, N, N> A = I_KH * P;
      out.noalias() = A * I_KH.transpose();
      const Eigen::Matrix<T, N, Mz> KR = K * R;
      out.noalias() += KR * K.transpose();
    } else {
      out.noalias() = I_KH * P;
    }
  }
}

/// In-place covariance update for one scalar measurement row (sequential processing).
/// u = P h^T, s = h u + r, k = u / s. Joseph: P + w k^T - k u^T with w = k s - u (the m = 1
/// case of update_covariance); short: P - k u^T. Symmetric evaluation only: the sequential
/// path is taken only with symmetrize on. `mirror`: mirror P's lower triangle for a next row
/// to read; after the last row the filter stores it with store_lower_mirrored instead.
template <class T, int N>
void update_covariance_row(const Eigen::Matrix<T, N, 1>& u, const T& s,
                           const Eigen::Matrix<T, N, 1>& k, bool joseph, bool mirror,
                           Eigen::Matrix<T, N, N>& P) noexcept {
  if constexpr (vectorised_products_v<T>) {
    if (joseph) {
      Eigen::Matrix<T, N, 1> w = -u;
      w += k * s;
      P.noalias() += w * k.transpose();
    }
    P.noalias() -= k * u.transpose();
    if (mirror) {
      // Not mirror_lower(P): the next row reads P in vector loads (scalar_ops.hpp,
      // store_lower_mirrored, says why).
      const Eigen::Matrix<T, N, N> full = P;
      store_lower_mirrored(P, full);
    }
    return;
  }
  if (joseph) {
    Eigen::Matrix<T, N, 1> w;
    for (Eigen::Index i = 0; i < N; ++i) w.coeffRef(i) = k.coeff(i) * s - u.coeff(i);
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = j; i < N; ++i) {
        P.coeffRef(i, j) = P.coeff(i, j) + w.coeff(i) * k.coeff(j) - k.coeff(i) * u.coeff(j);
      }
    }
  } else {
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = j; i < N; ++i) {
        P.coeffRef(i, j) = P.coeff(i, j) - k.coeff(i) * u.coeff(j);
      }
    }
  }
  if (mirror) mirror_lower(P);
}

} // namespace detail
} // namespace microkf
