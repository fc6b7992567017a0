// The unscented transform's kernels: drawing sigma points, and the weighted mean, covariance and
// cross-covariance of transformed points (Julier & Uhlmann 1997; van der Merwe 2004, eqs.
// 3.88-3.94 / Algorithm 6).
//
// Points are stored one per column (N x (2N + 1)), so column i is sigma point i.
//
// Every sum runs sequentially over the sigma points in sigma order, with the products grouped
// the way FilterPy (numpy on reference BLAS) groups them:
//   mean        x_j    = sum_i Wm_i chi_ji                         (np.dot(Wm, sigmas): dgemv)
//   covariance  P_jk   = sum_i Y_ji (Wc_i Y_ki) + Q_jk,  Y = chi - x (y.T @ (diag(Wc) @ y))
//   cross       Pxz_jk = sum_i Wc_i (dX_ji dZ_ki)                  (Pxz += Wc[i] * outer(dx, dz))
// With no fused multiply-add (compile with -ffp-contract=off where the target has FMA) this
// reproduces FilterPy bit for bit on double. The order is also the natural one for any scalar,
// and the only one on fixed point and Counted<T>. On float and double the UKF's default
// (symmetrised) path asks instead for Eigen's coefficient-based products, which vectorise
// (their sums may be grouped differently: the last bits move, not the meaning).
#pragma once

#include <Eigen/Core>

#include <type_traits>

namespace microkf {
namespace detail {

/// chi_0 = x, chi_{1+k} = x + U(k, :), chi_{1+N+k} = x - U(k, :), where U is the upper
/// Cholesky factor of (n + lambda) P (U's rows are the columns of the lower factor); only its
/// upper triangle is read.
/// FilterPy forms chi_{1+k} as x - (-U[k]), which is the same IEEE operation.
template <class T, int N>
void draw_sigma_points(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, N, N>& u,
                       Eigen::Matrix<T, N, 2 * N + 1>& sigmas) noexcept {
  // Only U's upper triangle is read (below it the offset is zero and the point equals x), so
  // `u` may hold anything below its diagonal, e.g. the rest of an in-place factorisation.
  for (int j = 0; j < N; ++j) sigmas(j, 0) = x(j);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j < k; ++j) {
      sigmas(j, 1 + k) = x(j);
      sigmas(j, 1 + N + k) = x(j);
    }
    for (int j = k; j < N; ++j) {
      sigmas(j, 1 + k) = x(j) + u(k, j);
      sigmas(j, 1 + N + k) = x(j) - u(k, j);
    }
  }
}

/// mean_j = sum_i w_i points(j, i), summed in sigma order. The loop runs over whole columns so
/// the compiler (or Eigen's packets) can process the rows side by side; every element still
/// sees its own sequential sum, so the result is bit-identical to the scalar loop.
/// `filterpy_order` false (float and double only; the UKF's default, symmetrised path): Eigen's
/// coefficient-based product instead, whose sums may be grouped differently (last bits).
template <class T, int R, int C>
void weighted_mean(const Eigen::Matrix<T, R, C>& points, const Eigen::Matrix<T, C, 1>& w,
                   Eigen::Matrix<T, R, 1>& mean, bool filterpy_order = true) noexcept {
  if constexpr (std::is_floating_point_v<T>) {
    if (!filterpy_order) {
      mean.noalias() = points.lazyProduct(w);
      return;
    }
  }
  // A local accumulator: the output may alias nothing the compiler can see, so it vectorises.
  Eigen::Matrix<T, R, 1> acc;
  for (int j = 0; j < R; ++j) acc(j) = w(0) * points(j, 0);
  for (int i = 1; i < C; ++i)
    for (int j = 0; j < R; ++j) acc(j) = acc(j) + w(i) * points(j, i);
  mean = acc;
}

