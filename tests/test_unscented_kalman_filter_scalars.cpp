// UnscentedKalmanFilter on float, Q16.16 and Q1.31 against the double filter on the range case,
// with tolerances derived from each format's rounding.
//
// Chain of references: the double filter reproduces FilterPy bit for bit
// (test_unscented_kalman_filter.cpp); here each scalar type runs the same problem, scaled where
// the format needs it, next to a double run of that scaled problem, and every step's x and P
// must stay within a bound computed from the format's rounding unit and the magnitudes the step
// actually handles. For the two alpha = 0.1 configurations the double run is also checked
// against the FilterPy file itself.
//
// Configurations (positions ~100, ranges up to ~122 with the sigma spread):
//  - float:  the file as is (alpha = 0.1, beta = 2, kappa = -1).
//  - q16_16: the file with the bearing row scaled by 2^6 (z_b = 64 theta, R_bb * 2^12). Unscaled,
//    R_bb = 7.6e-5 rad^2 is 5 lsb and the bearing spread of the sigma points (~8e-4 rad) 50 lsb;
//    scaling a measurement row leaves x and P unchanged in exact arithmetic. Positions cannot be
//    scaled up: px^2 + py^2 must stay below 32768.
//  - q16_16 again with alpha = 1, beta = 0, kappa = 0 (weights in [0, 1]: see the last test).
//  - q1_31: alpha = 1, beta = 0, kappa = 0 (all weights in [0, 1); alpha = 0.1 has Wm_0 = -132,
//    which Q1.31 cannot hold), states scaled by 2^-8 (so ranges stay below 0.5 and the bearing
//    gain K ~ r pi / 2 s stays below 1), dt = 1/2 (1 is outside [-1, 1); velocities then carry
//    2^-7), the range row doubled (keeps the velocity gain below 1), bearing as 2 theta / pi
//    (Q1.31's atan2 returns theta / pi).
//
// Error bound per step (Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., sec.
// 3.3 running error analysis; u(v) = the rounding unit at magnitude v: |v| 2^-24 for float, and
// half an lsb for fixed point, where only multiplies and divides round):
//   mean     e_m   = sum over the products and partial sums of sum_i W_i v_i of u(|.|), evaluated
//                    on the reference's own points (Wm_0 = -132 makes the partial sums ~130 |x|);
//   cov      e_C   = max_jk sum_i |Wc_i| (|Y_ji| + |Y_ki|) dY + running bound of the sum
//                    + sum|Wc| e_m^2, dY = 2 u(max |points|) (the points' and residuals' rounding;
//                    a common error of the mean cancels to first order: sum_i Wc_i Y_i = 0 for
//                    symmetric points, leaving the e_m^2 term);
//   h        Z carries, besides the points' rounding, h's own error: 4 u(|Z|) (Q1.31 sin/cos/atan2
//                    are within 2 ulp, float libm within 1 ulp);
//   gain     dK    = (e_Pxz + |K| e_S) |S^-1|      (from K S = Pxz);
//   update   e_x+  = |K| e_mz + |dK| |y| + u(|x|),  e_P+ = 2 |dK| |S K^T| + |K|^2 e_S + u(|P|);
// all norms are max-abs row sums. Errors committed in earlier steps decay with the filter: the
// accumulated bound is E_k = e_k + rho E_{k-1}, rho = the largest per-step standard-deviation
// ratio sqrt(P_post_jj / P_prior_jj) of the run (~0.95: the error dynamics (I - K H) F contract
// like the covariance). These are worst-case bounds (every rounding at its maximum, in the same
// direction); the measured deviations are printed next to them.
#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>

#include <Eigen/LU>

#include "test_unscented_kalman_filter_models.hpp"

#include <microkf/scalar/eigen.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/fixed_trig.hpp>
#include <microkf/scalar/math.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <vector>

