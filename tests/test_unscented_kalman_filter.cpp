// UnscentedKalmanFilter on double against FilterPy, step by step, and its failure statuses.
//
// The reference is ukf_range_a0.1_b2_k3mn.json (FilterPy master). Every predict and update is
// compared: the sigma points drawn for predict, the propagated points, the re-drawn points the
// update uses, h of them, x and P before and after the update, y, S, K, NIS and the
// log-likelihood. Tolerances: the file's tolerance_hint (1e-9 norm-wise relative) for every
// array; y row-wise against the scale of z (y = z - z^ cancels, README "Tolerances").
// The filter follows FilterPy's operation order, so the run is expected to agree to the last bit
// on x86-64 with glibc; the test requires the documented 1e-9 and prints what it reached.
//
// This translation unit is compiled with -ffp-contract=off (tests/CMakeLists.txt): FilterPy's
// numbers come from separate IEEE multiplies and adds, and a fused multiply-add on an FMA target
// would move the last bits.
#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>

#include "test_unscented_kalman_filter_models.hpp"

#include <microkf/unscented_kalman_filter.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace {

using microkf::SigmaPointConvention;
using microkf::Status;
using microkf_test::OracleCase;
using microkf_test::relative_deviation;

constexpr int N = 4;
using Filter = microkf::UnscentedKalmanFilter<double, N, 2>;
using State = Filter::State;
using Cov = Filter::Covariance;

/// A (2n+1) x k JSON array of sigma points as the filter's k x (2n+1) layout.
Eigen::MatrixXd points(const microkf_test::OracleStep& s, const char* key) {
  return microkf_test::to_matrix((*s.raw)[key]).transpose();
}

/// Counts elements that differ in any bit.
template <class A, class B>
int bit_differences(const A& a, const B& b) {
  int n = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double x = a(i, j), y = b(i, j);
      n += std::memcmp(&x, &y, sizeof x) != 0;
    }
  return n;
}

struct RangeSetup {
  OracleCase oc = microkf_test::load_oracle("ukf_range_a0.1_b2_k3mn.json");
  ukf_models::RangeProcess<double> process;
  ukf_models::RangeMeasurement<double> sensor;
  microkf::MerweSigmaPoints<double> points;

  RangeSetup() {
    process.q = microkf_test::to_scalar<double, 4, 4>(oc.Q);
    sensor.r = microkf_test::to_scalar<double, 2, 2>(oc.R);
    const auto& sp = oc.doc["sigma_points"];
    points = {sp["alpha"].number(), sp["beta"].number(), sp["kappa"].number()};
  }
  Filter make(const microkf::FilterOptions& options) const {
    Filter f(microkf_test::to_scalar<double, 4, 1>(oc.x0), microkf_test::to_scalar<double, 4, 4>(oc.P0),
             points, options);
    // The stored weights, as the README recommends (also checked equal to ours below).
    const auto& sp = oc.doc["sigma_points"];
    f.set_weights(microkf_test::to_scalar<double, 9, 1>(microkf_test::to_matrix(sp["Wm"])),
                  microkf_test::to_scalar<double, 9, 1>(microkf_test::to_matrix(sp["Wc"])));
    return f;
  }
};

/// FilterPy's settings: every element in FilterPy's association (no symmetrisation), and the
/// log-likelihood requested.
microkf::FilterOptions filterpy_options() {
  microkf::FilterOptions o;
  o.symmetrize = false;
  o.compute_log_likelihood = true;
  return o;
}

} // namespace

TEST_CASE("Merwe weights equal FilterPy's stored Wm and Wc bit for bit", "[ukf][oracle]") {
  const RangeSetup s;
  const auto w = s.points.weights<N>();
  const auto& sp = s.oc.doc["sigma_points"];
  const Eigen::MatrixXd wm = microkf_test::to_matrix(sp["Wm"]);
  const Eigen::MatrixXd wc = microkf_test::to_matrix(sp["Wc"]);
  CHECK(bit_differences(w.mean, wm) == 0);
  CHECK(bit_differences(w.covariance, wc) == 0);
  CHECK(s.points.lambda<N>() == sp["lambda"].number());
}

