// SquareRootKalmanFilter: against the FilterPy reference runs (P reconstructed as S S^T) on every
// scalar, and its failure paths (every non-ok step leaves x and the factor bit-identical).
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/counted.hpp>
#include <microkf/square_root_complexity.hpp>
#include <microkf/square_root_kalman_filter.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/derived_tolerance.hpp>
#include <microkf_test/kf_replay.hpp>
#include <microkf_test/scalar_limits.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

using microkf::FilterOptions;
using microkf::q16_16;
using microkf::q1_31;
using microkf::Status;
using microkf_test::OracleCase;
using microkf_test::ReplayReport;
using microkf_test::ReplayTolerance;

namespace {

/// A KF reference file replayed through the square-root filter, state scaled by a (as
/// microkf_test::replay_kf does for the KalmanFilter).
template <class T, int N, int M, int Nu>
ReplayReport replay_sqrt(const OracleCase& c, const FilterOptions& options, double a,
                         const ReplayTolerance& tol) {
  using microkf_test::to_scalar;
  microkf::SquareRootKalmanFilter<T, N, M, Nu> f(to_scalar<T, N, 1>(c.x0, a),
                                                 to_scalar<T, N, N>(c.P0, a * a), options);
  REQUIRE(f.valid());
  return microkf_test::replay_linear(f, c, options, a, tol);
}

template <int N, int M, int Nu>
void replay_double(const std::string& file) {
  const OracleCase c = microkf_test::load_oracle(file);
  REQUIRE((c.n == N && c.m == M && c.p == Nu));
  // The file's hint (1e-9 norm-wise relative) for x and P; y, S, K likewise.
  const auto tol = ReplayTolerance::from_hint(c, 1e-9);
  FilterOptions o;
  o.compute_log_likelihood = true;
  o.sequential_update = true;  // rows fused one by one: the replay skips K for M > 1
  microkf_test::require_within(replay_sqrt<double, N, M, Nu>(c, o, 1.0, tol), c, tol, true);
}

/// float and fixed point: the per-step bounds of derived_tolerance.hpp (first-order rounding
/// analysis, propagated through this run's closed loop), times kRoundingRatio.
///
/// Why a ratio: derive_bounds counts c = 2 (n + m) roundings per entry of a KF step. An entry
/// of the factor passes, per step, through at most 2n - 1 rotations in predict and n in
/// update, each a two-product sum (2 roundings on floating types; on fixed point 2 products
/// rounded to half an ulp, then doubled: 2 ulp), and the rotation's c and s each carry 2 to 3
/// roundings of their own, reaching the entry through one product: at most
/// (3n - 1) (2 + 2 + 3) = 35 roundings per entry at n = 2 and 77 at n = 4, against the KF's 6
/// and 12. P = S S^T then costs n products more and doubles the relative error of S
/// (dP = 2 |S| dS). So the bound of this filter is at most (35 + 2) / 6 * 2 = 12.3 (n = 2) and
/// (77 + 4) / 12 * 2 = 13.5 (n = 4) times the KF's: 16, the next power of two.
//
/// Fixed point has one error source the KF lacks: a rotation's c and s are values in [-1/2, 1/2]
/// rounded to an absolute ulp, i.e. a relative error of about 2 ulp each, which reaches an entry
/// as a relative error (as floating point rounds) however the entry itself is stored. Per step
/// the factor's entries pass through at most 3n - 1 rotations with two such coefficients each,
/// and P = S S^T doubles the relative error: kRotationRelative = 2 (3n - 1) 2 2 = 8 (3n - 1)
/// ulp times max|P| is added to the P bounds of every step on fixed point (the same error also
/// enters the factorisations of P0 and Q, one sqrt each: covered by the same term).
constexpr double kRoundingRatio = 16.0;

double rotation_relative(int n) { return 8.0 * (3 * n - 1); }

template <class T>
double nis_max() {
  if constexpr (microkf::is_fixed_point_v<T>) {
    return microkf::to_double(T::from_raw(0x7fffffff));
  } else {
    return INFINITY;
  }
}

template <class T, int N, int M, int Nu>
void replay_within_derived(const std::string& file, double a) {
  const OracleCase c = microkf_test::load_oracle(file);
  REQUIRE((c.n == N && c.m == M && c.p == Nu));
  std::vector<Eigen::MatrixXd> Hk(c.steps.size(), *c.H);
  const Eigen::MatrixXd D = a * Eigen::MatrixXd::Identity(M, M);
  auto bounds = microkf_test::derive_bounds<T>(c, Hk, a, D);
  for (std::size_t k = 0; k < bounds.steps.size(); ++k) {
    auto& b = bounds.steps[k];
    for (double* v : {&b.x_prior, &b.P_prior, &b.x_post, &b.P_post, &b.y, &b.S, &b.K}) *v *= kRoundingRatio;
    if constexpr (microkf::is_fixed_point_v<T>) {
      const microkf_test::ScaledStep ref(c.steps[k], a, D);
      const double Pmax = std::max(microkf_test::max_abs(ref.P_prior), microkf_test::max_abs(ref.P_post));
      const double e = rotation_relative(N) * microkf::ScalarTraits<T>::resolution() * Pmax;
      b.P_prior += e;
      b.P_post += e;
      if (c.steps[k].z) b.S += e * microkf_test::max_abs(*c.H) * microkf_test::max_abs(*c.H) * N * N;
    }
  }
  ReplayTolerance t;
  t.per_step = &bounds.steps;
  t.nis_abs = kRoundingRatio * M * (2.0 + 1.0 / bounds.s_min) * bounds.rho_abs;
  t.nis_max = nis_max<T>();
  INFO(bounds.explain());
  FilterOptions o;
  o.sequential_update = true;  // what this filter does: the replay then skips K for M > 1
  const auto r = replay_sqrt<T, N, M, Nu>(c, o, a, t);
  microkf_test::require_within(r, c, t, false);
}

} // namespace

