// The bad-input matrix on the SteadyStateKalmanFilter, every scalar. The constant-gain filter
// has no covariance to corrupt (its state is x alone) and no dt (the model is time-invariant);
// its covariance inputs meet it once, in design(). The model, sensor and scales are those of
// test_bad_input_common.hpp.
#include "test_bad_input_common.hpp"

#include <microkf/steady_state_kalman_filter.hpp>

namespace {

using namespace bad_input;
using microkf::q16_16;
using microkf::q1_31;

template <class T>
using Ss = microkf::SteadyStateKalmanFilter<T, 2, 1, 1>;

template <class T>
struct Design {
  Process<T> m;
  Sensor<T, 1> s = position_sensor<T>();
  Mat2<T> p0 = P0<T>();
  Status run(Ss<T>& f, const microkf::FilterOptions& o = {}) const {
    return f.design(m.F(dt0<T>()), m.B(dt0<T>()), s.H, m.Q(dt0<T>()), s.R, p0, 10000, 1e-13, o);
  }
};

template <class T>
bool same_x(const Vec2<T>& a, const Ss<T>& f) {
  return std::memcmp(a.data(), f.x().data(), 2 * sizeof(T)) == 0;
}

template <class T>
Ss<T> designed(const microkf::FilterOptions& o = {}) {
  Ss<T> f;
  REQUIRE(Design<T>{}.run(f, o) == Status::ok);
  f.set_x(x0<T>());
  return f;
}

} // namespace

TEMPLATE_TEST_CASE("steady state: steps before design are invalid_input", "[bad_input][steady_state]",
                   double, float, q16_16, q1_31) {
  using T = TestType;
  Ss<T> f;
  const Vec2<T> before = f.x();
  CHECK(name(f.predict(u0<T>())) == name(Status::invalid_input));
  Eigen::Matrix<T, 1, 1> z;
  z(0) = T(0);
  CHECK(name(f.update(z).status) == name(Status::invalid_input));
  CHECK(same_x(before, f));
}

TEMPLATE_TEST_CASE("steady state: NaN and Inf in z and u", "[bad_input][steady_state]", double, float) {
  using T = TestType;
  for (double b : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()}) {
    CAPTURE(b);
    Ss<T> f = designed<T>();
    const Vec2<T> before = f.x();
    Eigen::Matrix<T, 1, 1> z;
    z(0) = T(b);
    CHECK(name(f.update(z).status) == name(Status::invalid_input));
    CHECK(same_x(before, f));
    Input<T> u;
    u(0) = T(b);
    CHECK(name(f.predict(u)) == name(Status::invalid_input));
    CHECK(same_x(before, f));
    CHECK(f.predict(u0<T>()) == Status::ok);  // still works
  }
}

TEMPLATE_TEST_CASE("steady state: NaN in the design's Q or R", "[bad_input][steady_state]", double, float) {
  using T = TestType;
  Design<T> d;
  d.m.q0(0, 0) = T(std::numeric_limits<double>::quiet_NaN());
  Ss<T> f;
  CHECK(name(d.run(f)) == name(Status::invalid_input));
  CHECK_FALSE(f.designed());
  Design<T> e;
  e.s.R(0, 0) = T(std::numeric_limits<double>::quiet_NaN());
  CHECK(name(e.run(f)) == name(Status::invalid_input));
  CHECK_FALSE(f.designed());
}

