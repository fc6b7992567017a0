// Closed loop of the complexity method: predicted STM32L053 cycles of the tilt filters beside the
// cycles measured on the emulated Cortex-M0+.
#pragma once

#include <cstdio>
#include <string>

namespace microkf_bench {

inline void print_closed_loop(const std::string& /*output*/) {
  std::printf("\n== closed loop (predicted against emulated STM32L053 cycles): no emulator "
              "measurement of the tilt filters is available yet\n");
}

} // namespace microkf_bench
