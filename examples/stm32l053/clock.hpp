// System clock: 32 MHz SYSCLK from the 16 MHz internal oscillator (HSI16) through the PLL.
#pragma once

#include <cstdint>

namespace stm32l053 {

constexpr std::uint32_t sysclk_hz = 32000000u;

/// Regulator to range 1, flash to one wait state with prefetch, PLL = HSI16 x4 / 2, AHB and
/// both APB buses undivided. Call once, from reset, before any peripheral is set up.
void clock_init_32mhz();

}  // namespace stm32l053
