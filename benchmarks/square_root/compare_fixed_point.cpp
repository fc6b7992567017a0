// Does the square-root covariance make fixed point work better? The same simulated problems
// (deterministic seeded noise) through the KalmanFilter (Joseph form, short form, sequential)
// and the SquareRootKalmanFilter (noise given as Q and R, or as their factors) on Q16.16 and
// Q1.31, each against a double KalmanFilter on the same measurements.
//
//   compare_fixed_point [steps]        (default 20000 steps per problem)
//
// Per filter: RMS of the position error against the double filter, in units of the double
// filter's own position standard deviation; RMS of the position error against the simulated
// truth (the double filter's is the row "double KF"); max over the run of
// max_ij |P - P_ref|_ij / max_ij |P_ref|_ij (P of the square-root filter formed in double
// from its factor, which is what it holds); the non-ok statuses by kind; the first step that was
// not ok. After a failed step the run goes on (x and P are unchanged, as in firmware).
// Q1.31 runs a scaled copy (positions times a power of two a chosen from the truth so that
// |x'| < 1/2, velocities in position units per step: see Units); its errors are reported back
// in the original units.
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/counted.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/square_root_kalman_filter.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using microkf::FilterOptions;
using microkf::Status;

/// xorshift64* and Box-Muller: the same noise on every run and platform.
class Rng {
public:
  explicit Rng(std::uint64_t seed) : s_(seed ? seed : 1) {}
  double uniform() {
    s_ ^= s_ >> 12;
    s_ ^= s_ << 25;
    s_ ^= s_ >> 27;
    return static_cast<double>((s_ * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
  }
  double normal() {
    const double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

private:
  std::uint64_t s_;
};

/// Constant velocity in D axes driven by white acceleration (sigma_a), positions measured
/// (sigma_z), one row per axis; state [p_1, v_1, ..., p_D, v_D]. The filters start at [z_0, 0]
/// with P0 = diag(sigma_p0^2, sigma_v0^2) per axis (sigma_p0 = sigma_z: an initial position
/// gain of 1/2; sigma_p0 >> sigma_z: a cold start, gain near 1).
template <int D>
struct Problem {
  static constexpr int N = 2 * D, M = D;
  std::string name;
  double dt, sigma_a, sigma_z, sigma_v0, sigma_p0;
  int steps;
  std::uint64_t seed;
  Problem(std::string n, double dt_, double sa, double sz, double v0, double p0_, int k,
          std::uint64_t s)
      : name(std::move(n)), dt(dt_), sigma_a(sa), sigma_z(sz), sigma_v0(v0), sigma_p0(p0_),
        steps(k), seed(s) {}
  Eigen::Matrix<double, N, N> F, Q, W;  // Q = W W^T (rank D)
  Eigen::Matrix<double, M, N> H;
  Eigen::Matrix<double, M, M> R, V;
  Eigen::Matrix<double, N, 1> x0;
  Eigen::Matrix<double, N, N> S0, P0;
  std::vector<Eigen::Matrix<double, N, 1>> truth;
  std::vector<Eigen::Matrix<double, M, 1>> z;

  void build() {
    F.setIdentity();
    W.setZero();
    H.setZero();
    for (int d = 0; d < D; ++d) {
      F(2 * d, 2 * d + 1) = dt;
      W(2 * d, 2 * d) = 0.5 * dt * dt * sigma_a;
      W(2 * d + 1, 2 * d) = dt * sigma_a;
      H(d, 2 * d) = 1.0;
    }
    Q = W * W.transpose();
    V = sigma_z * Eigen::Matrix<double, M, M>::Identity();
    R = V * V.transpose();
    Rng rng(seed);
    Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
    for (int d = 0; d < D; ++d) x(2 * d + 1) = 0.5;
    for (int k = 0; k < steps; ++k) {
      Eigen::Matrix<double, N, 1> w = Eigen::Matrix<double, N, 1>::Zero();
      for (int d = 0; d < D; ++d) w(2 * d) = rng.normal();
      x = F * x + W * w;
      truth.push_back(x);
      Eigen::Matrix<double, M, 1> zk = H * x;
      for (int d = 0; d < D; ++d) zk(d) += sigma_z * rng.normal();
      z.push_back(zk);
    }
    x0.setZero();
    S0.setZero();
    for (int d = 0; d < D; ++d) {
      x0(2 * d) = z[0](d);
      S0(2 * d, 2 * d) = sigma_p0;
      S0(2 * d + 1, 2 * d + 1) = sigma_v0;
    }
    P0 = S0 * S0.transpose();
  }
  double max_abs_state() const {
    double m = 0;
    for (const auto& x : truth) m = std::max(m, x.cwiseAbs().maxCoeff());
    return m;
  }
};

struct Result {
  std::string filter, scalar;
  double rms_vs_ref = 0, rms_vs_truth = 0, max_P_rel = 0, steady_P_rel = 0;
  int not_pd = 0, saturated = 0, invalid = 0, gated = 0, first_fail = -1;
};

template <class T, int R, int C>
Eigen::Matrix<T, R, C> to_t(const Eigen::Matrix<double, R, C>& m, double scale = 1.0) {
  Eigen::Matrix<T, R, C> out;
  const bool raised = microkf::overflow_flag();  // set-up: 1 saturates to 1 - 2^-31 on Q1.31
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < C; ++j) out(i, j) = T(m(i, j) * scale);
  }
  microkf::set_overflow_flag(raised);
  return out;
}

template <class D>
Eigen::MatrixXd to_d(const Eigen::MatrixBase<D>& m, double scale = 1.0) {
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = microkf::to_double(m(i, j)) / scale;
  }
  return out;
}

