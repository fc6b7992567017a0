// Scaled<KalmanFilter<T, ...>>: the model in physical units, the units chosen and moved by the
// filter (microkf/scaled_kalman_filter.hpp, docs/fixed_point.md).
//   - Every FilterPy KF case in tests/data replayed on q16_16 and q1_31 straight from its
//     physical matrices: within 0.1 sigma (q16_16) and 0.02 sigma (q1_31) of the reference,
//     sigma = the reference's sqrt(P_ii); the 1e12 outlier, which no unit holds, is a clear
//     Status::saturated that leaves the filter as it was.
//   - float and double: the wrapped KalmanFilter's bits, exactly.
//   - A tilt-style KF (angle, gyro bias) whose bias variance shrinks by 2^17 and whose bias
//     process noise is far below Q16.16's resolution: within 0.02 degree RMS of double, the
//     angle variance within 2x of double's, over rests, fast motion and a large initial bias.
//   - Words in, words out: update_raw/predict_raw give the same bits as the double inputs.
//   - Failure paths: invalid construction, a rejected step leaves everything bit-identical.
#include <microkf/scaled_kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/scaled_replay.hpp>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>

using microkf::q16_16;
using microkf::q1_31;
using microkf::Scaled;
using microkf::Status;

namespace {

template <class T, int N, int M, int Nu>
microkf_test::ScaledReplayReport replay(const std::string& file, std::size_t stop = static_cast<std::size_t>(-1)) {
  const auto c = microkf_test::load_oracle(file);
  REQUIRE((c.n == N && c.m == M && c.p == Nu));
  return microkf_test::replay_scaled<T, N, M, Nu>(c, {}, {}, stop);
}

void require_clean(const microkf_test::ScaledReplayReport& r, double sigma_goal) {
  INFO("max deviation " << r.max_sigma << " sigma at k = " << r.worst_step << ", not ok "
                        << r.not_ok << ", warnings " << int(r.warnings));
  CHECK(r.not_ok == 0);
  CHECK(r.max_sigma <= sigma_goal);
  CHECK(r.steps > 0);
}

} // namespace

TEST_CASE("Scaled KF on q16_16 follows FilterPy from the physical matrices within 0.1 sigma") {
  require_clean(replay<q16_16, 2, 1, 0>("kf_cv1d.json"), 0.1);
  require_clean(replay<q16_16, 4, 2, 2>("kf_cv2d_ctrl.json"), 0.1);
  require_clean(replay<q16_16, 2, 1, 0>("edge_kf_missing_z.json"), 0.1);
}

TEST_CASE("Scaled KF on q1_31 follows FilterPy from the physical matrices within 0.02 sigma") {
  require_clean(replay<q1_31, 2, 1, 0>("kf_cv1d.json"), 0.02);
  require_clean(replay<q1_31, 4, 2, 2>("kf_cv2d_ctrl.json"), 0.02);
  require_clean(replay<q1_31, 2, 1, 0>("edge_kf_missing_z.json"), 0.02);
}

TEMPLATE_TEST_CASE("Scaled KF follows FilterPy in every covariance form and with sequential rows", "",
                   q16_16, q1_31) {
  const double goal = std::is_same_v<TestType, q16_16> ? 0.1 : 0.02;
  for (int form = 0; form < 3; ++form) {
    microkf::FilterOptions o;
    if (form == 1) o.covariance_form = microkf::CovarianceForm::short_form;
    if (form == 2) o.sequential_update = true;  // kf_cv2d_ctrl's R is correlated: batch fallback
    INFO("form " << form);
    const auto cv1d = microkf_test::load_oracle("kf_cv1d.json");
    require_clean(microkf_test::replay_scaled<TestType, 2, 1, 0>(cv1d, o), goal);
    const auto cv2d = microkf_test::load_oracle("kf_cv2d_ctrl.json");
    require_clean(microkf_test::replay_scaled<TestType, 4, 2, 2>(cv2d, o), goal);
  }
}

TEMPLATE_TEST_CASE("Scaled KF: the +1000 outlier is followed, the 1e12 one is a clear saturated step",
                   "", q16_16, q1_31) {
  // edge_kf_outlier: z += 1000 at k = 25 (FilterPy takes it: no gate) and z += 1e12 at k = 40.
  const auto c = microkf_test::load_oracle("edge_kf_outlier.json");
  const auto before = microkf_test::replay_scaled<TestType, 2, 1, 0>(c, {}, {}, 39);
  CHECK(before.not_ok == 0);
  CHECK(before.max_sigma <= 0.1);
  const auto all = microkf_test::replay_scaled<TestType, 2, 1, 0>(c);
  REQUIRE(all.not_ok == 1);
  CHECK(all.not_ok_steps[0] == 40);
  CHECK(all.not_ok_status[0] == Status::saturated);
}