TEST_CASE("SRKF double matches FilterPy within the files' tolerance") {
  replay_double<2, 1, 0>("kf_cv1d.json");
  replay_double<4, 2, 2>("kf_cv2d_ctrl.json");
  replay_double<2, 1, 0>("edge_kf_missing_z.json");
  replay_double<2, 1, 0>("edge_kf_outlier.json");
}

TEMPLATE_TEST_CASE("SRKF float and Q16.16 match FilterPy within derived tolerances", "[srkf]",
                   float, q16_16) {
  // Unscaled on Q16.16 as for the KF: |x| < 71, max|P| = 25, max S = 33 fit its range.
  replay_within_derived<TestType, 2, 1, 0>("kf_cv1d.json", 1.0);
  replay_within_derived<TestType, 4, 2, 2>("kf_cv2d_ctrl.json", 1.0);
  replay_within_derived<TestType, 2, 1, 0>("edge_kf_missing_z.json", 1.0);
}

TEST_CASE("SRKF Q1.31 matches FilterPy on scaled copies within derived tolerances") {
  // The KF test's scales: |x'|, S' and the factor's entries below 1.
  replay_within_derived<q1_31, 2, 1, 0>("kf_cv1d.json", 1.0 / 128);
  replay_within_derived<q1_31, 2, 1, 0>("edge_kf_missing_z.json", 1.0 / 128);
  replay_within_derived<q1_31, 4, 2, 2>("kf_cv2d_ctrl.json", 1.0 / 32);
}

// ---- failure paths ---------------------------------------------------------------------------
//
// A small model inside every format (all values below 1 for Q1.31): F = [[15/16, 1/4], [0, 7/8]],
// a position sensor H = [7/8, 0]. A step that is not ok must leave x and the factor
// bit-identical (memcmp, so even a NaN written and overwritten would show).