namespace {

using microkf::Status;
using Eigen::MatrixXd;

constexpr int N = 4;

/// How one configuration scales the range problem for a scalar type.
struct Scaling {
  double state = 1.0;        ///< positions multiplied by this
  double time = 1.0;         ///< dt multiplied by this (velocities by state / time)
  int bearing_doublings = 0; ///< bearing row multiplied by 2^doublings
  int range_doublings = 0;   ///< range row multiplied by 2^doublings (on top of `state`)
  bool pi_units = false;     ///< atan2 returns theta / pi (Q1.31)
  double alpha = 0.1, beta = 2.0, kappa = -1.0;
  double bearing_gain() const { return std::ldexp(1.0, bearing_doublings) / (pi_units ? M_PI : 1.0); }
};

/// h of the scaled problem for scalar T: [range, 2^d atan2] (atan2 in T's own angle unit).
template <class T>
struct ScaledRange {
  static constexpr int rows = 2;
  Eigen::Matrix<T, 2, 2> r;
  int doublings = 0;
  int range_doublings = 0;
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 4, 1>& x) const {
    Eigen::Matrix<T, 2, 1> z;
    if constexpr (std::is_same_v<T, double>) {
      z(0) = ukf_models::hypot_correctly_rounded(x(0), x(2));
    } else if constexpr (std::is_floating_point_v<T>) {
      z(0) = std::hypot(x(0), x(2));
    } else {
      using std::sqrt;
      z(0) = sqrt(x(0) * x(0) + x(2) * x(2));
    }
    for (int i = 0; i < range_doublings; ++i) z(0) = z(0) + z(0);
    using std::atan2;
    T a = atan2(x(2), x(0));
    for (int i = 0; i < doublings; ++i) a = a + a;
    z(1) = a;
    return z;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }
};

/// The double reference's h for a configuration whose T works in pi units: same function of x.
struct ReferenceRange {
  static constexpr int rows = 2;
  Eigen::Matrix2d r;
  double gain = 1.0, range_gain = 1.0;
  Eigen::Vector2d h(const Eigen::Vector4d& x) const {
    return Eigen::Vector2d(range_gain * ukf_models::hypot_correctly_rounded(x(0), x(2)), gain * std::atan2(x(2), x(0)));
  }
  Eigen::Matrix2d noise() const { return r; }
};

/// Rounding unit u(v) of a scalar type.
struct Rounding {
  double relative = 0.0;  // float: 2^-24
  double absolute = 0.0;  // fixed: half an lsb
  bool adds_round = true;
  double operator()(double v) const { return std::max(relative * std::abs(v), absolute); }
};

template <class T>
Rounding rounding_of() {
  if constexpr (microkf::is_floating_point_v<T>) {
    return {std::numeric_limits<T>::epsilon() / 2, 0.0, true};
  } else {
    return {0.0, microkf::ScalarTraits<T>::resolution() / 2, false};
  }
}

using Eigen::VectorXd;

/// Running error bound of each row of w^T points (sequential sum, one point per column), plus
/// the independent errors `dp` (per row) of the points themselves, which reach the sum as
/// sum_i |w_i| dp.
VectorXd mean_bound(const MatrixXd& points, const VectorXd& w, const VectorXd& dp, const Rounding& u) {
  VectorXd e(points.rows());
  for (Eigen::Index j = 0; j < points.rows(); ++j) {
    double acc = 0, ej = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
      const double p = w(i) * points(j, i);
      ej += u(p);
      acc += p;
      if (i > 0 && u.adds_round) ej += u(acc);
    }
    e(j) = ej + w.cwiseAbs().sum() * dp(j);
  }
  return e;
}

/// Componentwise bound of C_jk = sum_i Wc_i A_ji B_ki with residuals A, B whose entries carry
/// errors dA (per row of A) and dB (per row of B), plus the effect of a common error (e_a, e_b
/// per row) of the means the residuals were formed from: with A_i -> A_i - e_a,
/// sum_i Wc_i (A_i - e_a)(B_i - e_b) = C - e_a sum Wc B - e_b sum Wc A + e_a e_b sum Wc, and
/// sum_i Wc_i A_i = (Wc_0 - Wm_0) A_0 because sum_i Wm_i A_i = 0 for residuals of the mean.
MatrixXd cov_bound(const MatrixXd& a, const MatrixXd& b, const VectorXd& wc, double wm0, const VectorXd& dA,
                   const VectorXd& dB, const VectorXd& ea, const VectorXd& eb, const Rounding& u) {
  MatrixXd e(a.rows(), b.rows());
  for (Eigen::Index j = 0; j < a.rows(); ++j)
    for (Eigen::Index k = 0; k < b.rows(); ++k) {
      double acc = 0, ejk = 0;
      for (Eigen::Index i = 0; i < a.cols(); ++i) {
        const double p = wc(i) * a(j, i) * b(k, i);
        ejk += std::abs(wc(i)) * (std::abs(b(k, i)) * dA(j) + std::abs(a(j, i)) * dB(k));
        ejk += u(wc(i) * b(k, i)) * std::abs(a(j, i)) + u(p);
        acc += p;
        if (i > 0 && u.adds_round) ejk += u(acc);
      }
      const double shift = std::abs(wc(0) - wm0);
      e(j, k) = ejk + u(acc) + std::abs(wc.sum()) * ea(j) * eb(k) +
                shift * (std::abs(a(j, 0)) * eb(k) + std::abs(b(k, 0)) * ea(j));
    }
  return e;
}

