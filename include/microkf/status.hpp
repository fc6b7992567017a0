// What a filter step reports. Filters never throw and never assert on data: every predict and
// update returns one of these, and a step that does not return Status::ok leaves the filter's
// state (x and P) bit-identical to what it was before the call.
#pragma once

#include <cstdint>

namespace microkf {

enum class Status : std::uint8_t {
  ok = 0,                 ///< the step was applied
  rejected_by_gate,       ///< the innovation failed the chi-square (Mahalanobis) gate
  not_positive_definite,  ///< S (or P, for sigma points) could not be factorised, or the step
                          ///< would store a negative variance on P's diagonal
  saturated,              ///< a fixed-point result saturated during the step
  invalid_input,          ///< NaN/Inf in an input, dt <= 0, or an argument outside its domain
};

/// A short, stable name for logs and test messages.
constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::rejected_by_gate: return "rejected_by_gate";
    case Status::not_positive_definite: return "not_positive_definite";
    case Status::saturated: return "saturated";
    case Status::invalid_input: return "invalid_input";
  }
  return "unknown";
}

} // namespace microkf