TEMPLATE_TEST_CASE("Scaled KF on float and double is the wrapped KalmanFilter, bit for bit", "", float, double) {
  using T = TestType;
  for (const char* file : {"kf_cv1d.json", "edge_kf_missing_z.json"}) {
    const auto c = microkf_test::load_oracle(file);
    const auto model = microkf_test::linear_model_of<2, 1, 0>(c);
    const Eigen::Vector2d x0 = c.x0;
    const Eigen::Matrix2d P0 = c.P0;
    Scaled<microkf::KalmanFilter<T, 2, 1, 0>> scaled(model, x0, P0);
    microkf::KalmanFilter<T, 2, 1, 0> plain(x0.cast<T>(), P0.cast<T>());
    for (const auto& s : c.steps) {
      CHECK(scaled.predict() == plain.predict(model.F.cast<T>(), model.Q.cast<T>()));
      if (s.z) {
        const Eigen::Matrix<double, 1, 1> z = *s.z;
        const auto a = scaled.update(z);
        const auto b = plain.update(model.H.cast<T>().eval(), model.R.cast<T>().eval(), z.cast<T>().eval());
        CHECK(a.status == b.status);
      }
      REQUIRE(std::memcmp(scaled.x_stored().data(), plain.x().data(), sizeof(T) * 2) == 0);
      REQUIRE(std::memcmp(scaled.P_stored().data(), plain.P().data(), sizeof(T) * 4) == 0);
      CHECK(scaled.state_exponent(0) == 0);
      CHECK(scaled.covariance_exponent() == 0);
    }
  }
}

namespace {

/// A 2-state tilt KF (angle, gyro bias; input the gyro rate), driven by a synthetic recording:
/// profile 0 rest, 1 rests of 10 s between slow swings, 2 fast motion (8 rad/s peaks).
struct TiltCase {
  double rate = 285.7, initial_bias = 0.0;
  int profile = 0;
};

struct TiltOutcome {
  double angle_rms_deg = 0, max_variance_ratio = 0;
  int not_ok = 0;
  std::uint8_t warnings = 0;
};

template <class T>
TiltOutcome run_tilt(const TiltCase& tc, double seconds) {
  constexpr double kPi = 3.14159265358979323846;
  const double dt = 1.0 / tc.rate;
  const double gyro_sigma = 0.3 * kPi / 180, bias_walk = 1e-4, acc_sigma = 0.5 * kPi / 180;
  microkf::LinearModel<2, 1, 1> m;
  m.F << 1, -dt, 0, 1;
  m.B << dt, 0;
  m.Q << gyro_sigma * gyro_sigma * dt * dt, 0, 0, bias_walk * bias_walk * dt;  // Q_b ~ 3.5e-11
  m.H << 1, 0;
  m.R << acc_sigma * acc_sigma;
  const Eigen::Vector2d x0(0, 0);
  Eigen::Matrix2d P0;
  P0 << std::pow(10 * kPi / 180, 2), 0, 0, std::pow(3 * kPi / 180, 2);
  Scaled<microkf::KalmanFilter<T, 2, 1, 1>> kf(m, x0, P0);
  microkf::KalmanFilter<double, 2, 1, 1> ref(x0, P0);
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0, 1);
  TiltOutcome out;
  double angle = 0, sum2 = 0;
  const int steps = static_cast<int>(seconds * tc.rate);
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    double w = 0;
    if (tc.profile == 1) w = std::fmod(t, 20.0) < 10.0 ? 0.0 : 2.0 * std::sin(t);
    if (tc.profile == 2) w = 8.0 * std::sin(3 * t);
    angle = std::remainder(angle + w * dt, 2 * kPi);
    Eigen::Matrix<double, 1, 1> u, z;
    u << w + tc.initial_bias + gyro_sigma * noise(gen);
    const double measured = std::remainder(angle + acc_sigma * noise(gen), 2 * kPi);
    z << ref.x()(0) + std::remainder(measured - ref.x()(0), 2 * kPi);  // the short way round
    if (kf.predict(u) != Status::ok) ++out.not_ok;
    ref.predict(m.F, m.B, u, m.Q);
    if (kf.update(z).status != Status::ok) ++out.not_ok;
    ref.update(m.H, m.R, z);
    const double d = (kf.x()(0) - ref.x()(0)) * 180 / kPi;
    sum2 += d * d;
    const double ratio = kf.P()(0, 0) / ref.P()(0, 0);
    out.max_variance_ratio = std::max(out.max_variance_ratio, std::max(ratio, 1.0 / ratio));
  }
  out.angle_rms_deg = std::sqrt(sum2 / steps);
  out.warnings = kf.scaling_warnings();
  return out;
}

} // namespace