struct RefStep {
  MatrixXd sigmas_f, sigmas_update, sigmas_h, x_prior, P_prior, x_post, P_post, K, S, y;
};

struct Run {
  std::vector<RefStep> steps;
  Eigen::VectorXd wm, wc;
};

/// Per-step worst-case bounds (absolute, scaled units).
struct Bounds {
  std::vector<double> x_prior, P_prior, x_post, P_post;
};

/// What each point carries into the sums besides the sums' own rounding.
struct PointErrors {
  VectorXd predict;   ///< per state row: error of each propagated point chi_f
  VectorXd redrawn;   ///< per state row: error of each re-drawn point x + U
  VectorXd measured;  ///< per measurement row: error of each h(chi)
};

/// Componentwise error propagation through one predict + update (Higham ch. 7: |dK| <=
/// (|dPxz| + |K| |dS|) |S^-1| from K S = Pxz), accumulated over the run with the filter's
/// contraction rho per cycle; before the update the earlier error has gone through F.
Bounds derive_bounds(const Run& ref, const Rounding& u, double rho, const MatrixXd& absF,
                     const std::vector<PointErrors>& pe) {
  Bounds b;
  VectorXd ex = VectorXd::Zero(N);
  MatrixXd eP = MatrixXd::Zero(N, N);
  for (std::size_t k = 0; k < ref.steps.size(); ++k) {
    const RefStep& s = ref.steps[k];
    const VectorXd em = mean_bound(s.sigmas_f, ref.wm, pe[k].predict, u);
    const VectorXd dY = pe[k].predict + 2 * s.sigmas_f.cwiseAbs().rowwise().maxCoeff().unaryExpr(u);
    const MatrixXd Y = s.sigmas_f.colwise() - s.x_prior.col(0);
    const MatrixXd eC = cov_bound(Y, Y, ref.wc, ref.wm(0), dY, dY, em, em, u) + s.P_prior.unaryExpr(u);
    const VectorXd ex_prior = em + absF * ex;
    const MatrixXd eP_prior = eC + absF * eP * absF.transpose();
    b.x_prior.push_back(ex_prior.maxCoeff());
    b.P_prior.push_back(eP_prior.maxCoeff());
    // Update. chi - x are exact offsets +-U of the filter's own x, so a common error of x does
    // not enter Pxz; a common error of z^ cancels there too (sum_i Wc_i (chi_i - x) = 0).
    const VectorXd emz = mean_bound(s.sigmas_h, ref.wm, pe[k].measured, u);
    const VectorXd dZ = pe[k].measured + 2 * s.sigmas_h.cwiseAbs().rowwise().maxCoeff().unaryExpr(u);
    const MatrixXd dz = s.sigmas_h.colwise() - (s.sigmas_h * ref.wm);
    const MatrixXd dx = s.sigmas_update.colwise() - s.x_prior.col(0);
    const VectorXd dX = pe[k].redrawn + 2 * s.sigmas_update.cwiseAbs().rowwise().maxCoeff().unaryExpr(u);
    const VectorXd zero_n = VectorXd::Zero(N), zero_m = VectorXd::Zero(2);
    const MatrixXd eS = cov_bound(dz, dz, ref.wc, ref.wm(0), dZ, dZ, emz, emz, u);
    const MatrixXd ePxz = cov_bound(dx, dz, ref.wc, ref.wm(0), dX, dZ, zero_n, zero_m, u);
    const MatrixXd aK = s.K.cwiseAbs();
    const MatrixXd dK = (ePxz + aK * eS) * s.S.inverse().cwiseAbs() + s.K.unaryExpr(u);
    const MatrixXd aKS = (s.K * s.S).cwiseAbs();
    const VectorXd inj_x = em + aK * emz + dK * s.y.cwiseAbs() + s.x_post.unaryExpr(u);
    const MatrixXd inj_P = eC + dK * aKS.transpose() + aKS * dK.transpose() + aK * eS * aK.transpose() +
                           3 * s.P_post.unaryExpr(u);

    ex = inj_x + rho * ex;
    eP = inj_P + rho * eP;
    b.x_post.push_back(ex.maxCoeff());
    b.P_post.push_back(eP.maxCoeff());
  }
  return b;
}

