// LinearModel<N, M, Nu>: a linear state-space model in physical units, for the scaled filters.
//
//   x_k = F x_{k-1} + B u_k + w,  w ~ N(0, Q);      z_k = H x_k + v,  v ~ N(0, R)
//
// The matrices are double: they are read once, when a scaled filter is built (or set_model()
// is called), and turned into the units the filter chooses. Nothing here runs per step.
#pragma once

#include <Eigen/Core>

namespace microkf {

template <int N, int M, int Nu = 0>
struct LinearModel {
  static constexpr int states = N;
  static constexpr int measurements = M;
  static constexpr int inputs = Nu;

  Eigen::Matrix<double, N, N> F = Eigen::Matrix<double, N, N>::Identity();
  Eigen::Matrix<double, N, Nu> B = Eigen::Matrix<double, N, Nu>::Zero();
  Eigen::Matrix<double, N, N> Q = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, M, N> H = Eigen::Matrix<double, M, N>::Zero();
  Eigen::Matrix<double, M, M> R = Eigen::Matrix<double, M, M>::Identity();
};

} // namespace microkf
