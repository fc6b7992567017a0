// Shared machinery of the libFuzzer harnesses (fuzz_<filter>.cpp): decoding arbitrary bytes
// into a model, its inputs and a measurement sequence, and the checks made after every step.
//
// Input layout (every read past the end yields zeros, so every byte string is a valid input):
//   byte 0       scalar (bits 0-1: double, float, q16_16, q1_31) and options (bit 2:
//                symmetrize off, bit 3: short-form covariance, bit 4: sequential update,
//                bit 5: chi-square gate on, bit 6: log-likelihood on)
//   then         x0, P0, the process (F, B, Q, nonlinearity), the two sensors (H, R, nonlinearity)
//   then         one byte per step: bits 0-1 the step (predict, update 1-row, update 2-row,
//                re-decode Q/R), followed by that step's u and dt, or z.
// A value is one tag byte and its payload: a "nice" number (16-bit mantissa times 2^e with e in
// [-24, 23]), an exact small dyadic, zero, one of the IEEE specials (NaN, +-Inf, largest,
// denormal; on fixed point the format's bounds), or raw bits (8 bytes for double, 4 for float
// and fixed point). A covariance is either L L^T of decoded L (positive semi-definite by
// construction, the "valid" case) or raw entries (anything: asymmetric, indefinite, NaN).
//
// Checks after every step (the reliability contract, status.hpp):
//  - a step that is not Status::ok leaves x and P bit-identical (memcmp);
//  - an ok step leaves x and P finite, and with symmetrize on (the default) P exactly
//    symmetric: the filters compute the lower triangle and mirror it. With symmetrize off they
//    evaluate the textbook products ((F P) F^T, (I - K H) P (I - K H)^T), whose two triangles
//    round differently and, under cancellation, by an amount bounded only by the size of the
//    intermediate products, not of P; and they read the upper triangles of P0, Q, R as given.
//    There symmetry is not checked (only finiteness, the diagonal and the no-change rule);
//  - while every covariance the filter has been given (P0, Q, R) was positive semi-definite,
//    an ok step leaves P's diagonal >= -(round-off) (variance_roundoff). A variance that round-off
//    drives slightly below zero (an ill-conditioned P, R << P) is a known weakness of the
//    filters' covariance updates, found by these harnesses and reported in
//    docs/reliability.md (finding F3); a larger one is a failure. Given an indefinite Q or
//    R the filters return ok with a negative variance (finding F2, documented once by
//    test_bad_input_*.cpp), so such inputs clear `valid` and the fuzzer looks for failures
//    beyond it. Not checked for the KF/EKF short form P - K H P, which filter_options.hpp
//    documents as able to lose definiteness by round-off, nor for the UKF's FilterPy 1.4.5
//    convention, whose second update before a predict reuses stale sigma points (documented
//    in unscented_kalman_filter.hpp), so that P - K S K^T need not stay definite;
//  - no undefined behaviour and no memory error: the harness runs under ASan and UBSan.
// A violated check calls __builtin_trap() after printing what failed, which libFuzzer reports
// as a crash and saves as an artifact.
#pragma once

#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/merwe_sigma_points.hpp>
#include <microkf/scalar/eigen.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/fixed_trig.hpp>
#include <microkf/scalar/math.hpp>
#include <microkf/scalar/traits.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <type_traits>