/// The largest per-step standard-deviation ratio sqrt(P_post_jj / P_prior_jj) of the run.
double contraction(const Run& ref) {
  double rho = 0;
  for (const RefStep& s : ref.steps)
    for (Eigen::Index j = 0; j < s.P_prior.rows(); ++j)
      rho = std::max(rho, std::sqrt(s.P_post(j, j) / s.P_prior(j, j)));
  return rho;
}

/// The range problem, scaled.
struct Problem {
  microkf_test::OracleCase oc = microkf_test::load_oracle("ukf_range_a0.1_b2_k3mn.json");
  Scaling sc;
  explicit Problem(const Scaling& s) : sc(s) {}
  double zscale(int row) const { return row == 0 ? std::ldexp(sc.state, sc.range_doublings) : sc.bearing_gain(); }
  MatrixXd z(std::size_t k) const {
    MatrixXd v = *oc.steps[k].z;
    for (int i = 0; i < 2; ++i) v(i, 0) *= zscale(i);
    return v;
  }
  MatrixXd R() const {
    MatrixXd r = oc.R;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) r(i, j) *= zscale(i) * zscale(j);
    return r;
  }
  microkf::MerweSigmaPoints<double> points() const { return {sc.alpha, sc.beta, sc.kappa}; }
  /// D = diag(s, s / tau, s, s / tau): x' = D x, P' = D P D (exact powers of two).
  Eigen::Vector4d d() const {
    const double v = sc.state / sc.time;
    return Eigen::Vector4d(sc.state, v, sc.state, v);
  }
  MatrixXd x0() const { return d().asDiagonal() * oc.x0; }
  MatrixXd P0() const { return d().asDiagonal() * oc.P0 * d().asDiagonal(); }
  MatrixXd Q() const { return d().asDiagonal() * oc.Q * d().asDiagonal(); }
  double dt(std::size_t k) const { return oc.steps[k].dt * sc.time; }
};

/// The double reference run of the scaled problem, with every intermediate recorded.
Run reference_run(const Problem& pb) {
  using F = microkf::UnscentedKalmanFilter<double, N, 2>;
  F f(pb.x0(), pb.P0(), pb.points());
  ukf_models::RangeProcess<double> proc;
  proc.q = pb.Q();
  ReferenceRange h;
  h.r = pb.R();
  h.gain = pb.sc.bearing_gain();
  h.range_gain = std::ldexp(1.0, pb.sc.range_doublings);
  Run run;
  run.wm = f.mean_weights();
  run.wc = f.covariance_weights();
  for (std::size_t k = 0; k < pb.oc.steps.size(); ++k) {
    F::PredictTrace pt;
    F::UpdateTrace<2> ut;
    REQUIRE(f.predict(proc, Eigen::Matrix<double, 0, 1>(), pb.dt(k), &pt) == Status::ok);
    RefStep s;
    s.sigmas_f = pt.propagated;
    s.x_prior = f.x();
    s.P_prior = f.P();
    const auto r = f.update(h, Eigen::Vector2d(pb.z(k)), &ut);
    REQUIRE(r.ok());
    s.sigmas_update = ut.sigma_points;
    s.sigmas_h = ut.measured;
    s.x_post = f.x();
    s.P_post = f.P();
    s.K = ut.gain;
    s.S = r.S;
    s.y = r.innovation;
    run.steps.push_back(s);
  }
  return run;
}

