// Host speed of the KF and EKF: ns per predict + update, microkf against a plain textbook Eigen
// filter written here, in the same run, in double and float, for
//   kf_n2_m1_p1   linear KF, constant velocity with an acceleration input
//   kf_n4_m2_p0   linear KF, 2D constant velocity, position measurements, correlated R
//   kf_n9_m3_p0   linear KF, 3D constant acceleration, position measurements, diagonal R
//   ekf_range     EKF, 2D constant velocity seen by a range-bearing sensor (n = 4, m = 2)
//   ekf_tilt      EKF, tilt and gyro bias from a gyro input and a 2-axis accelerometer
//                 (n = 2, m = 2, p = 1), diagonal R
//
// The textbook filter is what one writes from the equations with Eigen: x = F x + B u,
// P = F P F^T + Q, S = H P H^T + R, K = P H^T S.inverse(), x += K y, P = (I - K H) P (the short
// form, cheaper than microkf's default Joseph form). microkf runs with its default options
// (Joseph form, symmetric kernels), where R is diagonal also with sequential updates, and with
// the short form (the textbook's own covariance form, for a like-for-like comparison).
//
// Method: each case replays a fixed 64-step sequence of inputs and measurements (filters
// re-initialised every sequence) for `seconds` of thread CPU time per implementation and round,
// in 7 alternating rounds; the median round is reported, and the speedup is the median of the
// per-round ratios (textbook / microkf). Every step's x(0) feeds a volatile sink, so nothing is
// optimised away, and both implementations must agree to 1e-6 (double) / 1e-2 (float)
// relative on the final state, so both compute the same thing.
//
// Usage: bench_kf [seconds per round, default 0.1] [csv file, or - for none] [case filter]
// (the filter keeps the cases whose "case/scalar/variant" name contains it, e.g. kf_n2 or
// /double/default).
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <time.h>  // clock_gettime (POSIX)
#include <vector>

namespace {

volatile double sink = 0.0;

// ---- the textbook filter ----------------------------------------------------------------------

template <class T, int N>
struct Textbook {
  Eigen::Matrix<T, N, 1> x;
  Eigen::Matrix<T, N, N> P;
  template <class MF, class MQ>
  void predict(const MF& F, const MQ& Q) {
    x = F * x;
    P = F * P * F.transpose() + Q;
  }
  template <class MF, class MB, class VU, class MQ>
  void predict(const MF& F, const MB& B, const VU& u, const MQ& Q) {
    x = F * x + B * u;
    P = F * P * F.transpose() + Q;
  }
  template <int M>
  void update_innovation(const Eigen::Matrix<T, M, N>& H, const Eigen::Matrix<T, M, M>& R,
                         const Eigen::Matrix<T, M, 1>& y) {
    const Eigen::Matrix<T, M, M> S = H * P * H.transpose() + R;
    const Eigen::Matrix<T, N, M> K = P * H.transpose() * S.inverse();
    x += K * y;
    P = (Eigen::Matrix<T, N, N>::Identity() - K * H) * P;
  }
  template <int M>
  void update(const Eigen::Matrix<T, M, N>& H, const Eigen::Matrix<T, M, M>& R,
              const Eigen::Matrix<T, M, 1>& z) {
    update_innovation<M>(H, R, (z - H * x).eval());
  }
};

// ---- models -----------------------------------------------------------------------------------

template <class T>
struct RangeSensor {
  static constexpr int rows = 2;
  Eigen::Matrix<T, 2, 2> R;
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 4, 1>& x) const {
    return Eigen::Matrix<T, 2, 1>(std::sqrt(x(0) * x(0) + x(2) * x(2)), std::atan2(x(2), x(0)));
  }
  Eigen::Matrix<T, 2, 4> jacobian(const Eigen::Matrix<T, 4, 1>& x) const {
    const T r2 = x(0) * x(0) + x(2) * x(2), r = std::sqrt(r2);
    Eigen::Matrix<T, 2, 4> H;
    H << x(0) / r, T(0), x(2) / r, T(0), -x(2) / r2, T(0), x(0) / r2, T(0);
    return H;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return R; }
};

template <class T>
struct TiltSensor {
  static constexpr int rows = 2;
  T g = T(9.80665);
  Eigen::Matrix<T, 2, 2> R;
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 2, 1>& x) const {
    return Eigen::Matrix<T, 2, 1>(g * std::sin(x(0)), g * std::cos(x(0)));
  }
  Eigen::Matrix<T, 2, 2> jacobian(const Eigen::Matrix<T, 2, 1>& x) const {
    Eigen::Matrix<T, 2, 2> H;
    H << g * std::cos(x(0)), T(0), -g * std::sin(x(0)), T(0);
    return H;
  }
  Eigen::Matrix<T, 2, 2> noise() const { return R; }
};