namespace {

template <class T>
T make(double v) {  // T(v) without leaving the overflow flag raised (test set-up)
  const bool raised = microkf::overflow_flag();
  const T t(v);
  microkf::set_overflow_flag(raised);
  return t;
}

template <class T>
struct Small {
  using SR = microkf::SquareRootKalmanFilter<T, 2, 1, 0>;
  Eigen::Matrix<T, 2, 1> x0;
  Eigen::Matrix<T, 2, 2> P0, F, Q;
  Eigen::Matrix<T, 1, 2> H;
  Eigen::Matrix<T, 1, 1> R, z;
  Small() {
    x0 << make<T>(0.1), make<T>(-0.05);
    P0 << make<T>(0.04), make<T>(0.005), make<T>(0.005), make<T>(0.01);
    F << make<T>(0.9375), make<T>(0.25), T(0), make<T>(0.875);
    Q << make<T>(0.0004), T(0), T(0), make<T>(0.0001);
    H << make<T>(0.875), T(0);
    R << make<T>(0.01);
    z << make<T>(0.12);
  }
};

template <class SR>
struct Snapshot {
  using T = typename SR::Scalar;
  typename SR::State x;
  typename SR::Factor S;
  explicit Snapshot(const SR& f) : x(f.x()), S(f.sqrt_P()) {}
  bool unchanged(const SR& f) const {
    return std::memcmp(x.data(), f.x().data(), sizeof(x)) == 0 &&
           std::memcmp(S.data(), f.sqrt_P().data(), sizeof(S)) == 0;
  }
};

using microkf_test::largest;

} // namespace