TEST_CASE("UKF replays FilterPy master on the range-bearing case at every step", "[ukf][oracle]") {
  const RangeSetup s;
  Filter f = s.make(filterpy_options());
  const OracleCase& oc = s.oc;
  REQUIRE(oc.steps.size() == 50);

  double worst[13] = {};
  int bits_off = 0, elements = 0;
  const char* names[13] = {"sigmas_predict", "sigmas_f", "sigmas_update", "sigmas_h", "x_prior",
                           "P_prior", "x_post", "P_post", "y", "S", "K", "NIS", "loglik"};
  for (const auto& st : oc.steps) {
    INFO("step k = " << st.k);
    Filter::PredictTrace pt;
    REQUIRE(f.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt, &pt) == Status::ok);
    const Eigen::MatrixXd sp = points(st, "sigmas_predict"), sf = points(st, "sigmas_f");
    const double dev_pre[6] = {
        relative_deviation(pt.sigma_points, sp, microkf_test::max_abs(sp)),
        relative_deviation(pt.propagated, sf, microkf_test::max_abs(sf)),
        0, 0,
        relative_deviation(f.x(), st.x_prior, microkf_test::max_abs(st.x_prior)),
        relative_deviation(f.P(), st.P_prior, microkf_test::max_abs(st.P_prior))};
    bits_off += bit_differences(pt.sigma_points, sp) + bit_differences(pt.propagated, sf) +
                bit_differences(f.x(), st.x_prior) + bit_differences(f.P(), st.P_prior);

    REQUIRE(st.z.has_value());
    Filter::UpdateTrace<2> ut;
    const Eigen::Vector2d z = microkf_test::to_scalar<double, 2, 1>(*st.z);
    const auto r = f.update(s.sensor, z, &ut);
    REQUIRE(r.status == Status::ok);
    const Eigen::MatrixXd su = points(st, "sigmas_update"), sh = points(st, "sigmas_h");
    double dy = 0;
    for (int i = 0; i < 2; ++i) dy = std::max(dy, std::abs(r.innovation(i) - st.y(i)) / std::abs(z(i)));
    const double dev[13] = {
        dev_pre[0], dev_pre[1],
        relative_deviation(ut.sigma_points, su, microkf_test::max_abs(su)),
        relative_deviation(ut.measured, sh, microkf_test::max_abs(sh)),
        dev_pre[4], dev_pre[5],
        relative_deviation(f.x(), st.x_post, microkf_test::max_abs(st.x_post)),
        relative_deviation(f.P(), st.P_post, microkf_test::max_abs(st.P_post)),
        dy,
        relative_deviation(r.S, st.S, microkf_test::max_abs(st.S)),
        relative_deviation(ut.gain, st.K, microkf_test::max_abs(st.K)),
        std::abs(r.nis - st.nis) / st.nis,
        std::abs(r.log_likelihood - st.log_likelihood) / std::abs(st.log_likelihood)};
    bits_off += bit_differences(ut.sigma_points, su) + bit_differences(ut.measured, sh) +
                bit_differences(f.x(), st.x_post) + bit_differences(f.P(), st.P_post) +
                bit_differences(r.innovation, st.y) + bit_differences(r.S, st.S) +
                bit_differences(ut.gain, st.K);
    elements += 4 * 9 * 4 + 9 * 2 + 2 * (4 + 16) + 2 + 4 + 8;

    // tolerance_hint: 1e-9 norm-wise relative on x and P; the same bound on the sigma points,
    // S and K (crosscheck: an independent float64 implementation stays below 6e-13 on all of
    // them), y row-wise against |z|.
    for (int i = 0; i < 11; ++i) {
      INFO(names[i]);
      CHECK(dev[i] <= 1e-9);
    }
    // NIS = y^T S^-1 y inherits y's relative error twice: y's bearing row is ~1e-2 of z's, so
    // 1e-9 of |z| is ~1e-7 of |y|; FilterPy also squares sqrt(NIS), one more rounding.
    CHECK(dev[11] <= 2e-7);
    // Log-likelihood: ours is the plain Cholesky density, FilterPy's an eigh pseudo-density;
    // the crosscheck puts the two 1.1e-11 apart (absolute, on values of order 1).
    CHECK(std::abs(r.log_likelihood - st.log_likelihood) <= 1e-10);
    for (int i = 0; i < 13; ++i) worst[i] = std::max(worst[i], dev[i]);
  }
  std::printf("UKF range double vs FilterPy master: %d of %d elements differ in any bit\n", bits_off,
              elements);
  for (int i = 0; i < 13; ++i) std::printf("  %-15s max rel dev %.3g\n", names[i], worst[i]);
}

