// What a scaled filter (microkf/scaled_kalman_filter.hpp) may do with its units, and what it
// reports about them.
#pragma once

#include <cstdint>

namespace microkf {

/// Run-time warnings of a scaled filter: sticky bits, read with scaling_warnings() and cleared
/// with clear_scaling_warnings(). None of them changes a step's Status; they say that the
/// format is close to losing information, so that a filter never degrades silently.
enum ScalingWarning : std::uint8_t {
  scaling_ok = 0,
  /// A stored variance fell below 2^ScalingOptions::warn_variance_bits ulp: its relative
  /// resolution is coarse (the gain and the estimate follow rounding). Fix: a wider format, a
  /// square-root filter, or a smaller covariance exponent range between the states.
  variance_low = 1u << 0,
  /// A non-zero off-diagonal transition coefficient F~_ij = F_ij 2^(e_j - e_i) is stored with
  /// fewer than ScalingOptions::min_coefficient_bits significant bits (the units the values
  /// need forced it): the model is rounded by more than 2^-bits relative.
  coefficient_low = 1u << 1,
  /// A unit reached its exponent limit (ScalingOptions::min_exponent / max_exponent).
  exponent_limit = 1u << 2,
  /// An update saturated and was retried in coarser units (the step's result is then the
  /// retried one; when every retry saturates the step returns Status::saturated).
  retried = 1u << 3,
  /// A non-zero measurement noise variance R~_kk was stored with fewer than
  /// 2^ScalingOptions::warn_variance_bits ulp in the units the state needs (R far below the
  /// prior variance: the update treats the sensor as more precise than it is).
  noise_low = 1u << 4,
};

struct ScalingOptions {
  /// Move the units during the run (fixed point). Off: the units chosen at construction (or
  /// fixed by hand) stay.
  bool schedule = true;
  /// A unit is refined only while every non-zero off-diagonal transition coefficient keeps at
  /// least min_coefficient_bits significant bits (relative rounding of the model at most
  /// 2^-bits; check_representability's default min_bits is the same 12), except that states
  /// coupled both ways refine together (which leaves every coefficient as it is). A measurement
  /// row's unit keeps its H~ entries at this many bits too (Q16.16's gain balance).
  int min_coefficient_bits = 12;
  /// Below 2^warn_variance_bits ulp (relative resolution 2^-8 = 0.4 %) a stored variance
  /// raises ScalingWarning::variance_low, and a measurement variance noise_low.
  int warn_variance_bits = 8;
  /// Process noise is accumulated exactly (32 bits below the ulp) and a diagonal entry is added
  /// to P once it has reached 2^release_noise_bits ulp (with its row and column where the
  /// partner is released too); the remainder stays accumulated. 0: released every step as
  /// soon as it is one ulp.
  int release_noise_bits = 4;
  /// Updates that saturate are retried in coarser units at most this many times.
  int max_retries = 3;
  /// Limits of every exponent (unit = 2^exponent).
  int min_exponent = -60;
  int max_exponent = 60;
};

} // namespace microkf
