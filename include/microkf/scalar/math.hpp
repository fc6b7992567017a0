// sqrt, sin, cos, atan2 (and abs, reciprocal) for every microkf scalar, callable generically:
//
//   using std::sqrt; using std::sin; using std::cos; using std::atan2;
//   T r = sqrt(x);   // float/double: std; Fixed and Counted: found by argument-dependent lookup
//
// float and double use <cmath>; Fixed<I, F> uses the integer kernels (scalar/fixed.hpp,
// scalar/fixed_trig.hpp: q1_31 angles are scaled by pi); Counted<T> counts the call and forwards
// to T's function (scalar/counted.hpp). Never call std::abs or std::isfinite on a generic T:
// use abs(x) the same way, and ScalarTraits<T>::is_finite(x).
#pragma once

#include <cmath>

#include "microkf/scalar/counted.hpp"
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/fixed_trig.hpp"