TEMPLATE_TEST_CASE("SRKF: every failed step leaves x and the factor bit-identical", "[srkf][bad_input]",
                   double, float, q16_16, q1_31) {
  using T = TestType;
  Small<T> m;
  typename Small<T>::SR f(m.x0, m.P0);
  REQUIRE(f.valid());
  REQUIRE(f.predict(m.F, m.Q) == Status::ok);  // a non-trivial factor
  REQUIRE(f.update(m.H, m.R, m.z).ok());
  microkf::clear_overflow_flag();
  const Snapshot<typename Small<T>::SR> before(f);

  SECTION("non-positive-definite Q") {
    auto Q = m.Q;
    Q(1, 1) = make<T>(-0.0001);
    CHECK(f.predict(m.F, Q) == Status::not_positive_definite);
    Q = m.Q;
    Q(1, 0) = Q(0, 1) = make<T>(0.001);  // |Q_10| > sqrt(Q_00 Q_11): indefinite
    CHECK(f.predict(m.F, Q) == Status::not_positive_definite);
    CHECK(before.unchanged(f));
  }
  SECTION("non-positive-definite R") {
    auto R = m.R;
    R(0, 0) = make<T>(-0.01);
    CHECK(f.update(m.H, R, m.z).status == Status::not_positive_definite);
    CHECK(before.unchanged(f));
  }
  SECTION("singular innovation: zero R and a measurement of a state without variance") {
    typename Small<T>::SR g = Small<T>::SR::from_sqrt_P(m.x0, Eigen::Matrix<T, 2, 2>::Zero());
    const Snapshot<typename Small<T>::SR> b(g);
    const Eigen::Matrix<T, 1, 1> R0 = Eigen::Matrix<T, 1, 1>::Zero();
    CHECK(g.update(m.H, R0, m.z).status == Status::not_positive_definite);
    CHECK(b.unchanged(g));
  }
  SECTION("gate rejection") {
    FilterOptions o;
    o.gate_threshold = 0.5;  // representable on Q1.31, whose NIS saturates at 1
    f.set_options(o);
    Eigen::Matrix<T, 1, 1> z;
    z << make<T>(0.9);  // about 8 standard deviations of the innovation
    const auto r = f.update(m.H, m.R, z);
    CHECK(r.status == Status::rejected_by_gate);
    CHECK(before.unchanged(f));
    CHECK(f.update(m.H, m.R, m.z).ok());  // an ordinary one passes
  }
  if constexpr (microkf::is_fixed_point_v<T>) {
    SECTION("saturation in predict and update") {
      Eigen::Matrix<T, 2, 2> Fbig;
      Fbig << T::max(), T::max(), T(0), make<T>(0.875);
      Eigen::Matrix<T, 2, 1> x;
      x << make<T>(0.6), make<T>(0.6);
      f.set_x(x);
      const Snapshot<typename Small<T>::SR> b(f);
      CHECK(f.predict(m.F, m.Q) == Status::ok);  // the model itself fits
      f.set_x(x);
      f = Small<T>::SR::from_sqrt_P(x, b.S);
      const Snapshot<typename Small<T>::SR> b2(f);
      CHECK(f.predict(Fbig, m.Q) == Status::saturated);  // 2 max 0.6 does not fit
      CHECK(b2.unchanged(f));
      Eigen::Matrix<T, 1, 2> Hbig;
      Hbig << T::lowest(), T(0);
      Eigen::Matrix<T, 1, 1> z;
      z << T::max();
      CHECK(f.update(Hbig, m.R, z).status == Status::saturated);  // z - H x does not fit
      CHECK(b2.unchanged(f));
      microkf::clear_overflow_flag();  // sticky, as for every filter: the caller clears it
    }
    SECTION("a value beyond the format in z") {
      Eigen::Matrix<T, 1, 1> z;
      z << make<T>(largest<T>() * 4.0);  // saturated at set-up to max()
      const auto r = f.update(m.H, m.R, z);
      CHECK((r.status == Status::ok || r.status == Status::saturated));
      if (!r.ok()) CHECK(before.unchanged(f));
    }
  } else {
    SECTION("NaN and Inf in z") {
      for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
        Eigen::Matrix<T, 1, 1> z;
        z << T(bad);
        CHECK(f.update(m.H, m.R, z).status == Status::invalid_input);
        CHECK(before.unchanged(f));
      }
    }
    SECTION("NaN and Inf in F, Q, R, u") {
      for (double bad : {std::nan(""), HUGE_VAL}) {
        auto F = m.F;
        F(0, 1) = T(bad);
        CHECK(f.predict(F, m.Q) == Status::invalid_input);
        CHECK(f.predict_with_sqrt_Q(F, m.Q) == Status::invalid_input);
        auto Q = m.Q;
        Q(1, 1) = T(bad);
        CHECK(f.predict(m.F, Q) == Status::invalid_input);
        auto R = m.R;
        R(0, 0) = T(bad);
        CHECK(f.update(m.H, R, m.z).status == Status::invalid_input);
        auto H = m.H;
        H(0, 1) = T(bad);
        CHECK(f.update(H, m.R, m.z).status == Status::invalid_input);
        CHECK(before.unchanged(f));
      }
      microkf::SquareRootKalmanFilter<T, 2, 1, 1> g(m.x0, m.P0);
      const Eigen::Matrix<T, 2, 1> B(T(0.125), T(0.25));
      const Eigen::Matrix<T, 1, 1> u(T(std::nan("")));
      const auto x = g.x();
      const auto S = g.sqrt_P();
      CHECK(g.predict(m.F, B, u, m.Q) == Status::invalid_input);
      CHECK(std::memcmp(x.data(), g.x().data(), sizeof(x)) == 0);
      CHECK(std::memcmp(S.data(), g.sqrt_P().data(), sizeof(S)) == 0);
    }
    SECTION("an overflowing result is invalid input") {
      auto F = m.F;
      F(0, 0) = T(largest<T>());
      Eigen::Matrix<T, 2, 1> x;
      x << T(largest<T>()), T(0);
      f = Small<T>::SR::from_sqrt_P(x, before.S);
      const Snapshot<typename Small<T>::SR> b(f);
      CHECK(f.predict(F, m.Q) == Status::invalid_input);
      CHECK(b.unchanged(f));
    }
  }
}

TEMPLATE_TEST_CASE("SRKF: an indefinite P0 is reported and no step runs", "[srkf][bad_input]",
                   double, float, q16_16, q1_31) {
  using T = TestType;
  Small<T> m;
  Eigen::Matrix<T, 2, 2> P0;
  P0 << make<T>(0.01), make<T>(0.05), make<T>(0.05), make<T>(0.01);
  typename Small<T>::SR f(m.x0, P0);
  CHECK(f.status() == Status::not_positive_definite);
  CHECK_FALSE(f.valid());
  const Snapshot<typename Small<T>::SR> before(f);
  CHECK(f.predict(m.F, m.Q) == Status::not_positive_definite);
  CHECK(f.update(m.H, m.R, m.z).status == Status::not_positive_definite);
  CHECK(before.unchanged(f));
  // reset with a valid P0 makes it usable; a failed reset changes nothing.
  CHECK(f.reset(m.x0, P0) == Status::not_positive_definite);
  CHECK(f.reset(m.x0, m.P0) == Status::ok);
  CHECK(f.valid());
  CHECK(f.predict(m.F, m.Q) == Status::ok);
}