/// residuals(j, i) = points(j, i) - mean(j) (plain subtraction: no angle wrapping).
template <class T, int R, int C>
void residuals(const Eigen::Matrix<T, R, C>& points, const Eigen::Matrix<T, R, 1>& mean,
               Eigen::Matrix<T, R, C>& res) noexcept {
  for (int i = 0; i < C; ++i)
    for (int j = 0; j < R; ++j) res(j, i) = points(j, i) - mean(j);
}

/// cov = sum_i Y(:, i) Wc_i Y(:, i)^T + noise with Y the residuals, as P_jk = sum_i Y_ji (Wc_i
/// Y_ki) + noise_jk, each element summed in sigma order (column-wise loops, as above). With
/// `symmetric`, the lower triangle (and noise's lower triangle) is mirrored into the upper:
/// an exactly symmetric result; on float and double the sums are then Eigen's
/// coefficient-based product Y (Wc Y)^T (GCC's own vectorisation of the loops below shuffled
/// every 2-row column through the stack, and the reloads straddled the stores: the 2-state
/// float UKF spent a quarter of its step here, measured with perf on bench_ukf's tilt case).
template <class T, int R, int C>
void weighted_covariance(const Eigen::Matrix<T, R, C>& y, const Eigen::Matrix<T, C, 1>& wc,
                         const Eigen::Matrix<T, R, R>& noise, bool symmetric,
                         Eigen::Matrix<T, R, R>& cov) noexcept {
  Eigen::Matrix<T, R, C> wy;  // Wc_i Y_ki
  for (int i = 0; i < C; ++i)
    for (int k = 0; k < R; ++k) wy(k, i) = wc(i) * y(k, i);
  Eigen::Matrix<T, R, R> acc;
  bool formed = false;
  if constexpr (std::is_floating_point_v<T>) {
    if (symmetric) {
      acc.noalias() = y.lazyProduct(wy.transpose());
      formed = true;
    }
  }
  if (!formed) {
    for (int k = 0; k < R; ++k)
      for (int j = 0; j < R; ++j) acc(j, k) = y(j, 0) * wy(k, 0);
    for (int i = 1; i < C; ++i)
      for (int k = 0; k < R; ++k)
        for (int j = 0; j < R; ++j) acc(j, k) = acc(j, k) + y(j, i) * wy(k, i);
  }
  // Symmetric: each upper entry is its lower twin's sum, formed from acc and noise rather than
  // copied inside cov after the fact; a copy within cov would make the caller's full-width
  // reads of cov wait for those narrow stores (a store-to-load forwarding stall).
  for (int k = 0; k < R; ++k)
    for (int j = 0; j < R; ++j) {
      const bool mirrored = symmetric && j < k;
      cov(j, k) = mirrored ? acc(k, j) + noise(k, j) : acc(j, k) + noise(j, k);
    }
}

/// Pxz_jk = sum_i Wc_i (dx_ji dz_ki). `filterpy_order` false (float and double only): (dx Wc)
/// dz^T as Eigen's coefficient-based product, as weighted_mean.
template <class T, int N, int R, int C>
void weighted_cross_covariance(const Eigen::Matrix<T, N, C>& dx, const Eigen::Matrix<T, R, C>& dz,
                               const Eigen::Matrix<T, C, 1>& wc, Eigen::Matrix<T, N, R>& pxz,
                               bool filterpy_order = true) noexcept {
  if constexpr (std::is_floating_point_v<T>) {
    if (!filterpy_order) {
      pxz.noalias() = (dx * wc.asDiagonal()).lazyProduct(dz.transpose());
      return;
    }
  }
  Eigen::Matrix<T, N, R> acc;
  for (int k = 0; k < R; ++k)
    for (int j = 0; j < N; ++j) acc(j, k) = wc(0) * (dx(j, 0) * dz(k, 0));
  for (int i = 1; i < C; ++i)
    for (int k = 0; k < R; ++k)
      for (int j = 0; j < N; ++j) acc(j, k) = acc(j, k) + wc(i) * (dx(j, i) * dz(k, i));
  pxz = acc;
}

} // namespace detail
} // namespace microkf
