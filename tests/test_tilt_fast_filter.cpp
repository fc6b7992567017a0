// The structure-aware tilt EKF (examples/tilt/tilt_fast_filter.hpp) against the library EKF it
// restructures (TiltRunner<FilterKind::ekf, T>), its fixed-point kernels against the library's
// operators, the integer input conversion against the double pipeline, and its status rules.
//
// Inputs: the shipped BROAD recording (first 100 s) as an LSM6DS3 at 26 Hz delivers it (window
// means quantised to the sensor's LSB, as benchmarks/cortex_m0/imu_samples.py makes the
// emulator's input), and a synthetic run with out-of-plane tilt, linear accelerations and a
// gyro bias that also exercises the clipped branch of eq. (1).
#include "tilt_csv.hpp"
#include "tilt_fast_filter.hpp"
#include "tilt_fast_input.hpp"
#include "tilt_input.hpp"
#include "tilt_runner.hpp"

#include <microkf/scalar/fixed.hpp>

#include <microkf_test/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using tilt::kPi;
using q16 = microkf::q16_16;

namespace {

constexpr double kRate = 26.0;
constexpr double kDt = 1.0 / kRate;
constexpr double kGyroLsb = 17.50e-3 * kPi / 180.0;  // rad/s per LSB (+-500 dps)
constexpr double kAccelLsb = 0.122e-3 * 9.80665;      // m/s^2 per LSB (+-4 g)
constexpr double kDeg = 180.0 / kPi;

struct Raw {
  std::int16_t gyro[3];
  std::int16_t accel[3];
};

std::int16_t lsb(double v, double per_lsb) {
  const double r = std::floor(v / per_lsb + 0.5);
  return static_cast<std::int16_t>(std::max(-32768.0, std::min(32767.0, r)));
}

/// The recording at 26 Hz in sensor LSB (the emulator benchmark's input).
std::vector<Raw> recording_samples() {
  tilt::Recording rec;
  std::string error;
  REQUIRE(tilt::read_recording(std::string(TILT_DATA_DIR) + "/02_undisturbed_slow_rotation_B.csv",
                               rec, error));
  std::vector<Raw> out;
  double sum[6] = {0, 0, 0, 0, 0, 0};
  int count = 0;
  long index = 0;
  auto finish = [&]() {
    Raw r{};
    for (int i = 0; i < 3; ++i) r.gyro[i] = lsb(sum[i] / count, kGyroLsb);
    for (int i = 0; i < 3; ++i) r.accel[i] = lsb(sum[3 + i] / count, kAccelLsb);
    out.push_back(r);
  };
  for (std::size_t i = 0; i < rec.size() && rec.t[i] < 100.0; ++i) {
    while (rec.t[i] >= (index + 1) / kRate) {
      if (count) finish();
      std::fill(sum, sum + 6, 0.0);
      count = 0;
      ++index;
    }
    const double v[6] = {rec.gyr_x[i], rec.gyr_y[i], rec.gyr_z[i], rec.acc_x[i], rec.acc_y[i], rec.acc_z[i]};
    if (std::any_of(v, v + 6, [](double x) { return std::isnan(x); })) continue;
    for (int k = 0; k < 6; ++k) sum[k] += v[k];
    ++count;
  }
  return out;
}

/// 100 s of synthetic motion: in-plane angle swinging by +-60 deg, out-of-plane tilt up to 40 deg
/// (tan(phi) beyond the 30 deg clip), linear acceleration bursts, a 1.5 deg/s gyro bias, white
/// noise on every axis (fixed-seed generator).
std::vector<Raw> synthetic_samples(int count = 2600, std::uint64_t seed = 0x9E3779B97F4A7C15u) {
  std::uint64_t state = seed;
  auto uniform = [&state]() {
    state = state * 6364136223846793005u + 1442695040888963407u;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  auto normal = [&]() {
    const double u1 = uniform() + 1e-300, u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  };
  std::vector<Raw> out;
  const double g = 9.80665;
  for (int k = 0; k < count; ++k) {
    const double t = k * kDt;
    const double th = 1.05 * std::sin(0.35 * t) + 0.3 * std::sin(1.9 * t);
    const double dth = 1.05 * 0.35 * std::cos(0.35 * t) + 0.3 * 1.9 * std::cos(1.9 * t);
    const double phi = 0.7 * std::sin(0.05 * t);
    const double burst = (std::fmod(t, 20.0) > 12.0 && std::fmod(t, 20.0) < 13.5) ? 3.0 : 0.0;
    Raw r{};
    r.gyro[0] = lsb(dth + 0.026 + 0.004 * normal(), kGyroLsb);
    r.gyro[1] = lsb(0.2 * std::sin(0.7 * t) + 0.004 * normal(), kGyroLsb);
    r.gyro[2] = lsb(0.15 * std::cos(0.4 * t) + 0.004 * normal(), kGyroLsb);
    r.accel[0] = lsb(g * std::sin(phi) + 0.04 * normal(), kAccelLsb);
    r.accel[1] = lsb(g * std::cos(phi) * std::sin(th) + burst + 0.04 * normal(), kAccelLsb);
    r.accel[2] = lsb(g * std::cos(phi) * std::cos(th) + 0.04 * normal(), kAccelLsb);
    out.push_back(r);
  }
  return out;
}

template <class Real>
tilt::ImuSample<Real> si(const Raw& r) {
  tilt::ImuSample<Real> s;
  s.gyr_x = Real(r.gyro[0] * kGyroLsb);
  s.gyr_y = Real(r.gyro[1] * kGyroLsb);
  s.gyr_z = Real(r.gyro[2] * kGyroLsb);
  s.acc_x = Real(r.accel[0] * kAccelLsb);
  s.acc_y = Real(r.accel[1] * kAccelLsb);
  s.acc_z = Real(r.accel[2] * kAccelLsb);
  return s;
}

double wrapped(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

/// The filter state in SI units (rad, rad/s, rad^2, rad^2/s, rad^2/s^2).
struct SiState {
  double theta, bias, p00, p01, p11;
};

template <class T>
SiState state_of(const tilt::FastTiltFilter<T>& f) {
  const tilt::Units& u = f.config().units;
  const double c = u.cov_scale;
  return {microkf::to_double(f.angle()) * u.angle, microkf::to_double(f.bias()) * u.bias,
          microkf::to_double(f.p00()) * u.angle * u.angle / c,
          microkf::to_double(f.p01()) * u.angle * u.bias / c,
          microkf::to_double(f.p11()) * u.bias * u.bias / c};
}

template <class Runner>
SiState state_of_runner(const Runner& r) {
  const tilt::Units& u = r.units();
  const double c = u.cov_scale;
  const auto& x = r.filter().x();
  const auto& P = r.filter().P();
  return {microkf::to_double(x(0)) * u.angle, microkf::to_double(x(1)) * u.bias,
          microkf::to_double(P(0, 0)) * u.angle * u.angle / c,
          microkf::to_double(P(0, 1)) * u.angle * u.bias / c,
          microkf::to_double(P(1, 1)) * u.bias * u.bias / c};
}

/// Largest differences over a run, after the first `settle` steps for `late`.
struct Difference {
  double theta = 0, bias = 0, p00 = 0, p01 = 0, p11 = 0;  // p: relative to sqrt(Pii Pjj)
  void add(const SiState& a, const SiState& b) {
    theta = std::max(theta, std::fabs(wrapped(a.theta - b.theta)));
    bias = std::max(bias, std::fabs(a.bias - b.bias));
    p00 = std::max(p00, std::fabs(a.p00 - b.p00) / b.p00);
    p01 = std::max(p01, std::fabs(a.p01 - b.p01) / std::sqrt(b.p00 * b.p11));
    p11 = std::max(p11, std::fabs(a.p11 - b.p11) / b.p11);
  }
};

/// Runs the library EKF (double) and a fast filter side by side; returns the differences.
template <class T, class Feed>
Difference compare_with_library(const std::vector<Raw>& samples, Feed feed) {
  const tilt::TiltParams p{};
  tilt::TiltRunner<tilt::FilterKind::ekf, double, double> reference(p, kDt);
  const auto config = tilt::make_fast_tilt_config<T>(p, kDt);
  tilt::FastTiltFilter<T> fast(config);
  Difference d;
  for (const Raw& r : samples) {
    REQUIRE(reference.step(si<double>(r), kDt) == microkf::Status::ok);
    REQUIRE(fast.step(feed(r, fast)) == microkf::Status::ok);
    d.add(state_of(fast), state_of_runner(reference));
  }
  return d;
}

tilt::FastTiltInput<double> double_input(const Raw& r, const tilt::FastTiltFilter<double>& f) {
  const tilt::TiltParams p{};
  return tilt::fast_tilt_input<double>(tilt::make_step_input(si<double>(r), kDt, p), p,
                                       tilt::FastTiltInputScales<double>::make(f.config()));
}

tilt::FastTiltInput<float> float_input(const Raw& r, const tilt::FastTiltFilter<float>& f) {
  const tilt::TiltParams p{};
  return tilt::fast_tilt_input<float>(tilt::make_step_input(si<float>(r), float(kDt), p), p,
                                      tilt::FastTiltInputScales<float>::make(f.config()));
}

const tilt::FastTiltRawInput& raw_converter() {
  static constexpr tilt::FastTiltRawInput converter{tilt::TiltParams{}, kDt, kGyroLsb, kAccelLsb};
  return converter;
}

tilt::FastTiltInput<q16> q16_input(const Raw& r, const tilt::FastTiltFilter<q16>&) {
  return raw_converter().convert(r.gyro, r.accel);
}

template <class T>
std::array<std::uint64_t, 8> bits_of(const tilt::FastTiltFilter<T>& f) {
  std::array<std::uint64_t, 8> out{};
  const T v[5] = {f.angle(), f.bias(), f.p00(), f.p01(), f.p11()};
  for (int i = 0; i < 5; ++i) std::memcpy(&out[i], &v[i], sizeof(T));
  return out;
}

}  // namespace

TEST_CASE("fast step (double) equals the library EKF on the recording and on synthetic motion") {
  // Same equations: the radial row of the rotated gravity measurement has a zero Jacobian, the
  // tangential one H = [slope, 0], and (U4) is the Joseph form written out, so only round-off
  // differs (Eigen's batch update with its 2x2 LDL^T against two divides): measured 4.4e-16 rad
  // and 2.4e-15 of P's own size over both runs, far inside these bounds.
  for (const auto& samples : {recording_samples(), synthetic_samples()}) {
    const Difference d = compare_with_library<double>(samples, double_input);
    INFO("double: " << d.theta << " rad, " << d.bias << " rad/s, P " << d.p00 << " " << d.p01 << " " << d.p11);
    CHECK(d.theta < 1e-10);
    CHECK(d.bias < 1e-10);
    CHECK(d.p00 < 1e-9);
    CHECK(d.p01 < 1e-9);
    CHECK(d.p11 < 1e-9);
  }
}

TEST_CASE("fast step (float) follows the library EKF in double") {
  // float carries 24 bits: the angle's own rounding is 2^-24 pi = 1.9e-7 rad per step, and the
  // filter forgets an error with its time constant (a few steps at 26 Hz), so the difference
  // stays at a few 1e-6 rad (measured 1.7e-6 rad, 2.5e-7 rad/s, 1.1e-5 of P); the bounds leave
  // a factor 20 or more.
  for (const auto& samples : {recording_samples(), synthetic_samples()}) {
    const Difference d = compare_with_library<float>(samples, float_input);
    INFO("float: " << d.theta << " rad, " << d.bias << " rad/s, P " << d.p00 << " " << d.p11);
    CHECK(d.theta < 5e-5);   // rad (0.003 deg)
    CHECK(d.bias < 5e-6);    // rad/s
    CHECK(d.p00 < 1e-3);
    CHECK(d.p11 < 1e-3);
  }
}

TEST_CASE("fast step (q16_16, integer inputs from raw LSB) follows the library EKF in double") {
  // q16_16 stores the angle in 2^-27 rad and P in 2^-16 c / A^2 = 2.4e-13 rad^2 (4e-5 of the
  // steady-state P_theta at 26 Hz); P_b and the noise accumulator keep 2^-32, the gains 2^-24.
  // The generic q16_16 EKF runner on the same data is the yardstick: the fast step may not
  // follow double less closely than it does (plus 0.0005 deg, 0.0002 deg/s). In absolute
  // terms: 0.01 deg, and 0.005 deg/s for the bias, whose largest difference is the start-up
  // transient (the bias gain is about 5/s in the first steps, so the 1e-4 deg by which the
  // q16_16 inputs move the first angles moves the bias by about 1e-3 deg/s).
  for (const auto& samples : {recording_samples(), synthetic_samples()}) {
    const Difference fast = compare_with_library<q16>(samples, q16_input);
    const tilt::TiltParams p{};
    tilt::TiltRunner<tilt::FilterKind::ekf, double, double> reference(p, kDt);
    tilt::TiltRunner<tilt::FilterKind::ekf, q16, double> generic(p, kDt);
    Difference lib;
    for (const Raw& r : samples) {
      REQUIRE(reference.step(si<double>(r), kDt) == microkf::Status::ok);
      REQUIRE(generic.step(si<double>(r), kDt) == microkf::Status::ok);
      lib.add(state_of_runner(generic), state_of_runner(reference));
    }
    INFO("fast q16_16 - double: " << fast.theta * kDeg << " deg, " << fast.bias * kDeg
         << " deg/s; generic q16_16 - double: " << lib.theta * kDeg << " deg, " << lib.bias * kDeg
         << " deg/s; P00 rel " << fast.p00 << " vs " << lib.p00);
    CHECK(fast.theta * kDeg < 0.01);
    CHECK(fast.bias * kDeg < 0.005);
    CHECK(fast.theta <= lib.theta + 0.0005 / kDeg);
    CHECK(fast.bias <= lib.bias + 0.0002 / kDeg);
  }
}

TEST_CASE("fast step (q16_16) runs 10^5 synthetic steps (64 min at 26 Hz) without a failed step") {
  // Long motion with linear-acceleration bursts, out-of-plane tilt beyond the clip and a
  // gyro bias: every step must succeed (no saturation, P stays positive), and the estimate must
  // follow the library EKF in double no less closely than the library's own q16_16 EKF does
  // (plus 0.002 deg, 0.0005 deg/s).
  const auto samples = synthetic_samples(100000, 0x2545F4914F6CDD1Du);
  const tilt::TiltParams p{};
  const auto config = tilt::make_fast_tilt_config<q16>(p, kDt);
  tilt::FastTiltFilter<q16> fast(config);
  tilt::TiltRunner<tilt::FilterKind::ekf, double, double> reference(p, kDt);
  tilt::TiltRunner<tilt::FilterKind::ekf, q16, double> generic(p, kDt);
  Difference d, lib;
  int failed = 0;
  for (const Raw& r : samples) {
    if (fast.step(raw_converter().convert(r.gyro, r.accel)) != microkf::Status::ok) ++failed;
    REQUIRE(reference.step(si<double>(r), kDt) == microkf::Status::ok);
    REQUIRE(generic.step(si<double>(r), kDt) == microkf::Status::ok);
    d.add(state_of(fast), state_of_runner(reference));
    lib.add(state_of_runner(generic), state_of_runner(reference));
  }
  INFO("fast q16_16 - double: " << d.theta * kDeg << " deg, " << d.bias * kDeg
       << " deg/s; generic q16_16 - double: " << lib.theta * kDeg << " deg, " << lib.bias * kDeg << " deg/s");
  CHECK(failed == 0);
  CHECK(d.theta <= lib.theta + 0.002 / kDeg);
  CHECK(d.bias <= lib.bias + 0.0005 / kDeg);
}

TEST_CASE("integer input conversion equals equations (1)-(3) in double") {
  // Bounds in stored units of q16_16. u (2^-11 rad per step): 1e-4 (5e-11 rad; the tilt
  // correction keeps 16 fraction bits of a gyro LSB). The direction (magnitude 2048): 2e-3, from
  // |a_yz| with 8 fraction bits of an LSB. r: 2e-4 relative (white and motion parts from the exact
  // squares). The angle noise q: 5e-3 relative, the largest at the clip of eq. (1) (tan(phi) =
  // 0.577), where the clipped part |a_x| / |a_yz| - limit is the difference of two q16_16
  // values; elsewhere below 1e-3.
  const tilt::TiltParams p{};
  const tilt::Units u = tilt::TiltUnits<q16>::make(kDt, p.gravity, false);
  const double A = u.angle, c = u.cov_scale;
  double worst_u = 0, worst_z = 0, worst_r = 0, worst_q = 0;
  for (const auto& samples : {recording_samples(), synthetic_samples()}) {
    for (const Raw& r : samples) {
      const tilt::StepInput<double> in = tilt::make_step_input(si<double>(r), kDt, p);
      const tilt::FastTiltInput<q16> got = raw_converter().convert(r.gyro, r.accel);
      const double norm = std::hypot(in.acc_y, in.acc_z);
      worst_u = std::max(worst_u, std::fabs(microkf::to_double(got.u) - in.rate * kDt / A));
      worst_z = std::max(worst_z, std::fabs(microkf::to_double(got.z_y) - in.acc_y / norm / A));
      worst_z = std::max(worst_z, std::fabs(microkf::to_double(got.z_z) - in.acc_z / norm / A));
      const double r_want = c / (A * A) * tilt::angle_variance(in, p);
      worst_r = std::max(worst_r, std::fabs(microkf::to_double(got.r) - r_want) /
                                      std::max(r_want, 1.0));
      const double q_want = c / (A * A) * in.q_angle;
      const double q_got = static_cast<double>(got.q_angle) / 4294967296.0;
      worst_q = std::max(worst_q, std::fabs(q_got - q_want) / q_want);
    }
  }
  INFO("u " << worst_u << ", z " << worst_z << ", r " << worst_r << ", q " << worst_q);
  CHECK(worst_u < 1e-4);
  CHECK(worst_z < 2e-3);
  CHECK(worst_r < 2e-4);
  CHECK(worst_q < 5e-3);
}

TEST_CASE("q16_16 kernels give the library's bits: add, sub, mul, and the flag") {
  using M = tilt::FastTiltScalar<q16>;
  std::vector<std::int32_t> operands = {0, 1, -1, 2, -2, 0x7FFF, 0x8000, -0x8000, 0xFFFF, 0x10000,
                                        -0x10000, 0x10001, 0x7FFFFFFF, -0x7FFFFFFF - 1, 0x7FFFFFFE,
                                        -0x7FFFFFFF, 0x00B504F3, -0x00B504F3, 0x00B504F4, 0x01000000};
  std::uint64_t state = 12345;
  for (int i = 0; i < 4000; ++i) {
    state = state * 6364136223846793005u + 1442695040888963407u;
    const auto w = static_cast<std::int32_t>(state >> 32);
    const int shift = static_cast<int>((state >> 8) % 31);
    operands.push_back(w >> shift);
  }
  for (std::int32_t a : operands) {
    for (std::int32_t b : operands) {
      const q16 x = q16::from_raw(a), y = q16::from_raw(b);
      microkf::clear_overflow_flag();
      const q16 want_mul = x * y;
      const bool want_mul_flag = microkf::overflow_flag();
      microkf::clear_overflow_flag();
      const q16 got_mul = M::mul(x, y);
      REQUIRE(got_mul.raw() == want_mul.raw());
      REQUIRE(microkf::overflow_flag() == want_mul_flag);
      microkf::clear_overflow_flag();
      const q16 want_add = x + y, want_sub = x - y;
      const bool want_flag = microkf::overflow_flag();
      microkf::clear_overflow_flag();
      const q16 got_add = M::add(x, y), got_sub = M::sub(x, y);
      REQUIRE(got_add.raw() == want_add.raw());
      REQUIRE(got_sub.raw() == want_sub.raw());
      REQUIRE(microkf::overflow_flag() == want_flag);
    }
  }
  microkf::clear_overflow_flag();
}

TEST_CASE("q16_16 gains from one reciprocal are within 0.5 + |k| 2^-26 of their last place") {
  using M = tilt::FastTiltScalar<q16>;
  std::uint64_t state = 777;
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    state = state * 6364136223846793005u + 1442695040888963407u;
    const auto s_raw = static_cast<std::int32_t>((state >> 33) >> ((state >> 8) % 30)) | 1;
    const auto a_raw = static_cast<std::int32_t>(state & 0xFFFFFFFFu) >> ((state >> 16) % 24);
    const q16 s = q16::from_raw(s_raw), a = q16::from_raw(a_raw);
    // Gains carry gain_bits more fraction bits than q16_16.
    const double exact = static_cast<double>(a_raw) * 65536.0 * (1 << M::gain_bits) / static_cast<double>(s_raw);
    if (std::fabs(exact) >= (1 << 30)) continue;  // the stated range: |k| below 2^30 raw (4.0)
    q16 k0, k1;
    M::gains(a, -a, s, k0, k1);
    worst = std::max(worst, (std::fabs(k0.raw() - exact) - 0.5) / std::fabs(exact));
    REQUIRE(std::fabs(k0.raw() - exact) <= 0.5 + std::fabs(exact) * std::ldexp(1.0, -26));
    REQUIRE(k1.raw() == -k0.raw());
  }
  INFO("worst relative excess over half a unit " << worst);
  CHECK(worst < std::ldexp(1.0, -26));
}

TEST_CASE("sin and cos of a stored angle: q16_16 within 0.52 ulp, float within its bound") {
  const tilt::Units u = tilt::TiltUnits<q16>::make(kDt, 9.80665, false);
  const std::uint64_t k = tilt::FastTiltScalar<q16>::phase_per_raw(u.angle);
  double worst_q = 0, worst_f = 0;
  for (std::int32_t raw = -(6434 << 16) - 99991; raw < (6434 << 16) + 99991; raw += 4099) {
    q16 s, c;
    tilt::FastTiltScalar<q16>::sin_cos(q16::from_raw(raw), k, s, c);
    const double theta = raw / 65536.0 * u.angle;
    worst_q = std::max(worst_q, std::fabs(s.raw() - std::sin(theta) * 65536.0));
    worst_q = std::max(worst_q, std::fabs(c.raw() - std::cos(theta) * 65536.0));
    float sf, cf;
    tilt::FastTiltScalar<float>::sin_cos(static_cast<float>(theta), 0, sf, cf);
    const double tf = static_cast<double>(static_cast<float>(theta));
    // Bound: half an ulp of the result (its rounding to float) plus the phase's own error:
    // |theta| 2^-23 (one float multiply by a rounded 1 / (2 pi)) and its truncation to 2^-32
    // turn (1.5e-9 rad); the integer sine adds 2^-31.
    auto bound = [tf](double v) {
      return std::ldexp(1.0, std::ilogb(std::max(std::fabs(v), 0x1p-126)) - 24) +
             std::fabs(tf) * 0x1p-23 + 2.0 * kPi * 0x1p-32 + 0x1p-31;
    };
    worst_f = std::max(worst_f, std::fabs(sf - std::sin(tf)) / bound(std::sin(tf)));
    worst_f = std::max(worst_f, std::fabs(cf - std::cos(tf)) / bound(std::cos(tf)));
  }
  INFO("q16_16 " << worst_q << " ulp, float " << worst_f << " of the bound");
  CHECK(worst_q <= 0.52);
  CHECK(worst_f <= 1.0);
}

TEST_CASE("a step that fails leaves the state bit-identical") {
  const tilt::TiltParams p{};
  const auto samples = synthetic_samples();
  SECTION("float: NaN and negative variances are invalid input") {
    const auto config = tilt::make_fast_tilt_config<float>(p, kDt);
    tilt::FastTiltFilter<float> f(config);
    for (int i = 0; i < 50; ++i) REQUIRE(f.step(float_input(samples[i], f)) == microkf::Status::ok);
    const auto before = bits_of(f);
    auto bad = float_input(samples[50], f);
    bad.z_y = std::numeric_limits<float>::quiet_NaN();
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    bad = float_input(samples[50], f);
    bad.u = std::numeric_limits<float>::infinity();
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    bad = float_input(samples[50], f);
    bad.r = -1.0f;
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    bad = float_input(samples[50], f);
    bad.q_angle = -1e-9f;
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    CHECK(bits_of(f) == before);
    CHECK(f.step(float_input(samples[50], f)) == microkf::Status::ok);
  }
  SECTION("q16_16: a saturating step reports saturated and changes nothing") {
    const auto config = tilt::make_fast_tilt_config<q16>(p, kDt);
    tilt::FastTiltFilter<q16> f(config);
    for (int i = 0; i < 50; ++i) REQUIRE(f.step(q16_input(samples[i], f)) == microkf::Status::ok);
    const auto before = bits_of(f);
    microkf::clear_overflow_flag();
    auto bad = q16_input(samples[50], f);
    bad.u = q16::max();  // theta + u leaves the range
    CHECK(f.step(bad) == microkf::Status::saturated);
    CHECK(microkf::overflow_flag());  // sticky, as after a library step that saturated
    microkf::clear_overflow_flag();
    bad = q16_input(samples[50], f);
    bad.r = q16::from_raw(-1);
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    bad = q16_input(samples[50], f);
    bad.q_angle = -1;
    CHECK(f.step(bad) == microkf::Status::invalid_input);
    CHECK(bits_of(f) == before);
    CHECK(f.step(q16_input(samples[50], f)) == microkf::Status::ok);
  }
}
