// Every non-ok step reports why and leaves x and P bit-identical (compared with memcmp), on
// every scalar: NaN/Inf in z, u, F, Q, dt; dt <= 0; a non-positive-definite S; fixed-point
// saturation. Also the chi-square gate on the outlier reference file.
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/detail/chi_square_gate.hpp>
#include <microkf/scalar/counted.hpp>
#include <microkf/scalar/fixed.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>

#include <cstring>
#include <limits>
#include <vector>

using microkf::FilterOptions;
using microkf::Status;

namespace {

/// The filter's x and P as raw bytes, to prove a failed step changed nothing at all.
template <class Filter>
std::vector<unsigned char> snapshot(const Filter& f) {
  using T = typename Filter::Scalar;
  std::vector<unsigned char> b(sizeof(T) * (Filter::states + Filter::states * Filter::states));
  std::memcpy(b.data(), f.x().data(), sizeof(T) * Filter::states);
  std::memcpy(b.data() + sizeof(T) * Filter::states, f.P().data(),
              sizeof(T) * Filter::states * Filter::states);
  return b;
}

template <class T>
using KF2 = microkf::KalmanFilter<T, 2, 1, 1>;

template <class T>
struct Cv {
  Eigen::Matrix<T, 2, 2> F, Q;
  Eigen::Matrix<T, 2, 1> B;
  Eigen::Matrix<T, 1, 2> H;
  Eigen::Matrix<T, 1, 1> R, z;
  Eigen::Matrix<T, 1, 1> u;
  Cv() {
    F << T(1.0), T(0.0625), T(0.0), T(1.0);
    Q << T(0.001), T(0.0), T(0.0), T(0.002);
    B << T(0.002), T(0.0625);
    H << T(1.0), T(0.0);
    R << T(0.04);
    z << T(0.3);
    u << T(0.25);
  }
};

/// Values of T that are not 1 (q1_31 cannot hold 1.0; 0.5 keeps every case in range).
template <class T>
KF2<T> make_filter() {
  Eigen::Matrix<T, 2, 1> x0;
  x0 << T(0.1), T(-0.05);
  Eigen::Matrix<T, 2, 2> P0;
  P0 << T(0.5), T(0.01), T(0.01), T(0.25);
  return KF2<T>(x0, P0);
}

template <class T>
T not_a_number() {
  return T(std::numeric_limits<double>::quiet_NaN());
}
template <class T>
T infinity() {
  return T(std::numeric_limits<double>::infinity());
}

} // namespace

