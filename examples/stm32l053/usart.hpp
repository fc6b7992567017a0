// USART2 transmitter (PA2 = TX, alternate function 4; on the Nucleo-L053R8 it reaches the
// ST-LINK virtual COM port). Blocking, polled: the firmware prints a few bytes per step.
#pragma once

#include <cstddef>
#include <cstdint>

#include "clock.hpp"

namespace stm32l053 {

/// 8N1 with the baud-rate register value `brr` (f_ck / baud, oversampling by 16).
void usart2_init_brr(std::uint32_t brr);
/// 8N1 at `baud` from the 32 MHz APB1 clock: BRR = f_ck / baud rounded, formed where the
/// baud rate is a constant (the core has no divider: a run-time division links __udivsi3).
inline void usart2_init(std::uint32_t baud) { usart2_init_brr((sysclk_hz + baud / 2u) / baud); }
void usart2_write(char c);
void usart2_write(const char* text);
void usart2_write(const char* data, std::size_t length);

}  // namespace stm32l053