void count(Result& r, Status s, int k) {
  if (s == Status::ok) return;
  if (r.first_fail < 0) r.first_fail = k;
  switch (s) {
    case Status::not_positive_definite: ++r.not_pd; break;
    case Status::saturated: ++r.saturated; break;
    case Status::invalid_input: ++r.invalid; break;
    case Status::rejected_by_gate: ++r.gated; break;
    case Status::ok: break;
  }
}

/// The double reference: x and P after every update.
template <int D>
struct Reference {
  std::vector<Eigen::Matrix<double, 2 * D, 1>> x;
  std::vector<Eigen::Matrix<double, 2 * D, 2 * D>> P;
  double rms_vs_truth = 0;
};

template <int D>
Reference<D> reference(const Problem<D>& p) {
  constexpr int N = 2 * D;
  Reference<D> ref;
  microkf::KalmanFilter<double, N, D> kf(p.x0, p.P0);
  double se = 0;
  for (int k = 0; k < p.steps; ++k) {
    (void)kf.predict(p.F, p.Q);
    (void)kf.update(p.H, p.R, p.z[k]);
    ref.x.push_back(kf.x());
    ref.P.push_back(kf.P());
    se += std::pow(kf.x()(0) - p.truth[k](0), 2);
  }
  ref.rms_vs_truth = std::sqrt(se / p.steps);
  return ref;
}

enum class Kind { kf_joseph, kf_short, kf_sequential, sr_variance, sr_factor };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kf_joseph: return "KF Joseph (default)";
    case Kind::kf_short: return "KF short form";
    case Kind::kf_sequential: return "KF sequential";
    case Kind::sr_variance: return "SRKF, Q and R";
    case Kind::sr_factor: return "SRKF, sqrt Q, sqrt R";
  }
  return "";
}

/// The units a format runs the problem in: x' = Ds x with Ds = diag(a, a tau) per axis, z' = a z
/// (so H' = a H Ds^-1, R' = a^2 R, Q' = Ds Q Ds, F' = Ds F Ds^-1). Q16.16: a = tau = 1. Q1.31:
/// a = 2^-k from the truth, and tau = dt, i.e. the velocity in position units per step, so that
/// every gain is below 1 (the gain of v itself reaches 1 / dt, which Q1.31 cannot hold).
struct Units {
  double a = 1.0, tau = 1.0;
};