TEMPLATE_TEST_CASE("SRKF: the factor reproduces P0 and the KF on a short run", "[srkf]", double,
                   float) {
  using T = TestType;
  Small<T> m;
  typename Small<T>::SR f(m.x0, m.P0);
  microkf::KalmanFilter<T, 2, 1, 0> kf(m.x0, m.P0);
  CHECK((f.P() - m.P0).cwiseAbs().maxCoeff() <= T(4) * std::numeric_limits<T>::epsilon());
  CHECK(f.sqrt_P()(0, 1) == T(0));
  // W with W W^T = Q: the factor overloads give the same step.
  Eigen::Matrix<T, 2, 2> W = Eigen::Matrix<T, 2, 2>::Zero();
  W(0, 0) = T(0.02);
  W(1, 1) = T(0.01);
  typename Small<T>::SR g(m.x0, m.P0);
  Eigen::Matrix<T, 1, 1> V(T(0.1));
  for (int k = 0; k < 30; ++k) {
    REQUIRE(f.predict(m.F, m.Q) == Status::ok);
    REQUIRE(g.predict_with_sqrt_Q(m.F, W) == Status::ok);
    REQUIRE(kf.predict(m.F, m.Q) == Status::ok);
    Eigen::Matrix<T, 1, 1> z(T(0.01 * k));
    const auto a = f.update(m.H, m.R, z);
    const auto b = kf.update(m.H, m.R, z);
    const auto c = g.update_with_sqrt_R(m.H, V, z);
    REQUIRE((a.ok() && b.ok() && c.ok()));
    const T tol = T(64) * std::numeric_limits<T>::epsilon();
    CHECK(std::abs(a.nis - b.nis) <= tol * (T(1) + b.nis));
    CHECK(std::abs(a.S(0, 0) - b.S(0, 0)) <= tol * b.S(0, 0));
  }
  CHECK((f.x() - kf.x()).cwiseAbs().maxCoeff() <= T(64) * std::numeric_limits<T>::epsilon());
  CHECK((f.P() - kf.P()).cwiseAbs().maxCoeff() <= T(64) * std::numeric_limits<T>::epsilon() * kf.P().maxCoeff());
  CHECK((g.x() - kf.x()).cwiseAbs().maxCoeff() <= T(64) * std::numeric_limits<T>::epsilon());
}

TEST_CASE("SRKF: a full R is decorrelated; the batch S, NIS and log-likelihood") {
  // 2 states, 2 correlated rows: the square-root filter equals the KF (double) to round-off.
  Eigen::Vector2d x0(0.3, -0.2);
  Eigen::Matrix2d P0, F, Q, H, R;
  P0 << 2.0, 0.3, 0.3, 1.0;
  F << 1.0, 0.1, 0.0, 1.0;
  Q << 0.01, 0.002, 0.002, 0.02;
  H << 1.0, 0.0, 0.5, 1.0;
  R << 0.5, 0.2, 0.2, 0.8;
  FilterOptions o;
  o.compute_log_likelihood = true;
  microkf::SquareRootKalmanFilter<double, 2, 2> f(x0, P0, o);
  microkf::KalmanFilter<double, 2, 2> kf(x0, P0, o);
  for (int k = 0; k < 20; ++k) {
    REQUIRE(f.predict(F, Q) == Status::ok);
    REQUIRE(kf.predict(F, Q) == Status::ok);
    const Eigen::Vector2d z(0.1 * k, std::sin(0.3 * k));
    const auto a = f.update(H, R, z);
    const auto b = kf.update(H, R, z);
    REQUIRE((a.ok() && b.ok()));
    CHECK((a.S - b.S).cwiseAbs().maxCoeff() <= 1e-12);
    CHECK(std::fabs(a.nis - b.nis) <= 1e-12 * (1.0 + b.nis));
    CHECK(std::fabs(a.log_likelihood - b.log_likelihood) <= 1e-12 * (1.0 + std::fabs(b.log_likelihood)));
    CHECK((f.x() - kf.x()).cwiseAbs().maxCoeff() <= 1e-12);
    CHECK((f.P() - kf.P()).cwiseAbs().maxCoeff() <= 1e-12);
  }
  // An indefinite full R is rejected.
  Eigen::Matrix2d Rbad;
  Rbad << 0.5, 0.9, 0.9, 0.5;
  const Eigen::Vector2d x = f.x();
  CHECK(f.update(H, Rbad, Eigen::Vector2d(0.0, 0.0)).status == Status::not_positive_definite);
  CHECK(f.x() == x);
}

