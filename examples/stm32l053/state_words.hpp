// The filter state as 32-bit words, for the firmware seam's microkf_fw_read (filter_port.hpp):
// the emulator harness compares these words with the host build of the same variant, bit for
// bit on fixed point.
#pragma once

#include <cstdint>
#include <cstring>

#include <microkf/scalar/fixed.hpp>

namespace microkf_fw {

inline std::uint32_t state_word(float v) {
  std::uint32_t w;
  std::memcpy(&w, &v, sizeof w);
  return w;
}

/// A double does not fit one slot: its low and high words are folded.
inline std::uint32_t state_word(double v) {
  std::uint64_t w;
  std::memcpy(&w, &v, sizeof w);
  return static_cast<std::uint32_t>(w) ^ static_cast<std::uint32_t>(w >> 32);
}

template <int I, int F>
std::uint32_t state_word(microkf::Fixed<I, F> v) {
  return static_cast<std::uint32_t>(v.raw());
}

} // namespace microkf_fw