namespace fuzz {

using microkf::Status;

/// Sequential reader over the fuzzer's bytes; past the end it returns zeros.
class Bytes {
public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(u16()) | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() { return static_cast<std::uint64_t>(u32()) | (static_cast<std::uint64_t>(u32()) << 32); }
  bool empty() const { return pos_ >= size_; }

private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// T(v) without leaving the overflow flag raised (decoding is not a filter step).
template <class T>
T quiet(double v) {
  const bool raised = microkf::overflow_flag();
  const T t(v);
  microkf::set_overflow_flag(raised);
  return t;
}

/// One decoded value (see the layout above).
template <class T>
T value(Bytes& in) {
  const std::uint8_t tag = in.byte();
  switch (tag & 7u) {
    case 0:
    case 1:
    case 2: {  // nice: (mantissa / 2^15) * 2^e, e in [-24, 23]
      const double mant = static_cast<double>(static_cast<std::int16_t>(in.u16())) / 32768.0;
      const int e = static_cast<int>(tag >> 3) + 8 * static_cast<int>(tag & 7u) - 24;
      return quiet<T>(std::ldexp(mant, e));
    }
    case 3:  // small dyadic k / 8, k in [-16, 15]
      return quiet<T>(static_cast<double>(static_cast<int>(tag >> 3) - 16) / 8.0);
    case 4:
      return T(0);
    case 5: {  // specials
      if constexpr (microkf::is_fixed_point_v<T>) {
        switch ((tag >> 3) & 3u) {
          case 0: return T::max();
          case 1: return T::lowest();
          case 2: return T::epsilon();
          default: return T(0) - T::epsilon();
        }
      } else {
        switch ((tag >> 3) & 7u) {
          case 0: return std::numeric_limits<T>::quiet_NaN();
          case 1: return std::numeric_limits<T>::infinity();
          case 2: return -std::numeric_limits<T>::infinity();
          case 3: return std::numeric_limits<T>::max();
          case 4: return std::numeric_limits<T>::lowest();
          case 5: return std::numeric_limits<T>::denorm_min();
          case 6: return std::numeric_limits<T>::min();
          default: return std::numeric_limits<T>::epsilon();
        }
      }
    }
    default: {  // raw bits
      if constexpr (microkf::is_fixed_point_v<T>) {
        return T::from_raw(static_cast<std::int32_t>(in.u32()));
      } else if constexpr (std::is_same_v<T, float>) {
        const std::uint32_t bits = in.u32();
        float f;
        std::memcpy(&f, &bits, sizeof f);
        return f;
      } else {
        const std::uint64_t bits = in.u64();
        double d;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
    }
  }
}

template <class T, int R, int C>
Eigen::Matrix<T, R, C> matrix(Bytes& in) {
  Eigen::Matrix<T, R, C> m;
  for (int j = 0; j < C; ++j)
    for (int i = 0; i < R; ++i) m(i, j) = value<T>(in);
  return m;
}

/// A covariance: L L^T (computed in double from decoded L, then rounded: symmetric, and
/// positive semi-definite up to that rounding) or raw entries. `valid` is cleared for raw.
template <class T, int N>
Eigen::Matrix<T, N, N> covariance(Bytes& in, bool& valid) {
  const std::uint8_t mode = in.byte();
  if ((mode & 3u) == 3u) {
    valid = false;
    return matrix<T, N, N>(in);
  }
  Eigen::Matrix<double, N, N> l = Eigen::Matrix<double, N, N>::Zero();
  for (int j = 0; j < N; ++j)
    for (int i = j; i < N; ++i) {
      const double v = microkf::to_double(value<T>(in));
      l(i, j) = std::isfinite(v) ? v : 0.0;
    }
  const Eigen::Matrix<double, N, N> a = l * l.transpose();
  Eigen::Matrix<T, N, N> m;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) m(i, j) = quiet<T>(a(i, j));
  // Rounded to T, L L^T can turn indefinite (a float product rounding a tiny pivot away, or
  // fixed-point saturation). Keep `valid` only for matrices whose diagonal survived and whose
  // 2x2 minors are non-negative in double (N <= 2 here, so that is the whole test).
  bool psd = true;
  for (int i = 0; i < N; ++i) psd = psd && microkf::to_double(m(i, i)) >= 0.0;
  if constexpr (N == 2) {
    const double det = microkf::to_double(m(0, 0)) * microkf::to_double(m(1, 1)) -
                       microkf::to_double(m(1, 0)) * microkf::to_double(m(0, 1));
    psd = psd && det >= 0.0;
  }
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) psd = psd && std::isfinite(microkf::to_double(m(i, j)));
  if (!psd) valid = false;
  return m;
}

// ---- the models ---------------------------------------------------------------------------------

/// x_k = F x + B u + a [sin(x_1), 0]^T (a = 0: linear). Jacobian F + [[0, a cos(x_1)], [0, 0]].
template <class T>
struct Process {
  Eigen::Matrix<T, 2, 2> F, Q;
  Eigen::Matrix<T, 2, 1> B;
  T a = T(0);
  Eigen::Matrix<T, 2, 1> f(const Eigen::Matrix<T, 2, 1>& x, const Eigen::Matrix<T, 1, 1>& u,
                           const T&) const {
    using std::sin;
    Eigen::Matrix<T, 2, 1> out = F * x;
    out += B * u;
    if (!(a == T(0))) out(0) = out(0) + a * sin(x(1));
    return out;
  }
  Eigen::Matrix<T, 2, 2> jacobian(const Eigen::Matrix<T, 2, 1>& x, const Eigen::Matrix<T, 1, 1>&,
                                  const T&) const {
    using std::cos;
    Eigen::Matrix<T, 2, 2> j = F;
    if (!(a == T(0))) j(0, 1) = j(0, 1) + a * cos(x(1));
    return j;
  }
  Eigen::Matrix<T, 2, 2> noise(const T&) const { return Q; }
};

/// z = H x + a [cos(x_0), ...]^T on the first row (a = 0: linear).
template <class T, int Rows>
struct Sensor {
  static constexpr int rows = Rows;
  Eigen::Matrix<T, Rows, 2> H;
  Eigen::Matrix<T, Rows, Rows> R;
  T a = T(0);
  Eigen::Matrix<T, Rows, 1> h(const Eigen::Matrix<T, 2, 1>& x) const {
    using std::cos;
    Eigen::Matrix<T, Rows, 1> z = H * x;
    if (!(a == T(0))) z(0) = z(0) + a * cos(x(0));
    return z;
  }
  Eigen::Matrix<T, Rows, 2> jacobian(const Eigen::Matrix<T, 2, 1>& x) const {
    using std::sin;
    Eigen::Matrix<T, Rows, 2> j = H;
    if (!(a == T(0))) j(0, 0) = j(0, 0) - a * sin(x(0));
    return j;
  }
  Eigen::Matrix<T, Rows, Rows> noise() const { return R; }
};

/// Everything decoded before the steps.
template <class T>
struct Setup {
  microkf::FilterOptions options;
  Eigen::Matrix<T, 2, 1> x0;
  Eigen::Matrix<T, 2, 2> P0;
  Process<T> process;
  Sensor<T, 1> s1;
  Sensor<T, 2> s2;
  bool valid = true;  ///< every covariance so far positive semi-definite
};

template <class T>
Setup<T> decode_setup(std::uint8_t head, Bytes& in) {
  Setup<T> s;
  s.options.symmetrize = (head & 4u) == 0;
  s.options.covariance_form =
      (head & 8u) ? microkf::CovarianceForm::short_form : microkf::CovarianceForm::joseph;
  s.options.sequential_update = (head & 16u) != 0;
  s.options.gate_threshold = (head & 32u) ? 0.5 + in.byte() / 8.0 : 0.0;
  s.options.compute_log_likelihood = (head & 64u) != 0;
  s.x0 = matrix<T, 2, 1>(in);
  s.P0 = covariance<T, 2>(in, s.valid);
  s.process.F = matrix<T, 2, 2>(in);
  s.process.B = matrix<T, 2, 1>(in);
  s.process.Q = covariance<T, 2>(in, s.valid);
  s.process.a = (in.byte() & 1u) ? value<T>(in) : T(0);
  s.s1.H = matrix<T, 1, 2>(in);
  s.s1.R = covariance<T, 1>(in, s.valid);
  s.s1.a = (in.byte() & 1u) ? value<T>(in) : T(0);
  s.s2.H = matrix<T, 2, 2>(in);
  s.s2.R = covariance<T, 2>(in, s.valid);
  s.s2.a = (in.byte() & 1u) ? value<T>(in) : T(0);
  return s;
}

// ---- the checks ---------------------------------------------------------------------------------

[[noreturn]] inline void fail(const char* what, const char* step, Status s) {
  std::fprintf(stderr, "fuzz check failed: %s after %s (status %s)\n", what, step,
               microkf::to_string(s));
  __builtin_trap();
}

template <class T>
struct Snapshot {
  Eigen::Matrix<T, 2, 1> x;
  Eigen::Matrix<T, 2, 2> P;
};

/// How far below zero round-off alone can take a variance in one step. Floating point:
/// 16 rounding units of max|P_ij| (the updates subtract terms of that size) plus of
/// max|x_i| sqrt(max|P_ij|) (the UKF's sigma-point residuals chi - x carry an absolute error of
/// the size of x, which enters the covariances multiplied by the spread). Fixed point: 64 lsb
/// (products round to 1/2 lsb absolute, whatever their size).
template <class T>
double variance_roundoff(const Snapshot<T>& before, const Eigen::Matrix<T, 2, 2>& after) {
  if constexpr (microkf::is_fixed_point_v<T>) {
    (void)before;
    (void)after;
    return 64.0 * microkf::ScalarTraits<T>::resolution();
  } else {
    double p = 0, x = 0;
    for (int j = 0; j < 2; ++j) {
      x = std::max(x, std::abs(static_cast<double>(before.x(j))));
      for (int i = 0; i < 2; ++i)
        p = std::max({p, std::abs(static_cast<double>(before.P(i, j))),
                      std::abs(static_cast<double>(after(i, j)))});
    }
    return 16.0 * static_cast<double>(std::numeric_limits<T>::epsilon()) * (p + x * std::sqrt(p));
  }
}

/// Prints x and P before and after the step (for the triage of a finding).
template <class T>
void dump(const Snapshot<T>& before, const Eigen::Matrix<T, 2, 1>& x, const Eigen::Matrix<T, 2, 2>& P) {
  using microkf::to_double;
  std::fprintf(stderr, "x before [%.17g %.17g] after [%.17g %.17g]\n", to_double(before.x(0)),
               to_double(before.x(1)), to_double(x(0)), to_double(x(1)));
  std::fprintf(stderr, "P before [%.17g %.17g; %.17g %.17g]\n", to_double(before.P(0, 0)),
               to_double(before.P(0, 1)), to_double(before.P(1, 0)), to_double(before.P(1, 1)));
  std::fprintf(stderr, "P after  [%.17g %.17g; %.17g %.17g]\n", to_double(P(0, 0)), to_double(P(0, 1)),
               to_double(P(1, 0)), to_double(P(1, 1)));
}

/// The checks of the file comment after one step of a filter with x() and P().
template <class Filter, class T = typename Filter::Scalar>
void check_step(const Filter& f, const Snapshot<T>& before, Status s, const char* step,
                const microkf::FilterOptions& o, bool check_variance) {
  const auto& x = f.x();
  const auto& P = f.P();
  const auto bad = [&](const char* what) {
    dump(before, x, P);
    fail(what, step, s);
  };
  if (s != Status::ok) {
    if (std::memcmp(before.x.data(), x.data(), sizeof(T) * 2) != 0 ||
        std::memcmp(before.P.data(), P.data(), sizeof(T) * 4) != 0)
      bad("failed step changed x or P");
    return;
  }
  for (int i = 0; i < 2; ++i) {
    if (!microkf::ScalarTraits<T>::is_finite(x(i))) bad("x not finite");
    for (int j = 0; j < 2; ++j)
      if (!microkf::ScalarTraits<T>::is_finite(P(i, j))) bad("P not finite");
  }
  if (o.symmetrize && std::memcmp(&P(0, 1), &P(1, 0), sizeof(T)) != 0) bad("P not exactly symmetric");
  if (check_variance) {
    const double floor = -variance_roundoff(before, P);
    for (int i = 0; i < 2; ++i)
      if (microkf::to_double(P(i, i)) < floor) bad("negative variance beyond round-off from valid covariances");
  }
}

template <class Filter>
Snapshot<typename Filter::Scalar> snapshot(const Filter& f) {
  return {f.x(), f.P()};
}

/// Bounded run length: a long input cannot make one execution slow.
inline constexpr int max_steps = 64;

/// The driver every harness shares. Adapter<T>: make(setup), predict(filter, setup, u, dt),
/// update(filter, sensor, z), variance_checked(setup) (does the filter, so configured, promise
/// a positive semi-definite P?).
template <template <class> class Adapter, class T>
void drive(std::uint8_t head, Bytes& in) {
  Setup<T> s = decode_setup<T>(head, in);
  auto f = Adapter<T>::make(s);
  for (int k = 0; k < max_steps && !in.empty(); ++k) {
    const std::uint8_t op = in.byte();
    const auto before = snapshot(f);
    switch (op & 3u) {
      case 0: {
        Eigen::Matrix<T, 1, 1> u;
        u(0) = value<T>(in);
        const T dt = (op & 4u) ? value<T>(in) : T(0.5);
        const Status st = Adapter<T>::predict(f, s, u, dt);
        check_step(f, before, st, "predict", s.options, s.valid && Adapter<T>::variance_checked(s));
        break;
      }
      case 1: {
        Eigen::Matrix<T, 1, 1> z;
        z(0) = value<T>(in);
        const Status st = Adapter<T>::update(f, s.s1, z).status;
        check_step(f, before, st, "update (1 row)", s.options, s.valid && Adapter<T>::variance_checked(s));
        break;
      }
      case 2: {
        const Eigen::Matrix<T, 2, 1> z = matrix<T, 2, 1>(in);
        const Status st = Adapter<T>::update(f, s.s2, z).status;
        check_step(f, before, st, "update (2 rows)", s.options, s.valid && Adapter<T>::variance_checked(s));
        break;
      }
      default: {  // time-varying noise: new Q or R
        if (op & 4u) s.process.Q = covariance<T, 2>(in, s.valid);
        else if (op & 8u) s.s1.R = covariance<T, 1>(in, s.valid);
        else s.s2.R = covariance<T, 2>(in, s.valid);
        break;
      }
    }
  }
}

/// Entry point body: the first byte picks the scalar.
template <template <class> class Adapter>
int run(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const std::uint8_t head = in.byte();
  switch (head & 3u) {
    case 0: drive<Adapter, double>(head, in); break;
    case 1: drive<Adapter, float>(head, in); break;
    case 2: drive<Adapter, microkf::q16_16>(head, in); break;
    default: drive<Adapter, microkf::q1_31>(head, in); break;
  }
  return 0;
}

} // namespace fuzz