// ---- operation counts --------------------------------------------------------------------------

namespace {

using C = microkf::Counted<double>;

/// A generic (dense, positive definite) value pattern: no zero entries, no cancellations.
template <int R, int Cc>
Eigen::Matrix<C, R, Cc> dense(double seed) {
  Eigen::Matrix<C, R, Cc> m;
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < Cc; ++j) m(i, j) = C(0.1 + 0.05 * std::sin(seed + 1.7 * i + 0.9 * j));
  }
  return m;
}
template <int N>
Eigen::Matrix<C, N, N> spd(double seed, double diag) {
  const Eigen::Matrix<C, N, N> a = dense<N, N>(seed);
  Eigen::Matrix<C, N, N> s = a * a.transpose();
  for (int i = 0; i < N; ++i) s(i, i) = s(i, i) + C(diag);
  return s;
}

void check_counts(const microkf::OperationCounts& got, const microkf::square_root_complexity::Ops& want) {
  CHECK(static_cast<long long>(got.adds) == want.adds);
  CHECK(static_cast<long long>(got.muls) == want.muls);
  CHECK(static_cast<long long>(got.divs) == want.divs);
  CHECK(static_cast<long long>(got.sqrts) == want.sqrts);
}

template <int N, int M, int P>
void counts_at() {
  namespace sc = microkf::square_root_complexity;
  INFO("n = " << N << ", m = " << M << ", p = " << P);
  microkf::SquareRootKalmanFilter<C, N, M, P> f(dense<N, 1>(0.1), spd<N>(0.2, 1.0));
  REQUIRE(f.valid());
  const auto F = dense<N, N>(0.3);
  const auto Q = spd<N>(0.4, 0.1);
  const auto W = dense<N, N>(0.5);
  const auto H = dense<M, N>(0.6);
  Eigen::Matrix<C, M, M> R = Eigen::Matrix<C, M, M>::Zero();
  for (int i = 0; i < M; ++i) R(i, i) = C(0.3 + 0.1 * i);
  const auto z = dense<M, 1>(0.7);
  {
    microkf::CountingScope scope;
    REQUIRE(f.predict_with_sqrt_Q(F, W) == Status::ok);
    check_counts(scope.counts(), sc::predict_with_sqrt_Q(N));
  }
  {
    microkf::CountingScope scope;
    REQUIRE(f.predict(F, Q) == Status::ok);
    check_counts(scope.counts(), sc::predict(N));
  }
  if constexpr (P > 0) {
    const auto B = dense<N, P>(0.8);
    const auto u = dense<P, 1>(0.9);
    microkf::CountingScope scope;
    REQUIRE(f.predict_with_sqrt_Q(F, B, u, W) == Status::ok);
    check_counts(scope.counts(), sc::predict_with_sqrt_Q(N, P));
  }
  {
    microkf::CountingScope scope;
    REQUIRE(f.update(H, R, z).ok());
    check_counts(scope.counts(), sc::update(N, M));
  }
}

} // namespace

TEST_CASE("SRKF operation counts on Counted<double> equal square_root_complexity.hpp") {
  counts_at<1, 1, 0>();
  counts_at<2, 1, 1>();
  counts_at<2, 2, 0>();
  counts_at<3, 1, 2>();
  counts_at<3, 3, 0>();
  counts_at<4, 2, 1>();
  counts_at<6, 3, 0>();
}
