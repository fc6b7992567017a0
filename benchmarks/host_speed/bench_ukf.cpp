// Host speed of the unscented filter: ns per predict + update, microkf against a plain textbook
// Eigen UKF written here, in the same run, on the range-bearing case (n = 4, m = 2, p = 0) and
// the tilt case (n = 2, m = 2, p = 1), in double and float.
//
// Both implementations run the same algorithm (Merwe scaled points from a Cholesky factor,
// unscented predict, re-draw from the prior, unscented update, P - K S K^T), so the ratio
// measures implementation, not algorithm. The textbook version is what one writes from van der
// Merwe's Algorithm 6 with Eigen: LLT for the square root, X * Wm for the means,
// Y diag(Wc) Y^T for the covariances, S.inverse() for the gain.
//
// Method (thread CPU time, so a loaded machine perturbs it less): each case replays a fixed 64-step sequence (filter re-initialised every sequence) for
// about 0.5 s per implementation, in 15 alternating rounds (microkf, textbook, microkf, ...);
// the fastest round of each is reported (the least disturbed by the machine). Results of every step feed a checksum printed at the end, so nothing is optimised
// away, and both implementations must agree on it to 1e-6 relative.
//
// Usage: bench_ukf [seconds per case and implementation, default 0.5]
#include <microkf/unscented_kalman_filter.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include <time.h>  // clock_gettime (POSIX): this benchmark runs on hosts only
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

// ---- the two models, for any floating scalar ------------------------------------------------

template <class T>
struct RangeProcess {
  using State = Eigen::Matrix<T, 4, 1>;
  Eigen::Matrix<T, 4, 4> q;
  State f(const State& x, const Eigen::Matrix<T, 0, 1>&, const T& dt) const {
    return State(x(0) + dt * x(1), x(1), x(2) + dt * x(3), x(3));
  }
  Eigen::Matrix<T, 4, 4> noise(const T&) const { return q; }
};

template <class T>
struct RangeSensor {
  static constexpr int rows = 2;
  Eigen::Matrix<T, 2, 2> r;
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 4, 1>& x) const {
    return Eigen::Matrix<T, 2, 1>(std::sqrt(x(0) * x(0) + x(2) * x(2)), std::atan2(x(2), x(0)));
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }
};

template <class T>
struct TiltProcess {
  using State = Eigen::Matrix<T, 2, 1>;
  Eigen::Matrix<T, 2, 2> q;
  State f(const State& x, const Eigen::Matrix<T, 1, 1>& u, const T& dt) const {
    return State(x(0) + dt * (u(0) - x(1)), x(1));
  }
  Eigen::Matrix<T, 2, 2> noise(const T&) const { return q; }
};

template <class T>
struct TiltSensor {
  static constexpr int rows = 2;
  T g;
  Eigen::Matrix<T, 2, 2> r;
  Eigen::Matrix<T, 2, 1> h(const Eigen::Matrix<T, 2, 1>& x) const {
    return Eigen::Matrix<T, 2, 1>(g * std::sin(x(0)), g * std::cos(x(0)));
  }
  Eigen::Matrix<T, 2, 2> noise() const { return r; }
};

// ---- the textbook UKF ---------------------------------------------------------------------------

template <class T, int N, int P>
class TextbookUkf {
public:
  static constexpr int C = 2 * N + 1;
  using Vec = Eigen::Matrix<T, N, 1>;
  using Mat = Eigen::Matrix<T, N, N>;
  using Points = Eigen::Matrix<T, N, C>;

  TextbookUkf(const Vec& x0, const Mat& P0, double alpha, double beta, double kappa) : x(x0), Pm(P0) {
    const double lambda = alpha * alpha * (N + kappa) - N;
    c = T(N + lambda);
    wm.setConstant(T(0.5 / (N + lambda)));
    wc = wm;
    wm(0) = T(lambda / (N + lambda));
    wc(0) = T(lambda / (N + lambda) + (1 - alpha * alpha + beta));
  }

  Points sigma_points() const {
    const Mat L = Eigen::LLT<Mat>(c * Pm).matrixL();
    Points X;
    X.col(0) = x;
    for (int k = 0; k < N; ++k) {
      X.col(1 + k) = x + L.col(k);
      X.col(1 + N + k) = x - L.col(k);
    }
    return X;
  }

  template <class Process>
  void predict(const Process& f, const Eigen::Matrix<T, P, 1>& u, T dt) {
    const Points X = sigma_points();
    Points Xf;
    for (int i = 0; i < C; ++i) Xf.col(i) = f.f(X.col(i), u, dt);
    x = Xf * wm;
    const Points Y = Xf.colwise() - x;
    Pm = Y * wc.asDiagonal() * Y.transpose() + f.noise(dt);
  }

