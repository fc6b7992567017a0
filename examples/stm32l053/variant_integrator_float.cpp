// Placeholder variant used until a tilt filter is selected: integrates the gyro x rate in float
// (no bias estimate, no accelerometer). It exercises the firmware seam, soft float and the
// emulator without depending on the filter headers.
#include <cstdint>
#include <cstring>

#include "filter_port.hpp"

namespace {
constexpr float dt_s = 1.0f / 26.0f;
constexpr float mdps_per_lsb = static_cast<float>(lsm6ds3::gyro_dps_per_lsb * 1000.0);
float rate_mdps = 0.0f;
float angle_mdeg = 0.0f;
}  // namespace

extern "C" const char* microkf_fw_variant() { return "integrator/float"; }
extern "C" void microkf_fw_reset() { angle_mdeg = 0.0f; }
extern "C" void microkf_fw_load(const lsm6ds3::RawSample* raw) {
  rate_mdps = static_cast<float>(raw->gyro[0]) * mdps_per_lsb;
}
extern "C" void microkf_fw_step() { angle_mdeg += rate_mdps * dt_s; }
extern "C" void microkf_fw_read(MicrokfFwEstimate* out) {
  out->angle_mdeg = static_cast<std::int32_t>(angle_mdeg);
  out->bias_mdps = 0;
  out->status = 0;
}
extern "C" std::uint32_t microkf_fw_state_words(std::uint32_t* out) {
  std::memcpy(out, &angle_mdeg, sizeof angle_mdeg);
  return 1;
}
