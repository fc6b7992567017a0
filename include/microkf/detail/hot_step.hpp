// Inlining of a whole filter step into one function on float and double.
//
// A step is a chain of small kernels (detail/covariance_kernels.hpp, linear_update.hpp, Ldlt)
// and Eigen assignments. On a host, GCC at -O3 leaves many of them out of line, and a 2-state
// step then spends as much time in calls, spills and reloads as in its arithmetic (measured:
// docs/host_speed.md). hot_step<T>(body) runs the step through a function marked `flatten`,
// which inlines every call inside it, so the compiler sees the whole step at once.
//
// Only on floating types (their kernels are vectorised Eigen products, and a host is where
// they run); fixed point and wrappers such as Counted call the body as it is, so the
// operation-count sweeps and the firmware compile as before. Never under -Os (a size build,
// as the firmware is), where whole-step inlining would cost flash; MICROKF_NO_FLATTEN turns it
// off everywhere.
#pragma once

#include <type_traits>
#include <utility>

#if !defined(MICROKF_NO_FLATTEN) && !defined(__OPTIMIZE_SIZE__) && \
    (defined(__GNUC__) || defined(__clang__))
#define MICROKF_FLATTEN __attribute__((flatten))
#else
#define MICROKF_FLATTEN
#endif

namespace microkf {
namespace detail {

template <class T>
inline constexpr bool flatten_steps_v = std::is_floating_point_v<T>;

template <class Body>
MICROKF_FLATTEN auto flattened_call(Body& body) noexcept {
  return body();
}

/// body() (a step of a filter on scalar T), fully inlined on float and double.
template <class T, class Body>
auto hot_step(Body&& body) noexcept {
  if constexpr (flatten_steps_v<T>) {
    return flattened_call(body);
  } else {
    return body();
  }
}

} // namespace detail
} // namespace microkf