TEMPLATE_TEST_CASE("steady state: design with an indefinite R, Q or P0", "[bad_input][steady_state]",
                   double, float, q16_16, q1_31) {
  using T = TestType;
  Ss<T> f;
  {  // S = H P H^T + R not positive definite at the first update
    Design<T> d;
    d.s.R(0, 0) = make<T>(-8.0 * var<T>());
    CHECK(name(d.run(f)) == name(Status::not_positive_definite));
    CHECK_FALSE(f.designed());
  }
  // A design must not succeed with a negative variance in its covariances.
  Design<T> dq;
  dq.m.q0 = mat2<T>(-40.0 * var<T>(), 0.0, 0.0, 0.08 * var<T>());
  Design<T> dr;
  dr.s.R(0, 0) = make<T>(-0.5 * var<T>());
  Design<T> dp;
  dp.p0 = mat2<T>(-1.0 * var<T>(), 0.0, 0.0, var<T>());
  int k = 0;
  for (const Design<T>* d : {&dq, &dr, &dp}) {
    CAPTURE(k++);
    Ss<T> g;
    const Status s = d->run(g);
    CAPTURE(name(s));
    if (s == Status::ok) {
      for (int i = 0; i < 2; ++i) {
        CHECK(microkf::to_double(g.P_prior()(i, i)) >= 0.0);
        CHECK(microkf::to_double(g.P_posterior()(i, i)) >= 0.0);
      }
    } else {
      CHECK_FALSE(g.designed());
    }
  }
}

TEMPLATE_TEST_CASE("steady state: outliers with and without gate", "[bad_input][steady_state]",
                   double, float, q16_16, q1_31) {
  using T = TestType;
  microkf::FilterOptions gated;
  gated.gate_threshold = microkf::chi_square_999[1] / Scale<T>::c;
  {
    Ss<T> f = designed<T>(gated);
    Eigen::Matrix<T, 1, 1> z;
    z(0) = make<T>(outlier<T>(1.0));
    CHECK(name(f.update(z).status) == name(Status::ok));
  }
  for (double k : {10.0, -10.0, 1e3, -1e3, 1e12, -1e12}) {
    CAPTURE(k);
    const bool fits = std::abs(outlier<T>(k)) < largest<T>();
    {
      Ss<T> f = designed<T>(gated);
      const Vec2<T> before = f.x();
      Eigen::Matrix<T, 1, 1> z;
      z(0) = make<T>(outlier<T>(k));
      const auto r = f.update(z);
      if (fits) CHECK(name(r.status) == name(Status::rejected_by_gate));
      else CHECK((r.status == Status::rejected_by_gate || r.status == Status::saturated));
      CHECK(same_x(before, f));
    }
    {
      // Without a gate the outlier is fused whenever the result fits the format, as by the
      // KalmanFilter (whose NIS may saturate without failing the step).
      Ss<T> f = designed<T>();
      const Vec2<T> before = f.x();
      Eigen::Matrix<T, 1, 1> z;
      z(0) = make<T>(outlier<T>(k));
      const auto r = f.update(z);
      CAPTURE(name(r.status), microkf::to_double(r.nis));
      if (fits && !(microkf::is_fixed_point_v<T> && std::abs(k) > 1e6)) {
        CHECK(name(r.status) == name(Status::ok));
      } else {
        CHECK((r.status == Status::ok || r.status == Status::saturated));
        if (!r.ok()) CHECK(same_x(before, f));
      }
    }
  }
}

TEMPLATE_TEST_CASE("steady state: values beyond the format", "[bad_input][steady_state]", double,
                   float, q16_16, q1_31) {
  using T = TestType;
  const double big = largest<T>();
  const Status expected = microkf::is_fixed_point_v<T> ? Status::saturated : Status::invalid_input;
  Ss<T> f = designed<T>();
  f.set_x(vec2<T>(0.9 * big, 0.9 * big));
  Vec2<T> before = f.x();
  Input<T> u;
  u(0) = make<T>(0.9 * big);
  CHECK(name(f.predict(u)) == name(expected));
  CHECK(same_x(before, f));
  f.set_x(vec2<T>(-0.75 * big, 0.0));
  before = f.x();
  Eigen::Matrix<T, 1, 1> z;
  z(0) = make<T>(0.75 * big);
  CHECK(name(f.update(z).status) == name(expected));
  CHECK(same_x(before, f));
}