TEMPLATE_TEST_CASE("Scaled tilt KF tracks double within 0.02 degree RMS under rests, motion and a large bias",
                   "", q16_16, q1_31) {
  for (double rate : {285.7, 26.0}) {
    for (double bias : {0.0, 0.2}) {  // 0.2 rad/s = 11.5 deg/s: a cold start far from zero
      for (int profile : {0, 1, 2}) {
        const TiltOutcome o = run_tilt<TestType>({rate, bias, profile}, 120.0);
        INFO("rate " << rate << " bias " << bias << " profile " << profile << ": RMS "
                     << o.angle_rms_deg << " deg, variance ratio " << o.max_variance_ratio
                     << ", warnings " << int(o.warnings));
        CHECK(o.not_ok == 0);
        CHECK(o.angle_rms_deg <= 0.02);
        CHECK(o.max_variance_ratio <= 2.0);
      }
    }
  }
}

TEST_CASE("Scaled KF: words in give the bits of the physical inputs") {
  // z = word 2^exponent with a power-of-two-exact value: both paths store the same word.
  microkf::LinearModel<2, 1, 1> m;
  m.F << 1, 0.01, 0, 1;
  m.B << 0.00005, 0.01;
  m.Q << 1e-8, 0, 0, 1e-6;
  m.H << 1, 0;
  m.R << 0.01;
  const Eigen::Vector2d x0(0, 0);
  const Eigen::Matrix2d P0 = Eigen::Matrix2d::Identity();
  Scaled<microkf::KalmanFilter<q16_16, 2, 1, 1>> a(m, x0, P0), b(m, x0, P0);
  for (int k = 0; k < 200; ++k) {
    const double z = 0.25 * std::sin(0.05 * k), u = 0.5;
    Eigen::Matrix<double, 1, 1> zd, ud;
    zd << std::ldexp(std::round(std::ldexp(z, 12)), -12);
    ud << u;
    Eigen::Matrix<q16_16, 1, 1> zw, uw;
    zw << q16_16::from_raw(static_cast<std::int32_t>(std::ldexp(zd(0), 16 + 4)));  // exponent -4
    uw << q16_16(u);
    REQUIRE(a.predict(ud) == Status::ok);
    REQUIRE(b.predict_raw(uw, 0) == Status::ok);
    REQUIRE(a.update(zd).status == Status::ok);
    REQUIRE(b.update_raw(zw, -4).status == Status::ok);
    REQUIRE(std::memcmp(a.x_stored().data(), b.x_stored().data(), sizeof(q16_16) * 2) == 0);
    REQUIRE(std::memcmp(a.P_stored().data(), b.P_stored().data(), sizeof(q16_16) * 4) == 0);
  }
}