TEMPLATE_TEST_CASE("a non-ok step leaves x and P bit-identical", "[status]", double, float,
                   microkf::q16_16, microkf::q1_31, microkf::Counted<double>) {
  using T = TestType;
  // q1_31: 1.0 saturates to 1 - 2^-31 when the test builds F and H; that is the test's input,
  // not the filter's doing, so clear the flag before each step.
  Cv<T> m;
  KF2<T> kf = make_filter<T>();
  microkf::clear_overflow_flag();
  REQUIRE(kf.predict(m.F, m.B, m.u, m.Q) == Status::ok);
  REQUIRE(kf.update(m.H, m.R, m.z).status == Status::ok);
  const auto before = snapshot(kf);

  SECTION("S not positive definite") {
    Eigen::Matrix<T, 1, 1> R;
    R << T(-0.9);  // H P H^T + R < 0
    const auto r = kf.update(m.H, R, m.z);
    CHECK(r.status == Status::not_positive_definite);
    CHECK(snapshot(kf) == before);
    // A singular 2 x 2 S = diag(s, 0): the second row measures nothing, noise-free. (R2(0,0)
    // keeps the first row's gain below 1, so q1_31 reaches the second row.)
    Eigen::Matrix<T, 2, 2> R2 = Eigen::Matrix<T, 2, 2>::Zero();
    R2(0, 0) = T(0.5);
    Eigen::Matrix<T, 2, 2> H2 = Eigen::Matrix<T, 2, 2>::Zero();
    H2(0, 0) = T(0.5);
    const auto r2 = kf.update(H2, R2, Eigen::Matrix<T, 2, 1>::Zero().eval());
    CHECK(r2.status == Status::not_positive_definite);
    CHECK(snapshot(kf) == before);
    FilterOptions seq;
    seq.sequential_update = true;
    kf.set_options(seq);
    CHECK(kf.update(H2, R2, Eigen::Matrix<T, 2, 1>::Zero().eval()).status ==
          Status::not_positive_definite);
    CHECK(snapshot(kf) == before);
  }

  if constexpr (!microkf::is_fixed_point_v<T>) {
    SECTION("NaN or infinity in z, u, F, Q, H, R") {
      Eigen::Matrix<T, 1, 1> bad;
      for (const T v : {not_a_number<T>(), infinity<T>(), -infinity<T>()}) {
        bad << v;
        CHECK(kf.update(m.H, m.R, bad).status == Status::invalid_input);
        CHECK(kf.predict(m.F, m.B, bad, m.Q) == Status::invalid_input);
        Eigen::Matrix<T, 2, 2> F = m.F, Q = m.Q;
        F(0, 1) = v;
        Q(1, 1) = v;
        CHECK(kf.predict(F, m.Q) == Status::invalid_input);
        CHECK(kf.predict(m.F, Q) == Status::invalid_input);
        Eigen::Matrix<T, 1, 2> H = m.H;
        H(0, 1) = v;
        CHECK(kf.update(H, m.R, m.z).status == Status::invalid_input);
        CHECK(kf.update(m.H, bad, m.z).status == Status::invalid_input);
        CHECK(snapshot(kf) == before);
      }
    }
  }

  if constexpr (microkf::is_fixed_point_v<T>) {
    SECTION("saturation in predict and update") {
      Eigen::Matrix<T, 2, 2> F;  // F P F^T leaves the format's range
      F << T(0.75), T(0.75), T(0.0), T(0.75);
      Eigen::Matrix<T, 2, 2> Q = Eigen::Matrix<T, 2, 2>::Zero();
      Eigen::Matrix<T, 2, 2> big;
      const double top = microkf::to_double(T::from_raw(0x7fffffff));
      big << T(0.9 * top), T(0.0), T(0.0), T(0.9 * top);
      KF2<T> f2(kf.x(), big);
      const auto before2 = snapshot(f2);
      microkf::clear_overflow_flag();
      CHECK(f2.predict(F + F, Q) == Status::saturated);
      CHECK(snapshot(f2) == before2);
      // S = H P H^T + R beyond the range.
      Eigen::Matrix<T, 1, 1> R;
      R << T(0.5 * top);
      CHECK(f2.update(m.H, R, m.z).status == Status::saturated);
      CHECK(snapshot(f2) == before2);
      // The caller's sticky flag survives, and a step starts clean.
      microkf::raise_overflow_flag();
      CHECK(kf.predict(m.F, m.Q) == Status::ok);
      CHECK(microkf::overflow_flag());
      microkf::clear_overflow_flag();
    }
  }
}

namespace {
template <class T>
struct StepProcess {
  using State = Eigen::Matrix<T, 2, 1>;
  using Input = Eigen::Matrix<T, 0, 1>;
  Eigen::Matrix<T, 2, 2> jacobian(const State&, const Input&, const T& dt) const {
    Eigen::Matrix<T, 2, 2> F;
    F << T(0.75), dt, T(0.0), T(0.75);
    return F;
  }
  State f(const State& x, const Input& u, const T& dt) const { return jacobian(x, u, dt) * x; }
  Eigen::Matrix<T, 2, 2> noise(const T&) const {
    Eigen::Matrix<T, 2, 2> Q = Eigen::Matrix<T, 2, 2>::Zero();
    Q(0, 0) = Q(1, 1) = T(0.01);
    return Q;
  }
};
} // namespace