template <class T, int D>
Result run(const Problem<D>& p, const Reference<D>& ref, Kind kind, Units u, const char* scalar) {
  constexpr int N = 2 * D, M = D;
  Result r;
  r.filter = kind_name(kind);
  r.scalar = scalar;
  const double a = u.a;
  Eigen::Matrix<double, N, N> Ds = Eigen::Matrix<double, N, N>::Zero();
  for (int d = 0; d < D; ++d) {
    Ds(2 * d, 2 * d) = a;
    Ds(2 * d + 1, 2 * d + 1) = a * u.tau;
  }
  const Eigen::Matrix<double, N, N> Di = Ds.diagonal().cwiseInverse().asDiagonal();
  const auto x0 = to_t<T>((Ds * p.x0).eval());
  const auto P0 = to_t<T>((Ds * p.P0 * Ds).eval());
  const auto F = to_t<T>((Ds * p.F * Di).eval());
  const auto H = to_t<T>((a * p.H * Di).eval());
  const auto Q = to_t<T>((Ds * p.Q * Ds).eval());
  const auto W = to_t<T>((Ds * p.W).eval());
  const auto R = to_t<T>(p.R, a * a);
  const auto V = to_t<T>(p.V, a);
  FilterOptions o;
  if (kind == Kind::kf_short) o.covariance_form = microkf::CovarianceForm::short_form;
  if (kind == Kind::kf_sequential) o.sequential_update = true;
  microkf::KalmanFilter<T, N, M> kf(x0, P0, o);
  microkf::SquareRootKalmanFilter<T, N, M> sr(x0, P0, o);
  if (kind == Kind::sr_factor) {
    sr = microkf::SquareRootKalmanFilter<T, N, M>::from_sqrt_P(x0, to_t<T>((Ds * p.S0).eval()), o);
  }
  const bool is_sr = kind == Kind::sr_variance || kind == Kind::sr_factor;
  double se_ref = 0, se_truth = 0;
  for (int k = 0; k < p.steps; ++k) {
    const auto z = to_t<T>(p.z[k], a);
    microkf::clear_overflow_flag();
    Status sp, su;
    if (!is_sr) {
      sp = kf.predict(F, Q);
      su = kf.update(H, R, z).status;
    } else if (kind == Kind::sr_variance) {
      sp = sr.predict(F, Q);
      su = sr.update(H, R, z).status;
    } else {
      sp = sr.predict_with_sqrt_Q(F, W);
      su = sr.update_with_sqrt_R(H, V, z).status;
    }
    count(r, sp, k);
    count(r, su, k);
    Eigen::MatrixXd x, P;
    if (is_sr) {
      x = Di * to_d(sr.x());
      const Eigen::MatrixXd S = Di * to_d(sr.sqrt_P());
      P = S * S.transpose();
    } else {
      x = Di * to_d(kf.x());
      P = Di * to_d(kf.P()) * Di;
    }
    se_ref += std::pow((x(0) - ref.x[k](0)) / std::sqrt(ref.P[k](0, 0)), 2);
    se_truth += std::pow(x(0) - p.truth[k](0), 2);
    const double scale = ref.P[k].cwiseAbs().maxCoeff();
    const double dP = (P - ref.P[k]).cwiseAbs().maxCoeff() / scale;
    r.max_P_rel = std::max(r.max_P_rel, dP);
    if (2 * k >= p.steps) r.steady_P_rel = std::max(r.steady_P_rel, dP);
  }
  r.rms_vs_ref = std::sqrt(se_ref / p.steps);
  r.rms_vs_truth = std::sqrt(se_truth / p.steps);
  return r;
}

void print(const Result& r) {
  char first[32];
  if (r.first_fail < 0) {
    std::snprintf(first, sizeof first, "-");
  } else {
    std::snprintf(first, sizeof first, "%d", r.first_fail);
  }
  std::printf("| %-7s | %-21s | %10.3g | %10.3g | %10.3g | %10.3g | %6d | %6d | %6d | %8s |\n",
              r.scalar.c_str(), r.filter.c_str(), r.rms_vs_ref, r.rms_vs_truth, r.max_P_rel,
              r.steady_P_rel, r.not_pd, r.saturated, r.invalid, first);
}

template <int D>
void compare(Problem<D> p) {
  p.build();
  const Reference<D> ref = reference(p);
  // Q1.31: the largest power of two a with a max|x| < 1/2.
  const double a = std::pow(2.0, std::floor(std::log2(0.5 / p.max_abs_state())));
  const auto& Pss = ref.P.back();
  std::printf("\n### %s\n\n", p.name.c_str());
  std::printf("%d axes, %d steps, dt %g, sigma_a %g, sigma_z %g, sigma_p0 %g, sigma_v0 %g; max|x| %.3g; "
              "steady state (double KF): sigma_p %.3g, sigma_v %.3g, variance of p %.3g; "
              "Q1.31 scale a = 2^%d\n\n",
              D, p.steps, p.dt, p.sigma_a, p.sigma_z, p.sigma_p0, p.sigma_v0, p.max_abs_state(),
              std::sqrt(Pss(0, 0)), std::sqrt(Pss(1, 1)), Pss(0, 0),
              static_cast<int>(std::log2(a)));
  std::printf("| scalar  | filter                | RMS dx/sigma | RMS err vs truth | max dP/P | "
              "max dP/P, 2nd half | not PD | satur. | invalid | 1st fail |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::printf("| double  | %-21s | %10.3g | %10.3g | %10.3g | %10.3g | %6d | %6d | %6d | %8s |\n",
              "KF Joseph (reference)", 0.0, ref.rms_vs_truth, 0.0, 0.0, 0, 0, 0, "-");
  const Kind kinds[] = {Kind::kf_joseph, Kind::kf_short, Kind::kf_sequential, Kind::sr_variance,
                        Kind::sr_factor};
  print(run<double, D>(p, ref, Kind::sr_variance, Units{}, "double"));
  for (Kind k : kinds) print(run<microkf::q16_16, D>(p, ref, k, Units{}, "q16_16"));
  for (Kind k : kinds) print(run<microkf::q1_31, D>(p, ref, k, Units{a, p.dt}, "q1_31"));
}

