// check_representability<T>(model, x0, P0): the verdict on every entry of a linear model, as
// the plain filter stores it (unit 1) and in the scaled filter's units
// (microkf/scaling/representability.hpp).
#include <microkf/scaling/representability.hpp>

#include <microkf_test/catch.hpp>
#include <microkf_test/oracle.hpp>
#include <microkf_test/scaled_replay.hpp>

using microkf::q16_16;
using microkf::q1_31;
using microkf::Representation;

namespace {

template <int N, int M, int Nu>
const microkf::RepresentabilityEntry* find(const microkf::RepresentabilityReport<N, M, Nu>& r, char matrix,
                                           int row, int col) {
  for (int i = 0; i < r.count; ++i) {
    const auto& e = r.entries[i];
    if (e.matrix == matrix && e.row == row && e.col == col) return &e;
  }
  return nullptr;
}

microkf::LinearModel<2, 1, 1> tilt_model() {
  const double dt = 1.0 / 285.7;
  microkf::LinearModel<2, 1, 1> m;
  m.F << 1, -dt, 0, 1;
  m.B << dt, 0;
  m.Q << 1e-9, 0, 0, 3e-11;  // rad^2 and (rad/s)^2 per step
  m.H << 1, 0;
  m.R << 7.6e-5;
  return m;
}

} // namespace

TEST_CASE("Representability: a tilt KF's noise vanishes in plain Q16.16, not in the scaled filter") {
  Eigen::Matrix2d P0;
  P0 << 0.03, 0, 0, 0.0027;
  const auto r = microkf::check_representability<q16_16>(tilt_model(), Eigen::Vector2d(Eigen::Vector2d::Zero()), P0);
  REQUIRE(r.scaled_status == microkf::Status::ok);
  CHECK(r.count == 10);  // the non-zero entries: F 3, B 1, Q 2, H 1, R 1, P0 2 (x0 = 0)
  const auto* qb = find(r, 'Q', 1, 1);
  REQUIRE(qb != nullptr);
  CHECK(qb->plain == Representation::rounds_to_zero);  // 3e-11 = 2e-6 ulp
  CHECK(qb->scaled != Representation::rounds_to_zero);
  const auto* rr = find(r, 'R', 0, 0);
  REQUIRE(rr != nullptr);
  CHECK(rr->plain == Representation::few_bits);        // 7.6e-5 = 5 ulp: 3 bits
  CHECK(rr->scaled == Representation::rounded);
  CHECK(rr->scaled_bits >= 12);
  CHECK_FALSE(r.ok(false));
  CHECK(r.ok(true));
}

TEST_CASE("Representability: FilterPy's kf_cv1d does not fit plain Q1.31, it fits the scaled filter") {
  const auto c = microkf_test::load_oracle("kf_cv1d.json");
  const Eigen::Vector2d x0 = c.x0;
  const Eigen::Matrix2d P0 = c.P0;
  const auto r = microkf::check_representability<q1_31>(microkf_test::linear_model_of<2, 1, 0>(c), x0, P0);
  CHECK(find(r, 'F', 0, 0)->plain == Representation::does_not_fit);  // 1 is not a Q1.31 value
  CHECK(find(r, 'F', 0, 0)->scaled == Representation::rounded);      // stored as 1 - 2^-31
  CHECK(find(r, 'P', 0, 0)->plain == Representation::does_not_fit);  // 25
  CHECK(find(r, 'R', 0, 0)->plain == Representation::does_not_fit);  // 4
  CHECK(r.count_of(Representation::does_not_fit, true) == 0);
  CHECK(r.ok(true));
  CHECK_FALSE(r.ok(false));
}

TEST_CASE("Representability: a coefficient that forces units the prior cannot live in is reported") {
  // F~_01 = F_01 2^(e_1 - e_0) <= 1 makes the angle's unit 2^33 rad: its variance and R then
  // round to zero in the scaled filter too.
  auto m = tilt_model();
  m.F(0, 1) = -1e12;
  Eigen::Matrix2d P0;
  P0 << 0.03, 0, 0, 0.0027;
  const auto r = microkf::check_representability<q16_16>(m, Eigen::Vector2d(Eigen::Vector2d::Zero()), P0);
  CHECK(find(r, 'F', 0, 1)->plain == Representation::does_not_fit);
  CHECK(find(r, 'P', 0, 0)->scaled == Representation::rounds_to_zero);
  CHECK(find(r, 'R', 0, 0)->scaled == Representation::rounds_to_zero);
  CHECK_FALSE(r.ok(true));
}