TEST_CASE("UKF with default options (symmetrised P) stays within the tolerance hint", "[ukf][oracle]") {
  const RangeSetup s;
  microkf::FilterOptions o;
  o.compute_log_likelihood = true;
  REQUIRE(o.symmetrize);
  Filter f = s.make(o);
  double worst = 0;
  for (const auto& st : s.oc.steps) {
    REQUIRE(f.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt) == Status::ok);
    worst = std::max(worst, relative_deviation(f.x(), st.x_prior, microkf_test::max_abs(st.x_prior)));
    worst = std::max(worst, relative_deviation(f.P(), st.P_prior, microkf_test::max_abs(st.P_prior)));
    REQUIRE(f.update(s.sensor, microkf_test::to_scalar<double, 2, 1>(*st.z)).ok());
    worst = std::max(worst, relative_deviation(f.x(), st.x_post, microkf_test::max_abs(st.x_post)));
    worst = std::max(worst, relative_deviation(f.P(), st.P_post, microkf_test::max_abs(st.P_post)));
    CHECK(f.P() == f.P().transpose());  // exactly symmetric
  }
  // FilterPy's P is asymmetric by ~6e-15 max|P|; mirroring the lower triangle moves the sigma
  // points by that much, which alpha = 0.1 amplifies ~1e2: far inside 1e-9.
  CHECK(worst <= 1e-9);
  std::printf("UKF range double, symmetrised: max rel dev of x, P %.3g\n", worst);
}

TEST_CASE("FilterPy 1.4.5 convention: differs from master by ~1e-4 and is self-consistent",
          "[ukf][oracle]") {
  const RangeSetup s;
  Filter master = s.make(filterpy_options());
  Filter release = s.make(filterpy_options());
  release.set_convention(SigmaPointConvention::propagated_points);
  REQUIRE(release.convention() == SigmaPointConvention::propagated_points);
  double dev_x = 0;
  for (const auto& st : s.oc.steps) {
    Filter::PredictTrace pt;
    REQUIRE(release.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt, &pt) == Status::ok);
    REQUIRE(master.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt) == Status::ok);
    const Eigen::Vector2d z = microkf_test::to_scalar<double, 2, 1>(*st.z);
    Filter::UpdateTrace<2> ut;
    REQUIRE(release.update(s.sensor, z, &ut).ok());
    // Consistency with its own convention: the update used exactly the propagated points.
    CHECK(bit_differences(ut.sigma_points, pt.propagated) == 0);
    REQUIRE(master.update(s.sensor, z).ok());
    dev_x = std::max(dev_x, relative_deviation(release.x(), st.x_post, microkf_test::max_abs(st.x_post)));
    // Master stays on FilterPy master throughout.
    CHECK(relative_deviation(master.x(), st.x_post, microkf_test::max_abs(st.x_post)) <= 1e-9);
  }
  // crosscheck.other_redraw_convention_deviation.x_post.max_rel = 1.30e-4: an independent
  // implementation of the 1.4.5 convention lands there too. Require the same magnitude (well
  // above any round-off, and not a different bug of larger size).
  const double expected =
      s.oc.doc["crosscheck"]["other_redraw_convention_deviation"]["deviation"]["x_post"]["max_rel"].number();
  std::printf("UKF 1.4.5 convention vs FilterPy master: max rel dev x_post %.4g (crosscheck %.4g)\n",
              dev_x, expected);
  CHECK(dev_x > 1e-5);
  CHECK(std::abs(dev_x - expected) <= 0.01 * expected);
}

TEST_CASE("1.4.5 convention: a second update reuses the propagated points", "[ukf]") {
  const RangeSetup s;
  Filter f = s.make(filterpy_options());
  f.set_convention(SigmaPointConvention::propagated_points);
  const auto& st = s.oc.steps[0];
  Filter::PredictTrace pt;
  REQUIRE(f.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt, &pt) == Status::ok);
  const Eigen::Vector2d z = microkf_test::to_scalar<double, 2, 1>(*st.z);
  Filter::UpdateTrace<2> u1, u2;
  REQUIRE(f.update(s.sensor, z, &u1).ok());
  // The stale points count the same measurement twice: P - K S K^T may then lose a variance,
  // which the filter must report (not_positive_definite) without touching the state.
  const State x_before = f.x();
  const Filter::Covariance P_before = f.P();
  const Status second = f.update(s.sensor, z, &u2).status;
  INFO("second update: " << microkf::to_string(second));
  CHECK((second == Status::ok || second == Status::not_positive_definite));
  if (second != Status::ok) {
    CHECK(bit_differences(f.x(), x_before) == 0);
    CHECK(bit_differences(f.P(), P_before) == 0);
  }
  CHECK(bit_differences(u2.sigma_points, pt.propagated) == 0);

  // The master convention draws from the current (x, P) at each update instead.
  Filter g = s.make(filterpy_options());
  REQUIRE(g.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt) == Status::ok);
  REQUIRE(g.update(s.sensor, z, &u1).ok());
  const State x1 = g.x();
  REQUIRE(g.update(s.sensor, z, &u2).ok());
  CHECK(u2.sigma_points.col(0) == x1);
}

