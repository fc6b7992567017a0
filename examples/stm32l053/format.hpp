// The firmware's output line, shared by the firmware and the host reference run so both print
// byte-identical text for identical estimates. No printf: newlib's pulls in the heap.
//
//   <sample>,<angle_mdeg>,<bias_mdps>,<status>,<step_us>\r\n
#pragma once

#include <cstddef>
#include <cstdint>

#include "filter_port.hpp"

namespace microkf_fw {

/// Decimal of `value` at `out`; returns the number of characters written (at most 11).
std::size_t format_int(std::int32_t value, char* out);

constexpr std::size_t line_capacity = 64;

/// Formats one line into `out` (at least line_capacity bytes); returns its length.
std::size_t format_line(std::uint32_t sample, const MicrokfFwEstimate& e, std::uint32_t step_us,
                        char* out);

}  // namespace microkf_fw
