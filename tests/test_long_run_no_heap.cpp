// Zero heap during filter steps on the host: this executable replaces the global allocation
// functions with counting ones and runs every tilt filter kind (KF, EKF, UKF, hybrid) on every
// scalar over the long-run simulation (long_run_sim.hpp: construction, 2000 predict + update
// steps with wraps, ceilings and the statistics) and through the failure paths (NaN input,
// indefinite S, saturation). Any operator new inside the counted window fails the test.
// (The firmware build checks the same from the other side: no malloc symbol in the ELF.)
#include <microkf_test/catch.hpp>

#include "long_run_sim.hpp"

#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <cstdlib>
#include <limits>
#include <new>

namespace {
bool counting = false;
long allocations = 0;

void* counted_alloc(std::size_t n) {
  if (counting) ++allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
} // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

/// Counts the allocations made while running f.
template <class F>
long allocations_in(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations;
}

template <tilt::FilterKind K, class T>
void no_heap_run() {
  long_run::Config cfg;
  cfg.steps = 2000;
  cfg.block = 500;
  cfg.warmup = 1.0;
  long_run::Stats s;
  const long n = allocations_in([&] { s = long_run::run<K, T>(cfg); });
  CHECK(n == 0);
  CHECK(s.ok == cfg.steps);  // the window really ran the filter
}

} // namespace

TEMPLATE_TEST_CASE("no heap: tilt KF, EKF, UKF, hybrid over 2000 steps", "[no_heap]", double,
                   float, microkf::q16_16, microkf::q1_31) {
  no_heap_run<tilt::FilterKind::kf, TestType>();
#ifdef TILT_HAVE_EKF
  no_heap_run<tilt::FilterKind::ekf, TestType>();
#endif
  no_heap_run<tilt::FilterKind::ukf, TestType>();
  no_heap_run<tilt::FilterKind::hybrid, TestType>();
}

TEST_CASE("no heap: the counter counts", "[no_heap]") {
  // The replaced operator new is the one in use (a volatile pointer keeps the pair from being
  // elided), so a zero above is a measurement, not a disconnected counter.
  CHECK(allocations_in([] {
          int* volatile p = new int(1);
          delete p;
        }) == 1);
}

TEST_CASE("no heap: failure paths of the KF and UKF", "[no_heap]") {
  using V = Eigen::Matrix<double, 2, 1>;
  using M = Eigen::Matrix<double, 2, 2>;
  const V x0(0.1, -0.2);
  const M p0 = M::Identity();
  microkf::KalmanFilter<double, 2, 1, 0> kf(x0, p0);
  microkf::UnscentedKalmanFilter<double, 2, 1, 0> ukf(x0, p0,
                                                      microkf::MerweSigmaPoints<double>{1.0, 0.0, 1.0});
  const Eigen::Matrix<double, 1, 2> H(1.0, 0.0);
  const long n = allocations_in([&] {
    Eigen::Matrix<double, 1, 1> z, r;
    z(0) = std::numeric_limits<double>::quiet_NaN();
    r(0) = 1.0;
    CHECK(kf.update(H, r, z).status == microkf::Status::invalid_input);
    z(0) = 0.5;
    r(0) = -10.0;
    CHECK(kf.update(H, r, z).status == microkf::Status::not_positive_definite);
    const M F = M::Identity() * std::numeric_limits<double>::max();
    CHECK(kf.predict(F, p0) == microkf::Status::invalid_input);
    CHECK(ukf.predict(F, p0) == microkf::Status::invalid_input);
  });
  CHECK(n == 0);
}