/// Errors each point carries into the sums, from the scalar's rounding u and the step's
/// magnitudes (u absolute for fixed point, where x + U is exact but U = chol(P) sqrt(c) carries
/// ~2 lsb and F x one rounded product; libm and Q16.16 functions within 1 ulp, Q1.31's within 2).
template <class T>
std::vector<PointErrors> point_errors(const Run& ref, const Scaling& sc) {
  const Rounding u = rounding_of<T>();
  const bool fixed = microkf::is_fixed_point_v<T>;
  const double gain = std::ldexp(1.0, sc.bearing_doublings);
  const double fn_ulps = fixed && sc.pi_units ? 4 : 2;  // function error in units of u
  std::vector<PointErrors> out;
  for (const RefStep& s : ref.steps) {
    PointErrors e;
    const double dU = fixed ? 4 * u(0) : 0.0;
    const VectorXd sig_f = s.sigmas_f.cwiseAbs().rowwise().maxCoeff();
    const VectorXd sig_u = s.sigmas_update.cwiseAbs().rowwise().maxCoeff();
    e.predict = (3 * sig_f.unaryExpr(u)).array() + dU;
    e.redrawn = sig_u.unaryExpr(u).array() + dU;
    const double dpoint = std::max(e.redrawn(0), e.redrawn(2));  // positions enter h
    const double r_min = s.sigmas_h.row(0).minCoeff();
    const double theta = s.sigmas_h.row(1).cwiseAbs().maxCoeff() / gain;  // in T's angle unit
    e.measured.resize(2);
    // range: the function's error, the squares' rounding over 2r, the point's error.
    const double rgain = std::ldexp(1.0, sc.range_doublings);
    const double r_max = s.sigmas_h.row(0).cwiseAbs().maxCoeff() / rgain;
    e.measured(0) = rgain * (fn_ulps * u(r_max) + (fixed ? 2 * u(0) / (2 * r_min / rgain) : 0.0) + dpoint);
    // bearing: the function's error and the point's error / r (/ pi in pi units), times 2^d.
    e.measured(1) = gain * (fn_ulps * u(theta) + dpoint / (r_min / rgain) / (sc.pi_units ? M_PI : 1.0));
    out.push_back(e);
  }
  return out;
}

template <class T>
struct Outcome {
  double worst_rel[4] = {};   // measured, norm-wise relative (x_prior, P_prior, x_post, P_post)
  double bound_rel[4] = {};   // derived bound at the step of the worst measured deviation
  int steps = 0;
};

template <class T>
Outcome<T> run_scalar(const Problem& pb, const Run& ref) {
  using F = microkf::UnscentedKalmanFilter<T, N, 2>;
  F f(microkf_test::to_scalar<T, 4, 1>(pb.x0()), microkf_test::to_scalar<T, 4, 4>(pb.P0()),
      microkf::MerweSigmaPoints<T>{pb.sc.alpha, pb.sc.beta, pb.sc.kappa});
  ukf_models::RangeProcess<T> proc;
  proc.q = microkf_test::to_scalar<T, 4, 4>(pb.Q());
  ScaledRange<T> h;
  h.r = microkf_test::to_scalar<T, 2, 2>(pb.R());
  h.doublings = pb.sc.bearing_doublings;
  h.range_doublings = pb.sc.range_doublings;

  const Rounding u = rounding_of<T>();
  const double rho = contraction(ref);
  MatrixXd absF = ukf_models::cv_transition(pb.dt(0));
  const Bounds b = derive_bounds(ref, u, rho, absF, point_errors<T>(ref, pb.sc));
  Outcome<T> out;
  for (std::size_t k = 0; k < pb.oc.steps.size(); ++k) {
    INFO("step " << k + 1);
    const RefStep& r = ref.steps[k];
    REQUIRE(f.predict(proc, Eigen::Matrix<T, 0, 1>(), T(pb.dt(k))) == Status::ok);
    const double dev0 = microkf_test::max_abs_diff(microkf_test::to_double(f.x()), r.x_prior);
    const double dev1 = microkf_test::max_abs_diff(microkf_test::to_double(f.P()), r.P_prior);
    const auto res = f.update(h, microkf_test::to_scalar<T, 2, 1>(pb.z(k)));
    REQUIRE(res.status == Status::ok);
    const double dev2 = microkf_test::max_abs_diff(microkf_test::to_double(f.x()), r.x_post);
    const double dev3 = microkf_test::max_abs_diff(microkf_test::to_double(f.P()), r.P_post);
    CHECK(dev0 <= b.x_prior[k]);
    CHECK(dev1 <= b.P_prior[k]);
    CHECK(dev2 <= b.x_post[k]);
    CHECK(dev3 <= b.P_post[k]);
    const double devs[4] = {dev0, dev1, dev2, dev3};
    const double bnds[4] = {b.x_prior[k], b.P_prior[k], b.x_post[k], b.P_post[k]};
    const double scales[4] = {microkf_test::max_abs(r.x_prior), microkf_test::max_abs(r.P_prior),
                              microkf_test::max_abs(r.x_post), microkf_test::max_abs(r.P_post)};
    for (int i = 0; i < 4; ++i)
      if (devs[i] / scales[i] > out.worst_rel[i]) {
        out.worst_rel[i] = devs[i] / scales[i];
        out.bound_rel[i] = bnds[i] / scales[i];
      }
    ++out.steps;
  }
  return out;
}

