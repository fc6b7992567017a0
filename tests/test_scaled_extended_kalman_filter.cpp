// Scaled<ExtendedKalmanFilter>: the range-bearing FilterPy case (ekf_range.json) run from its
// physical model on every scalar. double and float give ExtendedKalmanFilter's bits; q16_16
// and q1_31 stay within 0.1 and 0.02 reference sigma of FilterPy with every step ok (the
// issue's goals; the unscaled q16_16 EKF on the same matrices ends 8 sigma away). Failure
// paths: a rejected or saturated step leaves the filter bit for bit as it was.
#include <microkf/scaled_extended_kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>
#include <microkf_test/physical_models.hpp>

#include <microkf/scalar/fixed.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using microkf::Status;
using microkf_test::OracleCase;

namespace {

template <class T>
using ScaledEkf = microkf::Scaled<microkf::ExtendedKalmanFilter<T, 4, 2>>;

template <class S>
struct RangeModels {
  microkf_test::PhysicalConstantVelocity<S> motion;
  microkf_test::PhysicalRangeBearing<S> sensor;
  S dt;
};

template <class S>
RangeModels<S> range_models(const OracleCase& c) {
  RangeModels<S> m;
  m.motion.Q = microkf_test::model_matrix<S, 4, 4>(Eigen::Matrix<double, 4, 4>(c.Q));
  m.sensor.R = microkf_test::model_matrix<S, 2, 2>(Eigen::Matrix<double, 2, 2>(c.R));
  m.dt = microkf::model_constant<S>(1.0);  // the file's dt
  return m;
}

struct Deviation {
  double max_sigma = 0.0;  // worst |x - x_ref| / sqrt(P_ref_ii), priors and posteriors
  double max_P_rel = 0.0;  // worst |P_ii - P_ref_ii| / P_ref_ii
  int not_ok = 0;
  int flag_left_up = 0;    // ok steps after which the overflow flag was up (q1_31 retries its
                           // first updates: the saturated attempt must not leave it behind)
  std::uint8_t warnings = 0;
};

/// Replays the file through the physical entry points, or (words) through predict_raw and
/// update_raw with z given as words at an exponent of the caller's choice.
template <class T>
Deviation replay_range(const OracleCase& c, bool words, const microkf::FilterOptions& options = {}) {
  using Ekf = ScaledEkf<T>;
  using S = typename Ekf::ModelScalar;
  const RangeModels<S> m = range_models<S>(c);
  Ekf ekf(Eigen::Matrix<double, 4, 1>(c.x0), Eigen::Matrix<double, 4, 4>(c.P0), options);
  REQUIRE(ekf.status() == Status::ok);
  Deviation d;
  auto compare = [&](const Eigen::MatrixXd& x_ref, const Eigen::MatrixXd& P_ref) {
    const auto x = ekf.x();
    const auto P = ekf.P();
    for (int i = 0; i < 4; ++i) {
      d.max_sigma = std::max(d.max_sigma, std::fabs(x(i) - x_ref(i)) / std::sqrt(P_ref(i, i)));
      d.max_P_rel = std::max(d.max_P_rel, std::fabs(P(i, i) - P_ref(i, i)) / P_ref(i, i));
    }
  };
  microkf::clear_overflow_flag();
  auto flag = [&](Status s) {
    if (s == Status::ok && microkf::overflow_flag()) ++d.flag_left_up;
    microkf::clear_overflow_flag();
  };
  for (const auto& s : c.steps) {
    const Status ps = words ? ekf.predict_raw(m.motion, m.dt) : ekf.predict(m.motion, 1.0);
    if (ps != Status::ok) ++d.not_ok;
    flag(ps);
    compare(s.x_prior, s.P_prior);
    if (s.z) {
      const Eigen::Matrix<double, 2, 1> z = *s.z;
      microkf::Status us;
      if (words) {
        if constexpr (microkf::detail::is_fixed_word_v<T>) {
          // z_k = word 2^-22 (2^-22 m and rad resolution; ranges up to 512 m fit): the
          // update_raw exponent is then frac_bits - 22.
          typename Ekf::Measurement zw;
          for (int k = 0; k < 2; ++k) {
            zw(k) = T::from_raw(static_cast<std::int32_t>(std::lround(std::ldexp(z(k), 22))));
          }
          us = ekf.update_raw(m.sensor, zw, T::frac_bits - 22).status;
        } else {
          us = ekf.update_raw(m.sensor, z.template cast<T>().eval()).status;
        }
      } else {
        us = ekf.update(m.sensor, z).status;
      }
      if (us != Status::ok) ++d.not_ok;
      flag(us);
    }
    compare(s.x_post, s.P_post);
  }
  d.warnings = ekf.scaling_warnings();
  return d;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

} // namespace

TEST_CASE("Scaled EKF on double and float is ExtendedKalmanFilter bit for bit") {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  auto run = [&](auto tag) {
    using T = decltype(tag);
    const RangeModels<T> m = range_models<T>(c);
    ScaledEkf<T> scaled(Eigen::Matrix<double, 4, 1>(c.x0), Eigen::Matrix<double, 4, 4>(c.P0));
    microkf::ExtendedKalmanFilter<T, 4, 2> plain(Eigen::Matrix<double, 4, 1>(c.x0).cast<T>(),
                                                 Eigen::Matrix<double, 4, 4>(c.P0).cast<T>());
    for (const auto& s : c.steps) {
      REQUIRE(scaled.predict(m.motion, 1.0) == plain.predict(m.motion, T(1)));
      if (s.z) {
        const Eigen::Matrix<double, 2, 1> z = *s.z;
        REQUIRE(scaled.update(m.sensor, z).status == plain.update(m.sensor, z.cast<T>().eval()).status);
      }
      REQUIRE(same_bits(scaled.filter().x(), plain.x()));
      REQUIRE(same_bits(scaled.filter().P(), plain.P()));
    }
  };
  run(double{});
  run(float{});
}

TEST_CASE("Scaled EKF on fixed point tracks FilterPy from the physical model") {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  SECTION("q16_16, physical inputs: within 0.1 sigma") {
    const Deviation d = replay_range<microkf::q16_16>(c, false);
    INFO("max sigma " << d.max_sigma << ", max P rel " << d.max_P_rel);
    CHECK(d.not_ok == 0);
    CHECK(d.max_sigma <= 0.1);
  }
  SECTION("q1_31, physical inputs: within 0.02 sigma") {
    const Deviation d = replay_range<microkf::q1_31>(c, false);
    INFO("max sigma " << d.max_sigma << ", max P rel " << d.max_P_rel);
    CHECK(d.not_ok == 0);
    CHECK(d.max_sigma <= 0.02);
    CHECK((d.warnings & microkf::retried) != 0);  // the second update is retried ...
    CHECK(d.flag_left_up == 0);                   // ... and leaves no flag behind
  }
  SECTION("q16_16 and q1_31, words (no floating point per step)") {
    const Deviation a = replay_range<microkf::q16_16>(c, true);
    const Deviation b = replay_range<microkf::q1_31>(c, true);
    INFO("q16_16 " << a.max_sigma << ", q1_31 " << b.max_sigma);
    CHECK(a.not_ok == 0);
    CHECK(b.not_ok == 0);
    CHECK(a.max_sigma <= 0.1);
    CHECK(b.max_sigma <= 0.02);
  }
  SECTION("sequential update, q16_16") {
    microkf::FilterOptions o;
    o.sequential_update = true;
    const Deviation d = replay_range<microkf::q16_16>(c, false, o);
    INFO("max sigma " << d.max_sigma);
    CHECK(d.not_ok == 0);
    CHECK(d.max_sigma <= 0.1);
  }
}

TEST_CASE("Scaled EKF: a failed step leaves the filter bit for bit as it was") {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  auto run = [&](auto tag) {
    using T = decltype(tag);
    using Ekf = ScaledEkf<T>;
    using S = typename Ekf::ModelScalar;
    const RangeModels<S> m = range_models<S>(c);
    microkf::FilterOptions o;
    o.gate_threshold = 13.8;  // chi-square 99.9 %, 2 dof
    Ekf ekf(Eigen::Matrix<double, 4, 1>(c.x0), Eigen::Matrix<double, 4, 4>(c.P0), o);
    for (std::size_t k = 0; k < 10; ++k) {
      REQUIRE(ekf.predict(m.motion, 1.0) == Status::ok);
      if (c.steps[k].z) REQUIRE(ekf.update(m.sensor, Eigen::Matrix<double, 2, 1>(*c.steps[k].z)).status == Status::ok);
    }
    REQUIRE(ekf.predict(m.motion, 1.0) == Status::ok);  // step 10's prior
    const auto x = ekf.x_stored();
    const auto P = ekf.P_stored();
    int e[4];
    for (int i = 0; i < 4; ++i) e[i] = ekf.state_exponent(i);
    const int cov = ekf.covariance_exponent();
    auto unchanged = [&] {
      REQUIRE(same_bits(ekf.x_stored(), x));
      REQUIRE(same_bits(ekf.P_stored(), P));
      for (int i = 0; i < 4; ++i) REQUIRE(ekf.state_exponent(i) == e[i]);
      REQUIRE(ekf.covariance_exponent() == cov);
    };
    const Eigen::Matrix<double, 2, 1> z = *c.steps[10].z;
    Eigen::Matrix<double, 2, 1> bad = z;
    bad(0) = std::numeric_limits<double>::quiet_NaN();
    CHECK(ekf.update(m.sensor, bad).status == Status::invalid_input);
    unchanged();
    bad = z;
    bad(0) += 1e4;  // 10 km off: rejected by the gate (or saturated on fixed point)
    const Status s = ekf.update(m.sensor, bad).status;
    CHECK((s == Status::rejected_by_gate || s == Status::saturated));
    unchanged();
    CHECK(ekf.predict(m.motion, 0.0) == Status::invalid_input);
    CHECK(ekf.predict(m.motion, -1.0) == Status::invalid_input);
    unchanged();
    // and it goes on from there
    CHECK(ekf.update(m.sensor, z).status == Status::ok);
  };
  run(double{});
  run(microkf::q16_16{});
  run(microkf::q1_31{});
}

namespace {

struct PendulumRun {
  std::vector<double> theta;
  double final_variance = 0.0;
  int not_ok = 0;
  std::uint8_t warnings = 0;
};

/// 20 s at 100 Hz from theta = 0.3 rad, measured by the bob's position (sigma 1 mm), the filter
/// started at 0.25 rad with a prior of 0.1 rad and rad/s: a prior 50 times the measurement's
/// sigma (H P H^T / R = 2500 at the first update), and a tiny Q (1e-10, 1e-6).
template <class T>
PendulumRun run_pendulum() {
  using Ekf = microkf::Scaled<microkf::ExtendedKalmanFilter<T, 2, 1>>;
  using S = typename Ekf::ModelScalar;
  microkf_test::PhysicalPendulum<S> motion;
  motion.Q = microkf_test::model_matrix<S, 2, 2>((Eigen::Matrix2d() << 1e-10, 0, 0, 1e-6).finished());
  microkf_test::PhysicalBobPosition<S> sensor;
  sensor.R(0) = microkf::model_constant<S>(1e-6);
  microkf_test::PhysicalPendulum<double> truth_model;
  truth_model.Q.setZero();
  std::mt19937 rng(12345);
  std::normal_distribution<double> noise(0.0, 1e-3);
  Eigen::Vector2d truth(0.3, 0.0);
  Ekf ekf(Eigen::Vector2d(0.25, 0.0), Eigen::Matrix2d::Identity() * 0.01);
  REQUIRE(ekf.status() == Status::ok);
  PendulumRun r;
  for (int k = 0; k < 2000; ++k) {
    truth = truth_model.f(truth, Eigen::Matrix<double, 0, 1>(), 0.01);
    if (ekf.predict(motion, 0.01) != Status::ok) ++r.not_ok;
    const Eigen::Matrix<double, 1, 1> z(0.5 * std::sin(truth(0)) + noise(rng));
    if (ekf.update(sensor, z).status != Status::ok) ++r.not_ok;
    r.theta.push_back(ekf.x()(0));
  }
  r.final_variance = ekf.P()(0, 0);
  r.warnings = ekf.scaling_warnings();
  return r;
}

} // namespace

TEST_CASE("Scaled EKF: a pendulum whose F couples its states both ways, and a confident update") {
  // The pendulum's F_01 F_10 = -2e-3 leaves Q16.16 fewer than 12 bits for one of them in any
  // units: the states refine together (the coefficients then stay as they are) and the
  // filter says coefficient_low. On Q1.31 the first updates have K H = 0.9996: the row scale
  // keeps the gain in range. Tolerances: 1e-6 rad (q16_16) and 1e-7 rad (q1_31) RMS from
  // double, 0.2 % and 0.02 % of its final sigma (5.9e-4 rad); measured 9.4e-8 and 2.3e-8.
  const PendulumRun d = run_pendulum<double>();
  const PendulumRun a = run_pendulum<microkf::q16_16>();
  const PendulumRun b = run_pendulum<microkf::q1_31>();
  auto rms = [&](const PendulumRun& r) {
    double sum = 0.0;
    for (std::size_t k = 0; k < r.theta.size(); ++k) sum += std::pow(r.theta[k] - d.theta[k], 2);
    return std::sqrt(sum / static_cast<double>(r.theta.size()));
  };
  INFO("q16_16 RMS " << rms(a) << " rad, q1_31 " << rms(b) << " rad");
  CHECK(d.not_ok == 0);
  CHECK(a.not_ok == 0);
  CHECK(b.not_ok == 0);
  CHECK(rms(a) <= 1e-6);
  CHECK(rms(b) <= 1e-7);
  CHECK(std::fabs(a.final_variance / d.final_variance - 1.0) <= 4e-3);
  CHECK(std::fabs(b.final_variance / d.final_variance - 1.0) <= 4e-4);
  CHECK((a.warnings & microkf::coefficient_low) != 0);
  CHECK(b.warnings == microkf::scaling_ok);
}

namespace {

/// The range-bearing models with one fault each, to drive the scaled EKF's failure paths.
template <class S>
struct FaultyMotion : microkf_test::PhysicalConstantVelocity<S> {
  bool divide_by_zero = false;  // f divides by zero: IntegerFloat saturates (flag)
  typename microkf_test::PhysicalConstantVelocity<S>::State f(
      const typename microkf_test::PhysicalConstantVelocity<S>::State& x,
      const typename microkf_test::PhysicalConstantVelocity<S>::Input& u, const S& dt) const {
    auto next = microkf_test::PhysicalConstantVelocity<S>::f(x, u, dt);
    if (divide_by_zero) next(0) = next(0) / S(0);
    return next;
  }
};

} // namespace

TEST_CASE("Scaled EKF on fixed point: bad models and inputs get a status and change nothing") {
  const OracleCase c = microkf_test::load_oracle("ekf_range.json");
  using T = microkf::q16_16;
  using Ekf = ScaledEkf<T>;
  using S = typename Ekf::ModelScalar;
  RangeModels<S> m = range_models<S>(c);
  FaultyMotion<S> faulty;
  faulty.Q = m.motion.Q;
  Ekf ekf(Eigen::Matrix<double, 4, 1>(c.x0), Eigen::Matrix<double, 4, 4>(c.P0));
  for (std::size_t k = 0; k < 5; ++k) {
    REQUIRE(ekf.predict(m.motion, 1.0) == Status::ok);
    if (c.steps[k].z) REQUIRE(ekf.update(m.sensor, Eigen::Matrix<double, 2, 1>(*c.steps[k].z)).ok());
  }
  const auto x = ekf.x_stored();
  const auto P = ekf.P_stored();
  const auto e0 = ekf.state_exponent(0);
  auto unchanged = [&] {
    REQUIRE(same_bits(ekf.x_stored(), x));
    REQUIRE(same_bits(ekf.P_stored(), P));
    REQUIRE(ekf.state_exponent(0) == e0);
  };
  SECTION("a model that divides by zero: saturated") {
    faulty.divide_by_zero = true;
    CHECK(ekf.predict(faulty, 1.0) == Status::saturated);
    unchanged();
    CHECK(ekf.predict_raw(faulty, m.dt) == Status::saturated);
    unchanged();
  }
  SECTION("a sensor with a negative variance: invalid_input") {
    auto bad = m.sensor;
    bad.R(1, 1) = -bad.R(1, 1);
    CHECK(ekf.update(bad, Eigen::Matrix<double, 2, 1>(*c.steps[5].z)).status == Status::invalid_input);
    unchanged();
  }
  SECTION("a negative process variance, dt <= 0 as the model scalar: invalid_input") {
    auto bad = m.motion;
    bad.Q(2, 2) = -bad.Q(2, 2);
    CHECK(ekf.predict(bad, 1.0) == Status::invalid_input);
    CHECK(ekf.predict_raw(m.motion, S(0)) == Status::invalid_input);
    CHECK(ekf.predict_raw(m.motion, -m.dt) == Status::invalid_input);
    unchanged();
  }
  SECTION("a measurement word far outside every unit the limits allow: saturated") {
    typename Ekf::Measurement z;
    z(0) = T::from_raw(0x40000000);
    z(1) = T::from_raw(0x40000000);
    CHECK(ekf.update_raw(m.sensor, z, 60).status == Status::saturated);  // 2^74 m
    unchanged();
  }
  SECTION("the caller's overflow flag is kept; a step that succeeds adds none, one that saturates leaves it up") {
    microkf::raise_overflow_flag();
    REQUIRE(ekf.predict(m.motion, 1.0) == Status::ok);
    CHECK(microkf::overflow_flag());
    microkf::clear_overflow_flag();
    REQUIRE(ekf.update(m.sensor, Eigen::Matrix<double, 2, 1>(*c.steps[5].z)).ok());
    CHECK_FALSE(microkf::overflow_flag());
    faulty.divide_by_zero = true;
    CHECK(ekf.predict(faulty, 1.0) == Status::saturated);
    CHECK(microkf::overflow_flag());  // sticky, as after any saturated filter step
    microkf::clear_overflow_flag();
  }
}
