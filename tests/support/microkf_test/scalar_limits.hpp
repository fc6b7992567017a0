// Limits of a test's scalar type, as double, for tests that push inputs to the edge of the
// format (saturation on fixed point, overflow to infinity on float and double).
#pragma once

#include <microkf/scalar/fixed.hpp>
#include <microkf/scalar/traits.hpp>

#include <limits>

namespace microkf_test {

/// The largest finite value of the scalar, as double.
template <class T>
double largest() {
  if constexpr (microkf::is_fixed_point_v<T>) {
    return microkf::to_double(T::max());
  } else {
    return static_cast<double>(std::numeric_limits<T>::max());
  }
}

} // namespace microkf_test