template <class T>
void report(const char* name, const Outcome<T>& o) {
  std::printf("UKF range %-7s max rel dev (bound): x_prior %.2g (%.2g)  P_prior %.2g (%.2g)  "
              "x_post %.2g (%.2g)  P_post %.2g (%.2g)\n",
              name, o.worst_rel[0], o.bound_rel[0], o.worst_rel[1], o.bound_rel[1], o.worst_rel[2],
              o.bound_rel[2], o.worst_rel[3], o.bound_rel[3]);
}

/// The double reference of an alpha = 0.1 configuration is FilterPy's run (up to the exact
/// rescaling of one measurement row, which moves x and P by round-off only).
void check_reference_is_filterpy(const Problem& pb, const Run& ref) {
  for (std::size_t k = 0; k < ref.steps.size(); ++k) {
    const auto& st = pb.oc.steps[k];
    CHECK(microkf_test::relative_deviation(ref.steps[k].x_post, st.x_post, microkf_test::max_abs(st.x_post)) <= 1e-9);
    CHECK(microkf_test::relative_deviation(ref.steps[k].P_post, st.P_post, microkf_test::max_abs(st.P_post)) <= 1e-9);
  }
}

} // namespace

TEST_CASE("UKF range case on float within its derived rounding bound", "[ukf][scalar][float]") {
  const Problem pb(Scaling{});
  const Run ref = reference_run(pb);
  check_reference_is_filterpy(pb, ref);
  report("float", run_scalar<float>(pb, ref));
}

TEST_CASE("UKF range case on q16_16 within its derived rounding bound", "[ukf][scalar][q16_16]") {
  Scaling sc;
  sc.bearing_doublings = 6;
  const Problem pb(sc);
  const Run ref = reference_run(pb);
  check_reference_is_filterpy(pb, ref);
  report("q16_16", run_scalar<microkf::q16_16>(pb, ref));
}

TEST_CASE("UKF range case on q1_31 within its derived rounding bound", "[ukf][scalar][q1_31]") {
  Scaling sc;
  sc.state = 1.0 / 256;
  sc.time = 0.5;  // dt = 1 is outside [-1, 1)
  sc.bearing_doublings = 1;
  sc.range_doublings = 1;  // keeps the velocity gain (velocities carry 2^-7) below 1
  sc.pi_units = true;
  sc.alpha = 1.0;
  sc.beta = 0.0;
  sc.kappa = 0.0;
  const Problem pb(sc);
  const Run ref = reference_run(pb);
  report("q1_31", run_scalar<microkf::q1_31>(pb, ref));
}

// alpha = 0.1 on Q16.16 is fragile, and the bound above says why: a 1-lsb error of h in any
// sigma point reaches z^ multiplied by sum |Wm| = 266 (and the bearing row's scaling), so the
// worst case leaves no correct bit of P. The fixed-point configuration to use has all weights in
// [0, 1]: with alpha = 1 the same problem gets a bound that means something.
TEST_CASE("UKF range case on q16_16 with alpha = 1 within its derived rounding bound", "[ukf][scalar][q16_16]") {
  Scaling sc;
  sc.bearing_doublings = 6;
  sc.alpha = 1.0;
  sc.beta = 0.0;
  sc.kappa = 0.0;
  const Problem pb(sc);
  const Run ref = reference_run(pb);
  report("q16_16 a=1", run_scalar<microkf::q16_16>(pb, ref));
}
