#include "format.hpp"

namespace microkf_fw {

namespace {
constexpr std::uint32_t powers_of_ten[10] = {1000000000u, 100000000u, 10000000u, 1000000u,
                                             100000u,     10000u,     1000u,     100u,
                                             10u,         1u};
}  // namespace

// Digits by repeated subtraction of powers of ten: the core has no divider, and a division
// loop that GCC unrolls costs kilobytes of flash at -O2.
std::size_t format_int(std::int32_t value, char* out) {
  std::size_t n = 0;
  // Work on the magnitude as unsigned so INT32_MIN does not overflow.
  std::uint32_t magnitude = static_cast<std::uint32_t>(value);
  if (value < 0) {
    out[n++] = '-';
    magnitude = 0u - magnitude;
  }
  bool leading = true;
  for (std::uint32_t power : powers_of_ten) {
    char digit = '0';
    while (magnitude >= power) {
      magnitude -= power;
      ++digit;
    }
    if (digit != '0' || !leading || power == 1u) {
      out[n++] = digit;
      leading = false;
    }
  }
  return n;
}

/// Formats one line into `out` (at least line_capacity bytes); returns its length.
std::size_t format_line(std::uint32_t sample, const MicrokfFwEstimate& e,
                               std::uint32_t step_us, char* out) {
  std::size_t n = format_int(static_cast<std::int32_t>(sample), out);
  out[n++] = ',';
  n += format_int(e.angle_mdeg, out + n);
  out[n++] = ',';
  n += format_int(e.bias_mdps, out + n);
  out[n++] = ',';
  n += format_int(e.status, out + n);
  out[n++] = ',';
  n += format_int(static_cast<std::int32_t>(step_us), out + n);
  out[n++] = '\r';
  out[n++] = '\n';
  return n;
}

}  // namespace microkf_fw