// ---- timing -----------------------------------------------------------------------------------

constexpr int steps = 64;

/// CPU time of this thread: a machine shared with other jobs deschedules the benchmark, and
/// wall-clock time would count those gaps.
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// ns per step of `run_sequence` (which runs `steps` predict + update pairs).
template <class Fn>
double time_ns_per_step(Fn&& run_sequence, double seconds) {
  long reps = 1;
  for (;;) {  // calibrate the repetitions to about `seconds`
    const double t0 = thread_seconds();
    for (long i = 0; i < reps; ++i) run_sequence();
    const double dt = thread_seconds() - t0;
    if (dt > seconds / 4) {
      reps = std::max(1L, static_cast<long>(reps * seconds / dt));
      break;
    }
    reps *= 2;
  }
  const double t0 = thread_seconds();
  for (long i = 0; i < reps; ++i) run_sequence();
  const double dt = thread_seconds() - t0;
  return dt * 1e9 / (static_cast<double>(reps) * steps);
}

struct Row {
  std::string name, scalar, variant;
  double microkf_ns, textbook_ns, speedup;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Substring of "case/scalar/variant" that selects the cases to run (empty: all).
std::string case_filter;

/// Alternates microkf and textbook rounds; checks both end in the same state. A case the
/// filter leaves out is returned with negative times and not reported.
template <class Mk, class Tb, class StateOf>
Row compare(const char* name, const char* scalar, const char* variant, Mk&& mk, Tb&& tb,
            StateOf&& final_states, double seconds, double rel) {
  const std::string full = std::string(name) + "/" + scalar + "/" + variant;
  if (full.find(case_filter) == std::string::npos) return Row{name, scalar, variant, -1, -1, 0};
  std::vector<double> a, b, ratio;
  for (int round = 0; round < 7; ++round) {
    a.push_back(time_ns_per_step(mk, seconds));
    b.push_back(time_ns_per_step(tb, seconds));
    ratio.push_back(b.back() / a.back());
  }
  double dev = 0.0, scale = 0.0;
  final_states(dev, scale);
  if (!(dev <= rel * scale)) {
    std::fprintf(stderr, "%s %s %s: microkf and textbook disagree (%g vs scale %g)\n", name,
                 scalar, variant, dev, scale);
    std::exit(1);
  }
  return Row{name, scalar, variant, median(a), median(b), median(ratio)};
}

template <class A, class B>
void deviation(const A& x1, const B& x2, double& dev, double& scale) {
  for (int i = 0; i < x1.size(); ++i) {
    dev = std::max(dev, std::fabs(double(x1(i)) - double(x2(i))));
    scale = std::max(scale, std::fabs(double(x2(i))));
  }
}

/// Deterministic pseudo-random numbers (no <random> distribution differences between libs).
struct Lcg {
  unsigned long long s = 12345;
  double uniform() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  double normal() {  // sum of 12 uniforms - 6: close enough to N(0, 1) for test signals
    double v = -6.0;
    for (int i = 0; i < 12; ++i) v += uniform();
    return v;
  }
};

/// microkf variants: default options (Joseph form, symmetric kernels), sequential updates
/// (diagonal R only), and the short covariance form (the textbook's own form).
const char* const variant_name[3] = {"default", "sequential", "short"};

/// A linear KF case without input: microkf with options `o` against the textbook, both
/// replaying x0, P0 then predict(F, Q), update(H, R, z[k]) for every k.
template <class T, int N, int M>
Row compare_linear_kf(const char* name, const char* scalar, const char* variant,
                      const microkf::FilterOptions& o, const Eigen::Matrix<T, N, N>& F,
                      const Eigen::Matrix<T, N, N>& Q, const Eigen::Matrix<T, M, N>& H,
                      const Eigen::Matrix<T, M, M>& R,
                      const std::vector<Eigen::Matrix<T, M, 1>>& z,
                      const Eigen::Matrix<T, N, 1>& x0, const Eigen::Matrix<T, N, N>& P0,
                      double seconds, double rel) {
  microkf::KalmanFilter<T, N, M> mk(x0, P0, o);
  Textbook<T, N> tb{x0, P0};
  auto run_mk = [&] {
    mk.reset(x0, P0);
    for (int k = 0; k < steps; ++k) {
      mk.predict(F, Q);
      mk.update(H, R, z[k]);
      sink = sink + double(mk.x()(0));
    }
  };
  auto run_tb = [&] {
    tb.x = x0;
    tb.P = P0;
    for (int k = 0; k < steps; ++k) {
      tb.predict(F, Q);
      tb.template update<M>(H, R, z[k]);
      sink = sink + double(tb.x(0));
    }
  };
  return compare(name, scalar, variant, run_mk, run_tb,
                 [&](double& d, double& s) { deviation(mk.x(), tb.x, d, s); }, seconds, rel);
}

template <class T>
void bench_scalar(const char* scalar, double seconds, double rel, std::vector<Row>& rows) {
  Lcg rng;
  // -- kf_n2_m1_p1 ---------------------------------------------------------------------------
  for (int variant = 0; variant < 2; ++variant) {
    using KF = microkf::KalmanFilter<T, 2, 1, 1>;
    const T dt = T(0.1);
    typename KF::Transition F;
    F << T(1), dt, T(0), T(1);
    typename KF::InputMatrix B;
    B << T(0.5) * dt * dt, dt;
    typename KF::ProcessNoise Q;
    Q << T(2.5e-5), T(5e-4), T(5e-4), T(1e-2);
    Eigen::Matrix<T, 1, 2> H(T(1), T(0));
    Eigen::Matrix<T, 1, 1> R(T(0.25));
    std::vector<Eigen::Matrix<T, 1, 1>> z(steps), u(steps);
    for (int k = 0; k < steps; ++k) {
      u[k](0) = T(std::sin(0.1 * k));
      z[k](0) = T(0.5 * k * 0.1 + 0.5 * rng.normal());
    }
    const typename KF::State x0(T(0), T(0));
    typename KF::Covariance P0;
    P0 << T(1), T(0), T(0), T(1);
    microkf::FilterOptions o;
    if (variant == 1) o.covariance_form = microkf::CovarianceForm::short_form;
    KF mk(x0, P0, o);
    Textbook<T, 2> tb{x0, P0};
    auto run_mk = [&] {
      mk.reset(x0, P0);
      for (int k = 0; k < steps; ++k) {
        mk.predict(F, B, u[k], Q);
        mk.update(H, R, z[k]);
        sink = sink + double(mk.x()(0));
      }
    };
    auto run_tb = [&] {
      tb.x = x0;
      tb.P = P0;
      for (int k = 0; k < steps; ++k) {
        tb.predict(F, B, u[k], Q);
        tb.template update<1>(H, R, z[k]);
        sink = sink + double(tb.x(0));
      }
    };
    rows.push_back(compare("kf_n2_m1_p1", scalar, variant_name[variant ? 2 : 0], run_mk, run_tb,
                           [&](double& d, double& s) { deviation(mk.x(), tb.x, d, s); }, seconds, rel));
  }
  // -- kf_n4_m2_p0 ---------------------------------------------------------------------------
  for (int variant = 0; variant < 2; ++variant) {
    using KF = microkf::KalmanFilter<T, 4, 2>;
    const T dt = T(0.1);
    typename KF::Transition F = KF::Transition::Identity();
    F(0, 1) = dt;
    F(2, 3) = dt;
    typename KF::ProcessNoise Q = KF::ProcessNoise::Zero();
    Q(0, 0) = Q(2, 2) = T(1e-6);
    Q(0, 1) = Q(1, 0) = Q(2, 3) = Q(3, 2) = T(2e-5);
    Q(1, 1) = Q(3, 3) = T(4e-4);
    Eigen::Matrix<T, 2, 4> H = Eigen::Matrix<T, 2, 4>::Zero();
    H(0, 0) = H(1, 2) = T(1);
    Eigen::Matrix<T, 2, 2> R;
    R << T(0.25), T(0.05), T(0.05), T(0.36);
    std::vector<Eigen::Matrix<T, 2, 1>> z(steps);
    for (int k = 0; k < steps; ++k) {
      z[k](0) = T(0.2 * k + 0.5 * rng.normal());
      z[k](1) = T(-0.1 * k + 0.6 * rng.normal());
    }
    const typename KF::State x0 = KF::State::Zero();
    const typename KF::Covariance P0 = KF::Covariance::Identity() * T(4);
    microkf::FilterOptions o;
    if (variant == 1) o.covariance_form = microkf::CovarianceForm::short_form;
    rows.push_back(compare_linear_kf<T, 4, 2>("kf_n4_m2_p0", scalar, variant_name[variant ? 2 : 0],
                                              o, F, Q, H, R, z, x0, P0, seconds, rel));
  }
  // -- kf_n9_m3_p0: 3D constant acceleration (position, velocity, acceleration per axis), the
  //    three positions measured with a diagonal R ---------------------------------------------
  for (int variant = 0; variant < 3; ++variant) {
    using KF = microkf::KalmanFilter<T, 9, 3>;
    const T dt = T(0.1);
    typename KF::Transition F = KF::Transition::Identity();
    typename KF::ProcessNoise Q = KF::ProcessNoise::Zero();
    Eigen::Matrix<T, 3, 9> H = Eigen::Matrix<T, 3, 9>::Zero();
    for (int axis = 0; axis < 3; ++axis) {
      const int i = 3 * axis;
      F(i, i + 1) = F(i + 1, i + 2) = dt;
      F(i, i + 2) = T(0.5) * dt * dt;
      Q(i, i) = T(1e-6);
      Q(i + 1, i + 1) = T(1e-4);
      Q(i + 2, i + 2) = T(1e-2);
      H(axis, i) = T(1);
    }
    const Eigen::Matrix<T, 3, 3> R = Eigen::Matrix<T, 3, 1>(T(0.25), T(0.36), T(0.16)).asDiagonal();
    std::vector<Eigen::Matrix<T, 3, 1>> z(steps);
    for (int k = 0; k < steps; ++k) {
      const double t = 0.1 * k;
      z[k] = Eigen::Matrix<T, 3, 1>(T(0.5 * t * t + 0.5 * rng.normal()), T(2.0 * t + 0.6 * rng.normal()),
                                    T(-t + 0.4 * rng.normal()));
    }
    const typename KF::State x0 = KF::State::Zero();
    const typename KF::Covariance P0 = KF::Covariance::Identity();
    microkf::FilterOptions o;
    o.sequential_update = variant == 1;
    if (variant == 2) o.covariance_form = microkf::CovarianceForm::short_form;
    rows.push_back(compare_linear_kf<T, 9, 3>("kf_n9_m3_p0", scalar, variant_name[variant], o, F, Q,
                                              H, R, z, x0, P0, seconds, rel));
  }
  // -- ekf_range ------------------------------------------------------------------------------
  for (int variant = 0; variant < 3; ++variant) {
    using EKF = microkf::ExtendedKalmanFilter<T, 4, 2>;
    const T dt = T(1);
    typename EKF::Transition F = EKF::Transition::Identity();
    F(0, 1) = dt;
    F(2, 3) = dt;
    typename EKF::ProcessNoise Q = EKF::ProcessNoise::Zero();
    Q(0, 0) = Q(2, 2) = T(6.25e-4);
    Q(0, 1) = Q(1, 0) = Q(2, 3) = Q(3, 2) = T(1.25e-3);
    Q(1, 1) = Q(3, 3) = T(2.5e-3);
    RangeSensor<T> sensor;
    sensor.R << T(0.25), T(0), T(0), T(7.615435494667714e-05);
    std::vector<Eigen::Matrix<T, 2, 1>> z(steps);
    for (int k = 0; k < steps; ++k) {
      const double px = 95.0 - 1.0 * k, py = 25.0 + 1.5 * k;
      z[k](0) = T(std::hypot(px, py) + 0.5 * rng.normal());
      z[k](1) = T(std::atan2(py, px) + 0.0087 * rng.normal());
    }
    typename EKF::State x0;
    x0 << T(95), T(0), T(25), T(0);
    typename EKF::Covariance P0 = EKF::Covariance::Zero();
    P0(0, 0) = P0(2, 2) = T(25);
    P0(1, 1) = P0(3, 3) = T(4);
    microkf::FilterOptions o;
    o.sequential_update = variant == 1;
    if (variant == 2) o.covariance_form = microkf::CovarianceForm::short_form;
    EKF mk(x0, P0, o);
    Textbook<T, 4> tb{x0, P0};
    auto run_mk = [&] {
      mk.reset(x0, P0);
      for (int k = 0; k < steps; ++k) {
        mk.predict(F, Q);
        mk.update(sensor, z[k]);
        sink = sink + double(mk.x()(0));
      }
    };
    auto run_tb = [&] {
      tb.x = x0;
      tb.P = P0;
      for (int k = 0; k < steps; ++k) {
        tb.predict(F, Q);
        const Eigen::Matrix<T, 2, 4> H = sensor.jacobian(tb.x);
        tb.template update_innovation<2>(H, sensor.R, (z[k] - sensor.h(tb.x)).eval());
        sink = sink + double(tb.x(0));
      }
    };
    rows.push_back(compare("ekf_range", scalar, variant_name[variant], run_mk, run_tb,
                           [&](double& d, double& s) { deviation(mk.x(), tb.x, d, s); }, seconds, rel));
  }
  // -- ekf_tilt -------------------------------------------------------------------------------
  for (int variant = 0; variant < 3; ++variant) {
    using EKF = microkf::ExtendedKalmanFilter<T, 2, 2, 1>;
    const T dt = T(1.0 / 26.0);
    typename EKF::Transition F;
    F << T(1), -dt, T(0), T(1);
    typename EKF::InputMatrix B;
    B << dt, T(0);
    typename EKF::ProcessNoise Q;
    Q << T(1.4792899408284028e-07), T(0), T(0), T(1e-08);
    TiltSensor<T> sensor;
    sensor.R << T(0.038468153689), T(0), T(0), T(0.038468153689);
    std::vector<Eigen::Matrix<T, 2, 1>> z(steps);
    std::vector<Eigen::Matrix<T, 1, 1>> u(steps);
    for (int k = 0; k < steps; ++k) {
      const double theta = 0.3 * std::sin(0.05 * k);
      u[k](0) = T(0.3 * 0.05 * 26.0 * std::cos(0.05 * k) + 0.01 + 0.002 * rng.normal());
      z[k](0) = T(9.80665 * std::sin(theta) + 0.2 * rng.normal());
      z[k](1) = T(9.80665 * std::cos(theta) + 0.2 * rng.normal());
    }
    const typename EKF::State x0 = EKF::State::Zero();
    typename EKF::Covariance P0;
    P0 << T(0.01), T(0), T(0), T(0.01);
    microkf::FilterOptions o;
    o.sequential_update = variant == 1;
    if (variant == 2) o.covariance_form = microkf::CovarianceForm::short_form;
    EKF mk(x0, P0, o);
    Textbook<T, 2> tb{x0, P0};
    auto run_mk = [&] {
      mk.reset(x0, P0);
      for (int k = 0; k < steps; ++k) {
        mk.predict(F, B, u[k], Q);
        mk.update(sensor, z[k]);
        sink = sink + double(mk.x()(0));
      }
    };
    auto run_tb = [&] {
      tb.x = x0;
      tb.P = P0;
      for (int k = 0; k < steps; ++k) {
        tb.predict(F, B, u[k], Q);
        const Eigen::Matrix<T, 2, 2> H = sensor.jacobian(tb.x);
        tb.template update_innovation<2>(H, sensor.R, (z[k] - sensor.h(tb.x)).eval());
        sink = sink + double(tb.x(0));
      }
    };
    rows.push_back(compare("ekf_tilt", scalar, variant_name[variant], run_mk, run_tb,
                           [&](double& d, double& s) { deviation(mk.x(), tb.x, d, s); }, seconds, rel));
  }
}

} // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.1;
  if (argc > 3) case_filter = argv[3];
  std::vector<Row> all, rows;
  bench_scalar<double>("double", seconds, 1e-6, all);
  bench_scalar<float>("float", seconds, 1e-2, all);
  for (const Row& r : all) {
    if (r.microkf_ns >= 0) rows.push_back(r);
  }
  std::printf("%-12s %-7s %-11s %12s %12s %8s\n", "case", "scalar", "microkf", "microkf_ns",
              "textbook_ns", "speedup");
  for (const Row& r : rows) {
    std::printf("%-12s %-7s %-11s %12.1f %12.1f %7.2fx\n", r.name.c_str(), r.scalar.c_str(),
                r.variant.c_str(), r.microkf_ns, r.textbook_ns, r.speedup);
  }
  if (argc > 2 && std::string(argv[2]) != "-") {
    std::FILE* f = std::fopen(argv[2], "w");
    if (f == nullptr) return 1;
    std::fprintf(f, "case,scalar,microkf_variant,microkf_ns,textbook_ns,speedup\n");
    for (const Row& r : rows) {
      std::fprintf(f, "%s,%s,%s,%.2f,%.2f,%.3f\n", r.name.c_str(), r.scalar.c_str(),
                   r.variant.c_str(), r.microkf_ns, r.textbook_ns, r.speedup);
    }
    std::fclose(f);
  }
  return 0;
}
