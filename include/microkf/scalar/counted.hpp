// Counted<T>: a scalar that behaves exactly like T and counts the operations done on it.
//
// Results are bit-identical to T: every operator forwards to T's, and so do sqrt, sin, cos,
// atan2, exp, log (found by ADL or from std). Counts go into the OperationCounts of the
// innermost live CountingScope:
//
//   microkf::CountingScope scope;
//   kf.predict(F, Q);                         // KalmanFilter<Counted<double>, ...>
//   REQUIRE(scope.counts().muls == expected);
//
// Cost model: sizeof(Counted<T>) == sizeof(T) (no per-value storage). Each operation tests one
// pointer to the active scope's counters, null when no scope is live, so outside a scope
// nothing is counted; code that uses plain T is not affected at all. The pointer is per thread
// on a host (thread_local) and a plain global on bare metal, like the overflow flag. Scopes
// nest: an inner scope counts on its own and adds its totals to the enclosing scope on exit.
//
// What counts as what (one operation each):
//   adds         a + b, a - b, +=, -=
//   muls         a * b, *=
//   divs         a / b, /=, reciprocal(a)
//   sqrts        sqrt(a)
//   comparisons  ==, !=, <, <=, >, >=
//   negations    unary -, abs(a)        (sign changes: no rounding, near-free on every target)
//   sins, coss, atan2s, exps, logs       one per call
// Construction, copies and conversions are free.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "microkf/scalar/overflow_flag.hpp"  // MICROKF_OVERFLOW_FLAG_THREAD_LOCAL: same storage rule
#include "microkf/scalar/traits.hpp"

namespace microkf {

struct OperationCounts {
  std::uint64_t adds = 0;
  std::uint64_t muls = 0;
  std::uint64_t divs = 0;
  std::uint64_t sqrts = 0;
  std::uint64_t comparisons = 0;
  std::uint64_t negations = 0;
  std::uint64_t sins = 0;
  std::uint64_t coss = 0;
  std::uint64_t atan2s = 0;
  std::uint64_t exps = 0;
  std::uint64_t logs = 0;

  /// All transcendental calls together.
  constexpr std::uint64_t transcendentals() const noexcept { return sins + coss + atan2s + exps + logs; }

  constexpr OperationCounts& operator+=(const OperationCounts& o) noexcept {
    adds += o.adds;
    muls += o.muls;
    divs += o.divs;
    sqrts += o.sqrts;
    comparisons += o.comparisons;
    negations += o.negations;
    sins += o.sins;
    coss += o.coss;
    atan2s += o.atan2s;
    exps += o.exps;
    logs += o.logs;
    return *this;
  }
  friend constexpr bool operator==(const OperationCounts& a, const OperationCounts& b) noexcept {
    return a.adds == b.adds && a.muls == b.muls && a.divs == b.divs && a.sqrts == b.sqrts &&
           a.comparisons == b.comparisons && a.negations == b.negations && a.sins == b.sins &&
           a.coss == b.coss && a.atan2s == b.atan2s && a.exps == b.exps && a.logs == b.logs;
  }
  friend constexpr bool operator!=(const OperationCounts& a, const OperationCounts& b) noexcept {
    return !(a == b);
  }
};

namespace detail {
#if MICROKF_OVERFLOW_FLAG_THREAD_LOCAL
inline thread_local OperationCounts* active_counts = nullptr;
#else
inline OperationCounts* active_counts = nullptr;
#endif

/// Bumps one counter of the active scope, if any.
template <std::uint64_t OperationCounts::*Counter>
inline void count() noexcept {
  if (OperationCounts* c = active_counts) ++(c->*Counter);
}
} // namespace detail

/// Captures the operations done on Counted values while it lives (see the file comment).
class CountingScope {
public:
  CountingScope() noexcept : outer_(detail::active_counts) { detail::active_counts = &counts_; }
  ~CountingScope() {
    detail::active_counts = outer_;
    if (outer_ != nullptr) *outer_ += counts_;
  }
  CountingScope(const CountingScope&) = delete;
  CountingScope& operator=(const CountingScope&) = delete;