TEMPLATE_TEST_CASE("EKF model steps reject a bad dt", "[status]", double, float, microkf::q16_16,
                   microkf::q1_31) {
  using T = TestType;
  Eigen::Matrix<T, 2, 1> x0;
  x0 << T(0.1), T(0.2);
  Eigen::Matrix<T, 2, 2> P0 = Eigen::Matrix<T, 2, 2>::Zero();
  P0(0, 0) = P0(1, 1) = T(0.25);
  microkf::ExtendedKalmanFilter<T, 2, 1> ekf(x0, P0);
  StepProcess<T> p;
  const auto before = snapshot(ekf);
  CHECK(ekf.predict(p, T(0.0)) == Status::invalid_input);
  CHECK(ekf.predict(p, T(-0.125)) == Status::invalid_input);
  if constexpr (!microkf::is_fixed_point_v<T>) {
    CHECK(ekf.predict(p, not_a_number<T>()) == Status::invalid_input);
    CHECK(ekf.predict(p, infinity<T>()) == Status::invalid_input);
  }
  CHECK(snapshot(ekf) == before);
  CHECK(ekf.predict(p, T(0.125)) == Status::ok);
  CHECK_FALSE(snapshot(ekf) == before);
}

TEMPLATE_TEST_CASE("the gate rejects both outliers of edge_kf_outlier and nothing else", "[gate]",
                   double, float, microkf::q16_16) {
  // Q1.31 is absent: its NIS saturates at 1, below any useful chi-square threshold (see
  // FilterOptions::gate_threshold).
  using T = TestType;
  using KF = microkf::KalmanFilter<T, 2, 1>;
  const auto c = microkf_test::load_oracle("edge_kf_outlier.json");
  FilterOptions gated;
  gated.gate_threshold = microkf::chi_square_999[1];
  auto x0 = microkf_test::to_scalar<T, 2, 1>(c.x0);
  auto P0 = microkf_test::to_scalar<T, 2, 2>(c.P0);
  KF kf(x0, P0, gated), reference(x0, P0);  // reference: no gate, no update at k = 25, 40
  const auto F = microkf_test::to_scalar<T, 2, 2>(*c.F), Q = microkf_test::to_scalar<T, 2, 2>(c.Q);
  const auto H = microkf_test::to_scalar<T, 1, 2>(*c.H);
  const auto R = microkf_test::to_scalar<T, 1, 1>(c.R);
  std::vector<int> rejected;
  for (const auto& s : c.steps) {
    REQUIRE(kf.predict(F, Q) == Status::ok);
    REQUIRE(reference.predict(F, Q) == Status::ok);
    const auto before = snapshot(kf);
    const auto z = microkf_test::to_scalar<T, 1, 1>(*s.z);  // 1e12 saturates in q16_16: fine
    const auto r = kf.update(H, R, z);
    if (r.status == Status::rejected_by_gate) {
      rejected.push_back(s.k);
      CHECK(snapshot(kf) == before);
      CHECK(microkf::to_double(r.nis) > microkf::chi_square_999[1]);
    } else {
      CHECK(r.status == Status::ok);
      REQUIRE(reference.update(H, R, z).status == Status::ok);
    }
    if (s.k < 25) {  // before the first outlier the gated run is FilterPy's run
      CHECK(microkf_test::max_abs_diff(microkf_test::to_double(kf.x()), s.x_post) <=
            1e-9 * microkf_test::max_abs(s.x_post) + 2e3 * microkf::ScalarTraits<T>::resolution() *
                                                        (microkf::is_fixed_point_v<T> ? 1.0 : 70.0));
    }
  }
  CHECK(rejected == std::vector<int>{25, 40});
  // Rejecting is exactly skipping the update.
  CHECK(snapshot(kf) == snapshot(reference));
}