TEST_CASE("Scaled KF: construction validates, a failed step leaves everything as it was") {
  microkf::LinearModel<2, 1, 0> m;
  m.F << 1, 1, 0, 1;
  m.Q << 0.0025, 0.005, 0.005, 0.01;
  m.H << 1, 0;
  m.R << 4;
  const Eigen::Vector2d x0(0, 0.5);
  Eigen::Matrix2d P0;
  P0 << 25, 0, 0, 4;
  using F = Scaled<microkf::KalmanFilter<q16_16, 2, 1, 0>>;

  Eigen::Matrix2d negative = P0;
  negative(1, 1) = -1;
  CHECK(F(m, x0, negative).status() == Status::invalid_input);
  Eigen::Vector2d nan_x = x0;
  nan_x(0) = std::nan("");
  CHECK(F(m, nan_x, P0).status() == Status::invalid_input);
  auto bad_model = m;
  bad_model.F(0, 1) = INFINITY;
  F wedged(bad_model, x0, P0);
  CHECK(wedged.status() == Status::invalid_input);
  CHECK(wedged.predict() == Status::invalid_input);  // every step says so until reset
  CHECK(wedged.reset(x0, P0) == Status::invalid_input);  // ... which needs a valid model
  CHECK(wedged.set_model(m) == Status::ok);
  CHECK(wedged.reset(x0, P0) == Status::ok);
  CHECK(wedged.predict() == Status::ok);

  F kf(m, x0, P0);
  REQUIRE(kf.status() == Status::ok);
  for (int k = 0; k < 20; ++k) {
    REQUIRE(kf.predict() == Status::ok);
    Eigen::Matrix<double, 1, 1> z;
    z << 0.5 * k;
    REQUIRE(kf.update(z).status == Status::ok);
  }
  const auto x = kf.x_stored();
  const auto P = kf.P_stored();
  const int e0 = kf.state_exponent(0), e1 = kf.state_exponent(1), c = kf.covariance_exponent();
  auto unchanged = [&] {
    CHECK(std::memcmp(kf.x_stored().data(), x.data(), sizeof(x)) == 0);
    CHECK(std::memcmp(kf.P_stored().data(), P.data(), sizeof(P)) == 0);
    CHECK(kf.state_exponent(0) == e0);
    CHECK(kf.state_exponent(1) == e1);
    CHECK(kf.covariance_exponent() == c);
  };
  Eigen::Matrix<double, 1, 1> z;
  z << std::nan("");
  CHECK(kf.update(z).status == Status::invalid_input);
  unchanged();
  z << 1e300;  // no unit within the exponent limits holds it
  CHECK(kf.update(z).status == Status::saturated);  // retried in coarser units, then restored
  unchanged();
  CHECK((kf.scaling_warnings() & microkf::retried) != 0);
  // And the filter goes on from there.
  CHECK(kf.predict() == Status::ok);
  // An outlier just beyond the measurement's unit is retried in coarser units and then fits:
  // ok, with the warning, and the overflow flag as the caller had it.
  microkf::clear_overflow_flag();
  kf.clear_scaling_warnings();
  z << 1.5 * std::ldexp(1.0, 15 + kf.measurement_exponent(0));
  CHECK(kf.update(z).status == Status::ok);
  CHECK((kf.scaling_warnings() & microkf::retried) != 0);
  CHECK_FALSE(microkf::overflow_flag());
}

TEST_CASE("Scaled KF: a variance or noise the format cannot resolve raises a warning") {
  // The variance of a constant falls from 1e4 to 1 / 4000 (2^25): with the units fixed at
  // set-up (schedule off) it sinks to about an ulp and the filter says so; with the schedule the
  // units follow it and the result is double's.
  microkf::LinearModel<1, 1, 0> m;
  m.F << 1;
  m.Q << 0;
  m.H << 1;
  m.R << 1;
  microkf::ScalingOptions off;
  off.schedule = false;
  using F = Scaled<microkf::KalmanFilter<q16_16, 1, 1, 0>>;
  const auto x0 = Eigen::Matrix<double, 1, 1>::Zero().eval();
  const auto P0 = Eigen::Matrix<double, 1, 1>::Constant(1e4).eval();
  F fixed(m, x0, P0, {}, off), moving(m, x0, P0);
  const int updates = 4000;
  for (int k = 0; k < updates; ++k) {
    Eigen::Matrix<double, 1, 1> z;
    z << 1.0;
    REQUIRE(fixed.predict() == Status::ok);
    REQUIRE(fixed.update(z).ok());
    REQUIRE(moving.predict() == Status::ok);
    REQUIRE(moving.update(z).ok());
  }
  INFO("fixed: P~ raw " << fixed.P_stored()(0, 0).raw() << " e " << fixed.state_exponent(0) << " c " << fixed.covariance_exponent());
  CHECK((fixed.scaling_warnings() & microkf::variance_low) != 0);
  CHECK(moving.scaling_warnings() == microkf::scaling_ok);
  CHECK(moving.P()(0, 0) == Approx(1.0 / (1e-4 + updates)).epsilon(1e-4));

  // R 2^30 times below P0: R~ rounds to nothing in the units P0 needs (one update cannot
  // follow a fall of 2^30); noise_low says so.
  m.R << 1e-6;
  F sharp(m, x0, Eigen::Matrix<double, 1, 1>::Constant(1e3).eval());
  Eigen::Matrix<double, 1, 1> z;
  z << 1.0;
  sharp.predict();
  sharp.update(z);
  CHECK((sharp.scaling_warnings() & microkf::noise_low) != 0);
}