/// Operations of one predict + update on Counted<U>: U = double counts the floating-point path,
/// U = q16_16 the fixed-point one (rotations without squares: more divisions, see
/// detail/givens_rotation.hpp), on the constant-velocity model with D axes.
template <class U, int D>
void count_ops(const char* scalar) {
  using C = microkf::Counted<U>;
  constexpr int N = 2 * D, M = D;
  Problem<D> p("counts", 0.01, 0.05, 0.01, 1.0, 0.01, 2, 1);
  p.build();
  auto cv = [](const auto& m) {
    Eigen::Matrix<C, std::decay_t<decltype(m)>::RowsAtCompileTime,
                  std::decay_t<decltype(m)>::ColsAtCompileTime> o;
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j) o(i, j) = C(m(i, j));
    }
    return o;
  };
  // A dense Q and W (W W^T = Q): a generic process noise, every rotation done.
  Eigen::Matrix<double, N, N> Wd;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) Wd(i, j) = i >= j ? 0.01 * (1.0 + 0.1 * (i + j)) : 0.0;
  }
  const Eigen::Matrix<double, N, N> Qd = Wd * Wd.transpose();
  const auto F = cv(p.F);
  const auto Q = cv(Qd);
  const auto W = cv(Wd);
  const auto H = cv(p.H);
  const auto R = cv(p.R);
  const auto V = cv(p.V);
  const auto x0 = cv(p.x0);
  const auto P0 = cv(p.P0);
  const auto z = cv(p.z[1]);
  microkf::clear_overflow_flag();
  auto show = [scalar](const char* what, const microkf::OperationCounts& c) {
    std::printf("| %s | %d | %d | %-26s | %6llu | %6llu | %4llu | %5llu |\n", scalar, N, M, what,
                static_cast<unsigned long long>(c.adds), static_cast<unsigned long long>(c.muls),
                static_cast<unsigned long long>(c.divs), static_cast<unsigned long long>(c.sqrts));
  };
  {
    microkf::KalmanFilter<C, N, M> kf(x0, P0);
    microkf::CountingScope scope;
    (void)kf.predict(F, Q);
    (void)kf.update(H, R, z);
    show("KF Joseph (default)", scope.counts());
  }
  {
    FilterOptions o;
    o.covariance_form = microkf::CovarianceForm::short_form;
    o.sequential_update = true;
    microkf::KalmanFilter<C, N, M> kf(x0, P0, o);
    microkf::CountingScope scope;
    (void)kf.predict(F, Q);
    (void)kf.update(H, R, z);
    show("KF short form, sequential", scope.counts());
  }
  {
    microkf::SquareRootKalmanFilter<C, N, M> sr(x0, P0);
    microkf::CountingScope scope;
    (void)sr.predict(F, Q);
    (void)sr.update(H, R, z);
    show("SRKF, Q and R", scope.counts());
  }
  {
    microkf::SquareRootKalmanFilter<C, N, M> sr(x0, P0);
    microkf::CountingScope scope;
    (void)sr.predict_with_sqrt_Q(F, W);
    (void)sr.update_with_sqrt_R(H, V, z);
    show("SRKF, sqrt Q, sqrt R", scope.counts());
  }
}

} // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 20000;
  if (steps <= 0) {
    std::fprintf(stderr, "usage: compare_fixed_point [steps > 0]\n");
    return 2;
  }
  std::printf("compare_fixed_point %d\n", steps);
  Problem<1> precise{"cv_precise: precise position fixes, small Q (R << H P H^T before convergence, tiny steady-state variance)",
                     0.01, 0.05, 0.01, 1.0, 0.01, steps, 11};
  compare(precise);
  Problem<1> cold{"cv_cold_start: as cv_precise, from a large initial uncertainty (P0 = diag(10^2, 10^2): R << H P0 H^T)",
                  0.01, 0.05, 0.01, 10.0, 10.0, steps, 11};
  compare(cold);
  Problem<1> moderate{"cv_moderate: noisy position fixes, larger Q (variances well inside both formats)",
                      0.1, 0.5, 1.0, 1.0, 1.0, steps, 12};
  compare(moderate);
  Problem<2> plane{"cv2d_precise: 2-D constant velocity, two position rows (diagonal R), precise fixes",
                   0.01, 0.05, 0.01, 1.0, 0.01, steps, 13};
  compare(plane);
  std::printf("\n### Operations of one predict + update (Counted<double> and Counted<q16_16>, dense Q)\n\n");
  std::printf("| counted | n | m | filter | adds | muls | divs | sqrts |\n|---|---:|---:|---|---:|---:|---:|---:|\n");
  count_ops<double, 1>("double");
  count_ops<double, 2>("double");
  count_ops<double, 3>("double");
  count_ops<microkf::q16_16, 1>("q16_16");
  count_ops<microkf::q16_16, 2>("q16_16");
  count_ops<microkf::q16_16, 3>("q16_16");
  return 0;
}
