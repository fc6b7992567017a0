// The firmware's one seam to the tilt filter: the main loop (and the emulator benchmark) call
// only these functions, and exactly one variant source (variant_<filter>_<scalar>.cpp, chosen
// at build time) implements them. Keeping the scalar type behind this seam lets the same main
// loop, drivers and output format serve every (filter, scalar) pair.
//
// Three calls per sample so that the filter step can be timed on its own:
//   microkf_fw_load(raw)    sensor LSB -> the filter's scalar inputs (unit conversion),
//   microkf_fw_step()       one predict + update of the filter on the loaded inputs,
//   microkf_fw_read(out)    the estimate, converted to integers for printing.
// They are extern "C" so the emulator harness finds them by name in the ELF.
#pragma once

#include <cstdint>

#include "lsm6ds3.hpp"

/// Capacity the caller of microkf_fw_state_words provides.
constexpr std::uint32_t microkf_fw_max_state_words = 8;

extern "C" {

/// Estimate in printable integer units.
struct MicrokfFwEstimate {
  std::int32_t angle_mdeg;   // tilt angle, millidegrees
  std::int32_t bias_mdps;    // gyro bias estimate, millidegrees per second
  std::int32_t status;       // microkf::Status of the last update, as an integer (0 = ok)
};

/// Human-readable "<filter>/<scalar>" of the variant built in.
const char* microkf_fw_variant();
/// Starts the filter from its prior (called once before the first sample).
void microkf_fw_reset();
void microkf_fw_load(const lsm6ds3::RawSample* raw);
void microkf_fw_step();
void microkf_fw_read(MicrokfFwEstimate* out);
/// Raw bit patterns of the filter's state and covariance (float bits or fixed-point raw words),
/// at most microkf_fw_max_state_words; returns how many were written. The emulator compares
/// them with a host build of the same variant, bit for bit.
std::uint32_t microkf_fw_state_words(std::uint32_t* out);

}