TEST_CASE("Scaled KF: the gate, this call's R and hand-fixed units behave as on the plain filter") {
  // kf_cv1d's model: the gate threshold is converted to the covariance unit (NIS~ = NIS 2^-c),
  // so the scaled q16_16 filter rejects the same innovations as double.
  const auto c = microkf_test::load_oracle("kf_cv1d.json");
  const auto model = microkf_test::linear_model_of<2, 1, 0>(c);
  const Eigen::Vector2d x0 = c.x0;
  const Eigen::Matrix2d P0 = c.P0;
  microkf::FilterOptions gated;
  gated.gate_threshold = microkf::chi_square_99[1];
  Scaled<microkf::KalmanFilter<q16_16, 2, 1, 0>> fixed(model, x0, P0, gated);
  Scaled<microkf::KalmanFilter<double, 2, 1, 0>> reference(model, x0, P0, gated);
  int rejected = 0;
  for (const auto& s : c.steps) {
    REQUIRE(fixed.predict() == Status::ok);
    REQUIRE(reference.predict() == Status::ok);
    Eigen::Matrix<double, 1, 1> z = *s.z;
    if (s.k % 10 == 5) z(0) += 40.0;  // 40 against sigma_S ~ 2.5: far outside the gate
    const auto a = fixed.update(z);
    const auto b = reference.update(z);
    CHECK(a.status == b.status);
    rejected += b.status == Status::rejected_by_gate;
    CHECK(std::fabs(fixed.x()(0) - reference.x()(0)) <= 0.01 * std::sqrt(reference.P()(0, 0)));
  }
  CHECK(rejected >= 5);  // the five injected outliers (and whatever double rejects too)

  // This call's R, as double and as words, against the plain double filter on the same R.
  Scaled<microkf::KalmanFilter<q16_16, 2, 1, 0>> per_call(model, x0, P0);
  Scaled<microkf::KalmanFilter<q16_16, 2, 1, 0>> words(model, x0, P0);
  microkf::KalmanFilter<double, 2, 1, 0> plain(x0, P0);
  for (const auto& s : c.steps) {
    const double r = s.k % 2 ? 1.0 : 9.0;  // a sensor whose noise changes every step
    Eigen::Matrix<double, 1, 1> z = *s.z, R;
    R << r;
    REQUIRE(per_call.predict() == Status::ok);
    REQUIRE(words.predict() == Status::ok);
    plain.predict(model.F, model.Q);
    REQUIRE(per_call.update(z, R).ok());
    Eigen::Matrix<q16_16, 1, 1> zw, Rw;
    zw << q16_16(z(0) / 128.0);  // z = word 2^7, R = word 2^3: the words need not be in unit 1
    Rw << q16_16(r / 8.0);
    REQUIRE(words.update_raw(zw, 7, Rw, 3).ok());
    plain.update(model.H, R, z);
    CHECK(std::fabs(per_call.x()(0) - plain.x()(0)) <= 1e-3 * std::sqrt(plain.P()(0, 0)));
    CHECK(std::fabs(words.x()(0) - plain.x()(0)) <= 1e-3 * std::sqrt(plain.P()(0, 0)));
  }

  // A unit fixed by hand stays where it was put; released, the schedule moves it again.
  Scaled<microkf::KalmanFilter<q16_16, 2, 1, 0>> pinned(model, x0, P0);
  REQUIRE(pinned.fix_state_exponent(1, 4) == Status::ok);
  CHECK(std::fabs(pinned.x()(1) - 0.5) <= 1e-4);  // x0 re-expressed exactly in the new unit
  for (const auto& s : c.steps) {
    REQUIRE(pinned.predict() == Status::ok);
    REQUIRE(pinned.update(Eigen::Matrix<double, 1, 1>(*s.z)).ok());
    CHECK(pinned.state_exponent(1) == 4);
  }
  CHECK(std::fabs(pinned.x()(0) - c.steps.back().x_post(0)) <= 0.1 * std::sqrt(c.steps.back().P_post(0, 0)));
  CHECK(pinned.fix_state_exponent(0, -20) == Status::saturated);  // x0 ~ 70 does not fit 2^-20
  CHECK(pinned.state_exponent(0) != -20);
  pinned.release_state_exponent(1);
  REQUIRE(pinned.predict() == Status::ok);
  REQUIRE(pinned.update(Eigen::Matrix<double, 1, 1>(*c.steps.back().z)).ok());
  CHECK(pinned.state_exponent(1) < 4);  // refined towards its variance
}