namespace {

/// The edge_ukf_nonpd_P.json tilt setup (n = 2, m = 2, p = 1).
struct NonPdSetup {
  microkf_test::json::Value doc = microkf_test::json::parse_file(microkf_test::data_path("edge_ukf_nonpd_P.json"));
  using F2 = microkf::UnscentedKalmanFilter<double, 2, 2, 1>;
  ukf_models::TiltProcess<double> process;
  ukf_models::TiltMeasurement<double> sensor;
  F2::State x0;
  F2::Covariance P0;
  microkf::MerweSigmaPoints<double> points;
  NonPdSetup() {
    process.q = microkf_test::to_scalar<double, 2, 2>(microkf_test::to_matrix(doc["Q"]));
    sensor.r = microkf_test::to_scalar<double, 2, 2>(microkf_test::to_matrix(doc["R"]));
    sensor.g = doc["model"]["g"].number();
    x0 = microkf_test::to_scalar<double, 2, 1>(microkf_test::to_matrix(doc["x0"]));
    P0 = microkf_test::to_scalar<double, 2, 2>(microkf_test::to_matrix(doc["P0"]));
    const auto& sp = doc["sigma_points"];
    points = {sp["alpha"].number(), sp["beta"].number(), sp["kappa"].number()};
  }
};

template <class Filt>
bool state_bits_equal(const Filt& f, const typename Filt::State& x, const typename Filt::Covariance& P) {
  return std::memcmp(f.x().data(), x.data(), sizeof(x)) == 0 &&
         std::memcmp(f.P().data(), P.data(), sizeof(P)) == 0;
}

} // namespace

TEST_CASE("Singular P0 (edge_ukf_nonpd_P): predict reports not_positive_definite, state untouched",
          "[ukf][oracle][edge]") {
  const NonPdSetup s;
  // FilterPy raised in predict: the file records the exception and no completed step.
  REQUIRE(s.doc["summary"]["n_steps_completed"].number() == 0);
  REQUIRE(s.doc["steps"][0].has("exception"));
  const auto& st = s.doc["steps"][0];
  const Eigen::Matrix<double, 1, 1> u = microkf_test::to_scalar<double, 1, 1>(microkf_test::to_matrix(st["u"]));
  const double dt = st["dt"].number();
  for (auto convention : {SigmaPointConvention::redraw_before_update, SigmaPointConvention::propagated_points}) {
    for (bool sym : {false, true}) {
      microkf::FilterOptions o;
      o.symmetrize = sym;
      NonPdSetup::F2 f(s.x0, s.P0, s.points, o);
      f.set_convention(convention);
      CHECK(f.predict(s.process, u, dt) == Status::not_positive_definite);
      CHECK(state_bits_equal(f, s.x0, s.P0));
      // The update draws from the same P: it fails the same way, also leaving the state alone.
      const Eigen::Vector2d z = microkf_test::to_scalar<double, 2, 1>(microkf_test::to_matrix(st["z"]));
      CHECK(f.update(s.sensor, z).status == Status::not_positive_definite);
      CHECK(state_bits_equal(f, s.x0, s.P0));
      // The 1.4.5 linear predict needs sigma points too; the master one does not.
      const NonPdSetup::F2::TransitionMatrix F = microkf_test::to_scalar<double, 2, 2>(microkf_test::to_matrix(s.doc["model"]["F"]));
      const NonPdSetup::F2::InputMatrix B = microkf_test::to_scalar<double, 2, 1>(microkf_test::to_matrix(s.doc["model"]["B"]));
      const Status lin = f.predict(F, B, u, s.process.q);
      if (convention == SigmaPointConvention::propagated_points) {
        CHECK(lin == Status::not_positive_definite);
        CHECK(state_bits_equal(f, s.x0, s.P0));
      } else {
        CHECK(lin == Status::ok);  // F P F^T + Q is positive definite again
      }
    }
  }
}