  template <class Sensor>
  void update(const Sensor& h, const Eigen::Matrix<T, Sensor::rows, 1>& z) {
    constexpr int M = Sensor::rows;
    const Points X = sigma_points();  // re-drawn from the prior, as the microkf default
    Eigen::Matrix<T, M, C> Z;
    for (int i = 0; i < C; ++i) Z.col(i) = h.h(X.col(i));
    const Eigen::Matrix<T, M, 1> zp = Z * wm;
    const Eigen::Matrix<T, M, C> dZ = Z.colwise() - zp;
    const Points dX = X.colwise() - x;
    const Eigen::Matrix<T, M, M> S = dZ * wc.asDiagonal() * dZ.transpose() + h.noise();
    const Eigen::Matrix<T, N, M> Pxz = dX * wc.asDiagonal() * dZ.transpose();
    const Eigen::Matrix<T, N, M> K = Pxz * S.inverse();
    x += K * (z - zp);
    Pm -= K * S * K.transpose();
  }

  Vec x;
  Mat Pm;
  T c;
  Eigen::Matrix<T, C, 1> wm, wc;
};

// ---- timing -------------------------------------------------------------------------------------

volatile double g_sink = 0;

struct Timing {
  double a_ns, b_ns;
};

/// CPU time of this thread in seconds: time spent descheduled on a loaded machine does not count
/// (on an idle machine it equals wall-clock time).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// ns per step of two sequence runners, measured alternately (a, b, a, b, ...) so that a change
/// of machine load hits both alike; the fastest of `rounds` rounds of each is kept.
template <class A, class B>
Timing ns_per_step(A&& run_a, B&& run_b, int steps_per_sequence, double seconds) {
  constexpr int rounds = 15;
  const double slice = seconds / rounds;
  auto calibrate = [&](auto& run) {
    long reps = 1;
    for (;;) {
      const double t0 = cpu_seconds();
      for (long r = 0; r < reps; ++r) g_sink = g_sink + run();
      const double dt = cpu_seconds() - t0;
      if (dt > slice / 8) return static_cast<long>(reps * slice / dt) + 1;
      reps *= 4;
    }
  };
  const long ra = calibrate(run_a), rb = calibrate(run_b);
  auto time = [&](auto& run, long reps) {
    const double t0 = cpu_seconds();
    for (long r = 0; r < reps; ++r) g_sink = g_sink + run();
    const double dt = cpu_seconds() - t0;
    return dt * 1e9 / (static_cast<double>(reps) * steps_per_sequence);
  };
  Timing t{1e300, 1e300};
  for (int round = 0; round < rounds; ++round) {
    t.a_ns = std::min(t.a_ns, time(run_a, ra));
    t.b_ns = std::min(t.b_ns, time(run_b, rb));
  }
  return t;
}

constexpr int kSteps = 64;

template <class T>
struct RangeCase {
  Eigen::Matrix<T, 4, 1> x0;
  Eigen::Matrix<T, 4, 4> P0;
  RangeProcess<T> process;
  RangeSensor<T> sensor;
  std::vector<Eigen::Matrix<T, 2, 1>> z;
  static constexpr double alpha = 0.1, beta = 2.0, kappa = -1.0;

  RangeCase() {
    x0 << T(95), T(0), T(25), T(0);
    P0 = Eigen::Matrix<T, 4, 1>(T(25), T(4), T(25), T(4)).asDiagonal();
    const double q[2][2] = {{0.000625, 0.00125}, {0.00125, 0.0025}};
    process.q.setZero();
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) process.q(2 * b + i, 2 * b + j) = T(q[i][j]);
    sensor.r << T(0.25), T(0), T(0), T(7.615435494667714e-05);
    double px = 99, vx = -1, py = 21.5, vy = 1.5;  // a constant-velocity target, noise-free z
    for (int k = 0; k < kSteps; ++k) {
      px += vx;
      py += vy;
      z.emplace_back(T(std::hypot(px, py) + 0.3 * std::sin(1.7 * k)), T(std::atan2(py, px) + 0.005 * std::cos(2.3 * k)));
    }
  }
};

template <class T>
struct TiltCase {
  Eigen::Matrix<T, 2, 1> x0 = Eigen::Matrix<T, 2, 1>::Zero();
  Eigen::Matrix<T, 2, 2> P0;
  TiltProcess<T> process;
  TiltSensor<T> sensor;
  std::vector<Eigen::Matrix<T, 1, 1>> u;
  std::vector<Eigen::Matrix<T, 2, 1>> z;
  T dt = T(1.0 / 26.0);
  static constexpr double alpha = 0.1, beta = 2.0, kappa = 1.0;