  const OperationCounts& counts() const noexcept { return counts_; }
  /// Starts counting from zero again (the enclosing scope still receives only what is counted
  /// after the reset).
  void reset() noexcept { counts_ = OperationCounts{}; }

private:
  OperationCounts counts_{};
  OperationCounts* outer_;
};

template <class T>
class Counted {
public:
  using value_type = T;

  constexpr Counted() noexcept(noexcept(T())) : v_() {}
  /// Wraps a value of T (explicit, like T's own constructors from numbers).
  constexpr explicit Counted(const T& v) noexcept(noexcept(T(v))) : v_(v) {}
  /// Anything T is explicitly constructible from (double, int, ...), converted exactly as T does.
  template <class U, std::enable_if_t<!std::is_same_v<std::decay_t<U>, T> &&
                                          !std::is_same_v<std::decay_t<U>, Counted> &&
                                          std::is_constructible_v<T, U>,
                                      int> = 0>
  constexpr explicit Counted(U&& u) noexcept(noexcept(T(static_cast<U&&>(u)))) : v_(static_cast<U&&>(u)) {}

  constexpr const T& value() const noexcept { return v_; }
  constexpr explicit operator T() const noexcept { return v_; }
  /// To any arithmetic type that T converts to explicitly (double for every microkf scalar).
  template <class U, std::enable_if_t<!std::is_same_v<U, T> && std::is_arithmetic_v<U> &&
                                          std::is_constructible_v<U, const T&>,
                                      int> = 0>
  constexpr explicit operator U() const noexcept { return static_cast<U>(v_); }

  Counted& operator+=(const Counted& b) noexcept { return *this = *this + b; }
  Counted& operator-=(const Counted& b) noexcept { return *this = *this - b; }
  Counted& operator*=(const Counted& b) noexcept { return *this = *this * b; }
  Counted& operator/=(const Counted& b) noexcept { return *this = *this / b; }

  Counted operator+() const noexcept { return *this; }
  Counted operator-() const noexcept {
    detail::count<&OperationCounts::negations>();
    return Counted(-v_);
  }

  friend Counted operator+(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::adds>();
    return Counted(a.v_ + b.v_);
  }
  friend Counted operator-(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::adds>();
    return Counted(a.v_ - b.v_);
  }
  friend Counted operator*(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::muls>();
    return Counted(a.v_ * b.v_);
  }
  friend Counted operator/(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::divs>();
    return Counted(a.v_ / b.v_);
  }

