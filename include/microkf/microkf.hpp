// microkf: one include gives the whole public API.
//
// Header-only, C++17, no heap, no exceptions, no RTTI, no iostream, no global constructors.
// Every header below is also usable on its own.
#pragma once

#include "microkf/version.hpp"
#include "microkf/status.hpp"

#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/scalar/traits.hpp"
// Scalars: Fixed<I, F> (q16_16, q1_31), Counted<T>, their math, and their Eigen glue;
// IntegerFloat, the scaled filters' model scalar on fixed point.
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/fixed_trig.hpp"
#include "microkf/scalar/counted.hpp"
#include "microkf/scalar/integer_float.hpp"
#include "microkf/scalar/math.hpp"
#include "microkf/scalar/eigen.hpp"

// Operation counts of every filter step and MCU cost profiles (constexpr, no Eigen needed).
#include "microkf/complexity.hpp"
#include "microkf/mcu.hpp"

#include "microkf/filter_options.hpp"
#include "microkf/update_result.hpp"
#include "microkf/kalman_filter.hpp"
#include "microkf/square_root_kalman_filter.hpp"
#include "microkf/linear_model.hpp"
#include "microkf/scaled_kalman_filter.hpp"
#include "microkf/scaling/representability.hpp"
#include "microkf/extended_kalman_filter.hpp"
#include "microkf/scaled_extended_kalman_filter.hpp"
#include "microkf/steady_state_kalman_filter.hpp"
#include "microkf/merwe_sigma_points.hpp"
#include "microkf/unscented_kalman_filter.hpp"