  TiltCase() {
    P0 << T(0.01), T(0), T(0), T(0.01);
    process.q << T(1.4792899408284028e-07), T(0), T(0), T(1e-08);
    sensor.g = T(9.80665);
    sensor.r << T(0.038468153689), T(0), T(0), T(0.038468153689);
    double theta = 0, bias = 0.05;
    for (int k = 0; k < kSteps; ++k) {
      const double rate = 0.8 * std::cos(0.2 * k);
      theta += (1.0 / 26.0) * rate;
      u.emplace_back(T(rate + bias + 0.01 * std::sin(3.1 * k)));
      z.emplace_back(T(9.80665 * std::sin(theta) + 0.1 * std::sin(1.3 * k)),
                     T(9.80665 * std::cos(theta) + 0.1 * std::cos(0.7 * k)));
    }
  }
};

template <class T>
void bench_range(const char* type, double seconds) {
  const RangeCase<T> c;
  using Ukf = microkf::UnscentedKalmanFilter<T, 4, 2>;
  const microkf::MerweSigmaPoints<T> points{c.alpha, c.beta, c.kappa};
  const Eigen::Matrix<T, 0, 1> none;
  const T dt(1);
  auto mk = [&] {
    Ukf f(c.x0, c.P0, points);
    for (int k = 0; k < kSteps; ++k) {
      f.predict(c.process, none, dt);
      f.update(c.sensor, c.z[k]);
    }
    return static_cast<double>(f.x()(0));
  };
  auto tb = [&] {
    TextbookUkf<T, 4, 0> f(c.x0, c.P0, c.alpha, c.beta, c.kappa);
    for (int k = 0; k < kSteps; ++k) {
      f.predict(c.process, none, dt);
      f.update(c.sensor, c.z[k]);
    }
    return static_cast<double>(f.x(0));
  };
  const double a = mk(), b = tb();
  const Timing t = ns_per_step(mk, tb, kSteps, seconds);
  const double t_mk = t.a_ns, t_tb = t.b_ns;
  std::printf("ukf range  n=4 m=2 p=0 %-6s microkf %8.1f ns  textbook %8.1f ns  ratio %.2fx  (x0 %.9g / %.9g)\n",
              type, t_mk, t_tb, t_tb / t_mk, a, b);
  if (std::abs(a - b) > 1e-6 * std::abs(b) + (sizeof(T) == 4 ? 1e-2 : 0.0)) std::printf("  RESULTS DIFFER\n");
}

template <class T>
void bench_tilt(const char* type, double seconds) {
  const TiltCase<T> c;
  using Ukf = microkf::UnscentedKalmanFilter<T, 2, 2, 1>;
  const microkf::MerweSigmaPoints<T> points{c.alpha, c.beta, c.kappa};
  auto mk = [&] {
    Ukf f(c.x0, c.P0, points);
    for (int k = 0; k < kSteps; ++k) {
      f.predict(c.process, c.u[k], c.dt);
      f.update(c.sensor, c.z[k]);
    }
    return static_cast<double>(f.x()(0));
  };
  auto tb = [&] {
    TextbookUkf<T, 2, 1> f(c.x0, c.P0, c.alpha, c.beta, c.kappa);
    for (int k = 0; k < kSteps; ++k) {
      f.predict(c.process, c.u[k], c.dt);
      f.update(c.sensor, c.z[k]);
    }
    return static_cast<double>(f.x(0));
  };
  const double a = mk(), b = tb();
  const Timing t = ns_per_step(mk, tb, kSteps, seconds);
  const double t_mk = t.a_ns, t_tb = t.b_ns;
  std::printf("ukf tilt   n=2 m=2 p=1 %-6s microkf %8.1f ns  textbook %8.1f ns  ratio %.2fx  (theta %.9g / %.9g)\n",
              type, t_mk, t_tb, t_tb / t_mk, a, b);
  if (std::abs(a - b) > 1e-6 * std::abs(b) + (sizeof(T) == 4 ? 1e-4 : 0.0)) std::printf("  RESULTS DIFFER\n");
}

} // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 0.5;
  std::printf("ns per predict + update (fastest of 15 alternating rounds); ratio = textbook / microkf\n");
  bench_range<double>("double", seconds);
  bench_range<float>("float", seconds);
  bench_tilt<double>("double", seconds);
  bench_tilt<float>("float", seconds);
  std::printf("(checksum %g)\n", static_cast<double>(g_sink));
  return 0;
}