  friend bool operator==(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ == b.v_;
  }
  friend bool operator!=(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ != b.v_;
  }
  friend bool operator<(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ < b.v_;
  }
  friend bool operator<=(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ <= b.v_;
  }
  friend bool operator>(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ > b.v_;
  }
  friend bool operator>=(const Counted& a, const Counted& b) noexcept {
    detail::count<&OperationCounts::comparisons>();
    return a.v_ >= b.v_;
  }

private:
  T v_;
};

template <class T>
struct is_counted : std::false_type {};
template <class T>
struct is_counted<Counted<T>> : std::true_type {};

// Math on Counted<T>: T's own functions (ADL for Fixed and Counted, std for float/double).
template <class T>
Counted<T> sqrt(const Counted<T>& x) noexcept {
  using std::sqrt;
  detail::count<&OperationCounts::sqrts>();
  return Counted<T>(sqrt(x.value()));
}
template <class T>
Counted<T> sin(const Counted<T>& x) noexcept {
  using std::sin;
  detail::count<&OperationCounts::sins>();
  return Counted<T>(sin(x.value()));
}
template <class T>
Counted<T> cos(const Counted<T>& x) noexcept {
  using std::cos;
  detail::count<&OperationCounts::coss>();
  return Counted<T>(cos(x.value()));
}
template <class T>
Counted<T> atan2(const Counted<T>& y, const Counted<T>& x) noexcept {
  using std::atan2;
  detail::count<&OperationCounts::atan2s>();
  return Counted<T>(atan2(y.value(), x.value()));
}
/// exp and log exist where T has them (float, double): the filters' log-likelihood.
template <class T>
Counted<T> exp(const Counted<T>& x) noexcept {
  using std::exp;
  detail::count<&OperationCounts::exps>();
  return Counted<T>(exp(x.value()));
}
template <class T>
Counted<T> log(const Counted<T>& x) noexcept {
  using std::log;
  detail::count<&OperationCounts::logs>();
  return Counted<T>(log(x.value()));
}
template <class T>
Counted<T> abs(const Counted<T>& x) noexcept {
  using std::abs;
  detail::count<&OperationCounts::negations>();
  return Counted<T>(abs(x.value()));
}
template <class T>
Counted<T> reciprocal(const Counted<T>& x) noexcept {
  detail::count<&OperationCounts::divs>();
  if constexpr (ScalarTraits<T>::is_fixed_point) {
    return Counted<T>(reciprocal(x.value()));
  } else {
    return Counted<T>(T(1) / x.value());
  }
}
/// Classification is free (not an arithmetic operation).
template <class T>
bool isfinite(const Counted<T>& x) noexcept { return ScalarTraits<T>::is_finite(x.value()); }
template <class T>
bool isnan(const Counted<T>& x) noexcept {
  using std::isnan;
  return isnan(x.value());
}
template <class T>
bool isinf(const Counted<T>& x) noexcept {
  using std::isinf;
  return isinf(x.value());
}

template <class T>
constexpr double to_double(const Counted<T>& x) noexcept { return ScalarTraits<T>::to_double(x.value()); }

/// The wrapped type's facts, plus is_counted.
template <class T>
struct ScalarTraits<Counted<T>, void> {
  using underlying = typename ScalarTraits<T>::underlying;
  static constexpr bool is_floating_point = ScalarTraits<T>::is_floating_point;
  static constexpr bool is_fixed_point = ScalarTraits<T>::is_fixed_point;
  static constexpr bool is_counted = true;
  static bool is_finite(const Counted<T>& v) noexcept { return ScalarTraits<T>::is_finite(v.value()); }
  static constexpr double resolution() noexcept { return ScalarTraits<T>::resolution(); }
  static constexpr double to_double(const Counted<T>& v) noexcept {
    return ScalarTraits<T>::to_double(v.value());
  }
};

} // namespace microkf

namespace std {
/// Forwards to T's limits (Eigen and generic code ask for epsilon, min, max, lowest).
template <class T>
struct numeric_limits<microkf::Counted<T>> {
  using C = microkf::Counted<T>;
  using L = std::numeric_limits<T>;
  static constexpr bool is_specialized = L::is_specialized;
  static constexpr bool is_signed = L::is_signed;
  static constexpr bool is_integer = L::is_integer;
  static constexpr bool is_exact = L::is_exact;
  static constexpr bool has_infinity = L::has_infinity;
  static constexpr bool has_quiet_NaN = L::has_quiet_NaN;
  static constexpr bool has_signaling_NaN = L::has_signaling_NaN;
  static constexpr bool is_bounded = L::is_bounded;
  static constexpr bool is_modulo = L::is_modulo;
  static constexpr int radix = L::radix;
  static constexpr int digits = L::digits;
  static constexpr int digits10 = L::digits10;
  static constexpr std::float_round_style round_style = L::round_style;
  static constexpr C min() noexcept { return C(L::min()); }
  static constexpr C max() noexcept { return C(L::max()); }
  static constexpr C lowest() noexcept { return C(L::lowest()); }
  static constexpr C epsilon() noexcept { return C(L::epsilon()); }
  static constexpr C round_error() noexcept { return C(L::round_error()); }
  static constexpr C infinity() noexcept { return C(L::infinity()); }
  static constexpr C quiet_NaN() noexcept { return C(L::quiet_NaN()); }
  static constexpr C signaling_NaN() noexcept { return C(L::signaling_NaN()); }
  static constexpr C denorm_min() noexcept { return C(L::denorm_min()); }
};
} // namespace std
