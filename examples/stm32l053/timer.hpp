// TIM2 as a free-running 1 MHz counter (16 bits on the STM32L0) to time each filter step in
// microseconds. A step must stay below 65.5 ms to be timed; at 26 Hz the period is 38.5 ms.
#pragma once

#include <cstdint>

#include "registers.hpp"

namespace stm32l053 {

void timer_init_1mhz();
inline std::uint16_t timer_now_us() {
  return static_cast<std::uint16_t>(tim2::CNT());
}
/// Microseconds from `start` to `end`, modulo the 16-bit wrap.
inline std::uint16_t timer_elapsed_us(std::uint16_t start, std::uint16_t end) {
  return static_cast<std::uint16_t>(end - start);
}

}  // namespace stm32l053