TEST_CASE("Invalid inputs are rejected and leave x and P bit-identical", "[ukf][edge]") {
  const NonPdSetup s;
  NonPdSetup::F2::Covariance P0;
  P0 << 0.01, 0.001, 0.001, 0.02;
  NonPdSetup::F2 f(s.x0, P0, s.points);
  const Eigen::Matrix<double, 1, 1> u(0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  CHECK(f.predict(s.process, u, 0.0) == Status::invalid_input);
  CHECK(f.predict(s.process, u, -0.01) == Status::invalid_input);
  CHECK(f.predict(s.process, u, nan) == Status::invalid_input);
  CHECK(f.predict(s.process, u, inf) == Status::invalid_input);
  CHECK(f.predict(s.process, Eigen::Matrix<double, 1, 1>(nan), 0.01) == Status::invalid_input);
  auto bad_q = s.process;
  bad_q.q(1, 1) = inf;
  CHECK(f.predict(bad_q, u, 0.01) == Status::invalid_input);
  CHECK(state_bits_equal(f, s.x0, P0));

  CHECK(f.update(s.sensor, Eigen::Vector2d(nan, 9.8)).status == Status::invalid_input);
  CHECK(f.update(s.sensor, Eigen::Vector2d(0.0, -inf)).status == Status::invalid_input);
  auto bad_r = s.sensor;
  bad_r.r(0, 0) = nan;
  CHECK(f.update(bad_r, Eigen::Vector2d(0.0, 9.8)).status == Status::invalid_input);
  auto bad_h = s.sensor;
  bad_h.g = inf;  // h returns +-inf / NaN
  CHECK(f.update(bad_h, Eigen::Vector2d(0.0, 9.8)).status == Status::invalid_input);
  CHECK(state_bits_equal(f, s.x0, P0));

  NonPdSetup::F2::TransitionMatrix F;
  F << 1, -0.01, 0, 1;
  NonPdSetup::F2::TransitionMatrix bad_f = F;
  bad_f(0, 1) = nan;
  CHECK(f.predict(bad_f, s.process.q) == Status::invalid_input);
  CHECK(f.predict(F, NonPdSetup::F2::InputMatrix(nan, 0), u, s.process.q) == Status::invalid_input);
  CHECK(state_bits_equal(f, s.x0, P0));

  // A valid step still works afterwards.
  CHECK(f.predict(s.process, u, 0.01) == Status::ok);
  CHECK(f.update(s.sensor, Eigen::Vector2d(0.05, 9.8)).ok());
}

TEST_CASE("Chi-square gate rejects an outlier and leaves the state untouched", "[ukf][gate]") {
  const RangeSetup s;
  microkf::FilterOptions o = filterpy_options();
  o.gate_threshold = 13.8155;  // chi-square, 2 degrees of freedom, p = 0.999
  Filter f = s.make(o);
  const auto& st = s.oc.steps[0];
  REQUIRE(f.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt) == Status::ok);
  const State x = f.x();
  const Cov P = f.P();
  Eigen::Vector2d z = microkf_test::to_scalar<double, 2, 1>(*st.z);
  z(0) += 1000.0;
  const auto r = f.update(s.sensor, z);
  CHECK(r.status == Status::rejected_by_gate);
  CHECK(r.nis > o.gate_threshold);
  CHECK(r.innovation(0) > 900.0);  // statistics are reported for the rejected update
  CHECK(state_bits_equal(f, x, P));
  // The unmodified measurement passes the gate and matches FilterPy (NIS 0.92 < 13.8).
  const auto ok = f.update(s.sensor, microkf_test::to_scalar<double, 2, 1>(*st.z));
  CHECK(ok.ok());
  CHECK(relative_deviation(f.x(), st.x_post, microkf_test::max_abs(st.x_post)) <= 1e-9);
}

TEST_CASE("Log-likelihood is NaN unless requested", "[ukf]") {
  const RangeSetup s;
  microkf::FilterOptions o;  // compute_log_likelihood defaults to false
  Filter f = s.make(o);
  const auto& st = s.oc.steps[0];
  REQUIRE(f.predict(s.process, Eigen::Matrix<double, 0, 1>(), st.dt) == Status::ok);
  const auto r = f.update(s.sensor, microkf_test::to_scalar<double, 2, 1>(*st.z));
  CHECK(r.ok());
  CHECK(std::isnan(r.log_likelihood));
  CHECK(std::abs(r.nis - st.nis) <= 2e-7 * st.nis);
}
