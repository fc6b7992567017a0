// ScalarTraits<T>: what the filters need to know about a scalar type, and nothing more.
//
// Filters never know which scalar they run on. They construct constants with T(double), do
// arithmetic with the usual operators, call sqrt/sin/cos/atan2 unqualified (ADL, with the
// std:: versions brought in by `using`), and ask ScalarTraits for the few facts below.
// fixed.hpp and counted.hpp specialise it for Fixed<I, F> and Counted<T>.
#pragma once

#include <cmath>
#include <limits>
#include <type_traits>

namespace microkf {

template <class T, class Enable = void>
struct ScalarTraits; // specialised per scalar family; an unknown type fails to compile here

/// IEEE float and double.
template <class T>
struct ScalarTraits<T, std::enable_if_t<std::is_floating_point_v<T>>> {
  using underlying = T;                          ///< the arithmetic type under any wrapper
  static constexpr bool is_floating_point = true;
  static constexpr bool is_fixed_point = false;  ///< fixed point saturates and raises the flag
  static constexpr bool is_counted = false;      ///< an operation-counting wrapper

  /// NaN and infinity never come out of fixed point; for IEEE types they mark invalid input.
  static bool is_finite(T v) noexcept { return std::isfinite(v); }

  /// Relative resolution (floating) or absolute resolution (fixed): the unit of the
  /// tolerances in the tests.
  static constexpr double resolution() noexcept { return std::numeric_limits<T>::epsilon(); }

  static constexpr double to_double(T v) noexcept { return static_cast<double>(v); }
};

template <class T>
inline constexpr bool is_fixed_point_v = ScalarTraits<T>::is_fixed_point;
template <class T>
inline constexpr bool is_floating_point_v = ScalarTraits<T>::is_floating_point;

/// Converts any microkf scalar to double (tests, printing on the host).
template <class T>
constexpr double to_double(const T& v) noexcept { return ScalarTraits<T>::to_double(v); }

} // namespace microkf
