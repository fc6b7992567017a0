// USART2 transmitter (PA2 = TX, alternate function 4; on the Nucleo-L053R8 it reaches the
// ST-LINK virtual COM port). Blocking, polled: the firmware prints a few bytes per step.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stm32l053 {

/// 8N1 at `baud` from the 32 MHz APB1 clock.
void usart2_init(std::uint32_t baud);
void usart2_write(char c);
void usart2_write(const char* text);
void usart2_write(const char* data, std::size_t length);

}  // namespace stm32l053
