// Chi-square innovation gate: the NIS y^T S^-1 y of a consistent filter is chi-square
// distributed with m degrees of freedom (Bar-Shalom, Li & Kirubarajan, "Estimation with
// Applications to Tracking and Navigation", sec. 5.4), so an innovation above the quantile of a
// high probability is treated as an outlier and not fused.
#pragma once

#include "microkf/scalar/overflow_flag.hpp"

#include <cstdint>
#include <cstring>

namespace microkf {

/// Chi-square quantiles (the gate thresholds) for 1..10 degrees of freedom; index 0 unused.
/// chi_square_95[m]: an innovation of a consistent filter exceeds it with probability 5 %.
inline constexpr double chi_square_95[11] = {0.0,       3.841459,  5.991465,  7.814728,
                                             9.487729,  11.070498, 12.591587, 14.067140,
                                             15.507313, 16.918978, 18.307038};
inline constexpr double chi_square_99[11] = {0.0,       6.634897,  9.210340,  11.344867,
                                             13.276704, 15.086272, 16.811894, 18.475307,
                                             20.090235, 21.665994, 23.209251};
inline constexpr double chi_square_999[11] = {0.0,       10.827566, 13.815511, 16.266236,
                                              18.466827, 20.515006, 22.457744, 24.321886,
                                              26.124482, 27.877165, 29.588298};

namespace detail {

/// The gate threshold in the filter's scalar. A threshold beyond the format's range saturates
/// to its largest value; the conversion does not leave the overflow flag raised (it is set-up,
/// not a filter step). 0 (or less) means "no gate".
template <class T>
T gate_threshold_in(double threshold) noexcept {
  if (!(threshold > 0.0)) return T(0);
  const bool raised = overflow_flag();
  const T t(threshold);
  set_overflow_flag(raised);
  return t;
}

/// threshold > 0.0 decided on the double's bits (sign clear, not zero, not NaN): the same
/// answer, without a soft-double compare in every update of a fixed-point firmware.
inline bool gate_enabled(double threshold) noexcept {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &threshold, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  const bool nan = (bits & 0x7FF0000000000000u) == 0x7FF0000000000000u && (bits & 0x000FFFFFFFFFFFFFu) != 0;
  return !negative && !nan && (bits & 0x7FFFFFFFFFFFFFFFu) != 0;
}

/// True when the gate (enabled iff threshold > 0) rejects an innovation with this NIS.
template <class T>
bool gate_rejects(const T& nis, const T& threshold, bool enabled) noexcept {
  return enabled && nis > threshold;
}

} // namespace detail
} // namespace microkf
