// No heap during filter steps: this executable replaces the global allocation functions
// (operator new/delete in every form, and malloc/calloc/realloc/free) with counting ones and
// runs predict and update of every filter (KF, EKF, steady state, UKF, hybrid) on every scalar,
// through the ok paths and the failure paths. Any allocation inside a counted window fails.
#include <microkf/extended_kalman_filter.hpp>
#include <microkf/kalman_filter.hpp>
#include <microkf/scalar/counted.hpp>
#include <microkf/scalar/fixed.hpp>
#include <microkf/square_root_kalman_filter.hpp>
#include <microkf/steady_state_kalman_filter.hpp>
#include <microkf/unscented_kalman_filter.hpp>

#include <microkf_test/catch.hpp>

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>

namespace {
bool counting = false;
long allocations = 0;
} // namespace

// glibc's own entry points: the replacements below forward to them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  if (counting) ++allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  if (counting) ++allocations;
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  if (counting) ++allocations;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

namespace {
void* counted_new(std::size_t n) {
  if (counting) ++allocations;
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* counted_new_aligned(std::size_t n, std::align_val_t a) {
  if (counting) ++allocations;
  void* p = nullptr;
  if (posix_memalign(&p, static_cast<std::size_t>(a), n == 0 ? 1 : n) != 0) throw std::bad_alloc();
  return p;
}
} // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return __libc_malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return counted_new_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_new_aligned(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

namespace {

/// Allocations made while running f (Catch2's own bookkeeping stays outside the window).
template <class F>
long allocations_in(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations;
}

template <class T>
struct Tilt {  // theta, bias; gyro input; accelerometer [g sin, g cos] (q1_31: g = 0.5)
  using State = Eigen::Matrix<T, 2, 1>;
  using Input = Eigen::Matrix<T, 1, 1>;
  static constexpr int rows = 2;
  T g = T(0.5);
  State f(const State& x, const Input& u, const T& dt) const {
    return State(x(0) + dt * (u(0) - x(1)), x(1));
  }
  Eigen::Matrix<T, 2, 2> jacobian(const State&, const Input&, const T& dt) const {
    Eigen::Matrix<T, 2, 2> F;
    F << T(0.99), -dt, T(0), T(0.99);
    return F;
  }
  Eigen::Matrix<T, 2, 2> noise(const T&) const {
    Eigen::Matrix<T, 2, 2> Q = Eigen::Matrix<T, 2, 2>::Zero();
    Q(0, 0) = T(0.001);
    Q(1, 1) = T(0.0001);
    return Q;
  }
  Eigen::Matrix<T, 2, 1> h(const State& x) const {
    using std::cos;
    using std::sin;
    return Eigen::Matrix<T, 2, 1>(g * sin(x(0)), g * cos(x(0)));
  }
  Eigen::Matrix<T, 2, 2> jacobian(const State& x) const {
    using std::cos;
    using std::sin;
    Eigen::Matrix<T, 2, 2> H;
    H << g * cos(x(0)), T(0), -g * sin(x(0)), T(0);
    return H;
  }
  Eigen::Matrix<T, 2, 2> noise() const {
    Eigen::Matrix<T, 2, 2> R = Eigen::Matrix<T, 2, 2>::Zero();
    R(0, 0) = R(1, 1) = T(0.01);
    return R;
  }
};

} // namespace

namespace {
// The compiler may remove an allocation whose pointer is never observed (new/delete and
// malloc/free pairs are both elidable since C++14), so the probes publish it through a volatile.
void* volatile observed_allocation = nullptr;
} // namespace

TEST_CASE("the allocation counter sees allocations") {
  // The instrument itself: without this the test below could not fail.
  CHECK(allocations_in([] {
          observed_allocation = new int(1);
          delete static_cast<int*>(observed_allocation);
        }) == 1);
  CHECK(allocations_in([] {
          observed_allocation = std::malloc(8);
          std::free(observed_allocation);
        }) == 1);
}

TEMPLATE_TEST_CASE("no heap allocation in predict and update of any filter", "[no_heap]", double,
                   float, microkf::q16_16, microkf::q1_31, microkf::Counted<double>) {
  using T = TestType;
  Tilt<T> model;
  Eigen::Matrix<T, 2, 1> x0(T(0.1), T(0.0));
  Eigen::Matrix<T, 2, 2> P0 = Eigen::Matrix<T, 2, 2>::Zero();
  P0(0, 0) = P0(1, 1) = T(0.25);
  Eigen::Matrix<T, 2, 2> F;
  F << T(0.99), T(-0.03125), T(0), T(0.99);
  Eigen::Matrix<T, 2, 1> B(T(0.03125), T(0));
  const Eigen::Matrix<T, 2, 2> Q = model.noise(T(0.03125)), R = model.noise();
  Eigen::Matrix<T, 1, 2> H1(T(0.5), T(0));
  Eigen::Matrix<T, 1, 1> R1(T(0.1)), z1(T(0.05)), u(T(0.01));  // gain 0.5 P / (0.25 P + R1) < 1
  Eigen::Matrix<T, 2, 1> z(T(0.05), T(0.49));
  Eigen::Matrix<T, 2, 2> indefinite = R;
  indefinite(0, 0) = T(-0.9);
  const T dt(0.03125);
  microkf::FilterOptions gated, sequential;
  gated.gate_threshold = 0.5;
  gated.compute_log_likelihood = true;
  sequential.sequential_update = true;

  microkf::KalmanFilter<T, 2, 2, 1> kf(x0, P0), kf_gated(x0, P0, gated), kf_seq(x0, P0, sequential);
  microkf::ExtendedKalmanFilter<T, 2, 2, 1> ekf(x0, P0);
  microkf::SteadyStateKalmanFilter<T, 2, 1, 1> ss;
  REQUIRE(ss.design(F, B, H1, Q, R1, P0) == microkf::Status::ok);
  microkf::UnscentedKalmanFilter<T, 2, 2, 1> ukf(x0, P0, microkf::MerweSigmaPoints<T>{1.0, 2.0, 0.0});
  microkf::SquareRootKalmanFilter<T, 2, 2, 1> srkf(x0, P0), srkf_gated(x0, P0, gated);
  // Warm-up outside the window (first use of thread-local storage and the like).
  (void)kf.predict(F, B, u, Q);
  microkf::clear_overflow_flag();

  const long n = allocations_in([&] {
    for (int k = 0; k < 20; ++k) {
      (void)kf.predict(F, B, u, Q);
      (void)kf.update(H1, R1, z1);
      (void)kf.update(model.jacobian(kf.x()), R, z);
      (void)kf.update(model.jacobian(kf.x()), indefinite, z);  // not positive definite
      (void)kf_gated.predict(F, Q);
      (void)kf_gated.update(model.jacobian(kf.x()), R, z);
      (void)kf_seq.predict(F, B, u, Q);
      (void)kf_seq.update(model.jacobian(kf.x()), R, z);
      (void)ekf.predict(model, u, dt);
      (void)ekf.predict(model, u, T(0));  // invalid dt
      (void)ekf.update(model, z);
      (void)ekf.predict(F, B, u, Q);
      (void)ss.predict(u);
      (void)ss.update(z1);
      (void)ukf.predict(model, u, dt);
      (void)ukf.update(model, z);
      (void)ukf.predict(F, B, u, Q);  // the hybrid filter: linear predict, unscented update
      (void)ukf.update(model, z);
      (void)srkf.predict(F, B, u, Q);
      (void)srkf.update(H1, R1, z1);
      (void)srkf.update(model.jacobian(srkf.x()), R, z);
      (void)srkf.update(model.jacobian(srkf.x()), indefinite, z);  // not positive definite
      (void)srkf.predict(F, indefinite);                           // not positive definite
      (void)srkf_gated.predict_with_sqrt_Q(F, B, u, Q);
      (void)srkf_gated.update_with_sqrt_R(model.jacobian(srkf.x()), R, z);
    }
  });
  CHECK(n == 0);
  microkf::clear_overflow_flag();
}
