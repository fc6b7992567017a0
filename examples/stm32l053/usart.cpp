#include "usart.hpp"

#include "clock.hpp"
#include "registers.hpp"

namespace stm32l053 {

void usart2_init_brr(std::uint32_t brr) {
  rcc::IOPENR() |= rcc::IOPENR_GPIOA;
  rcc::APB1ENR() |= rcc::APB1ENR_USART2;
  // PA2: alternate function mode (MODER = 10), AF4 = USART2_TX.
  gpio::MODER(gpio::A) = (gpio::MODER(gpio::A) & ~(3u << 4)) | (2u << 4);
  gpio::AFRL(gpio::A) = (gpio::AFRL(gpio::A) & ~(0xFu << 8)) | (4u << 8);
  // USART2 clocked from APB1 (CCIPR USART2SEL = 00, the reset value); oversampling by 16.
  rcc::CCIPR() &= ~(3u << 2);
  usart2::CR1() = 0u;
  usart2::BRR() = brr;
  usart2::CR1() = usart2::CR1_TE | usart2::CR1_UE;
}

void usart2_write(char c) {
  while ((usart2::ISR() & usart2::ISR_TXE) == 0u) {
  }
  usart2::TDR() = static_cast<std::uint8_t>(c);
}

void usart2_write(const char* text) {
  while (*text != '\0') {
    usart2_write(*text++);
  }
}

void usart2_write(const char* data, std::size_t length) {
  for (std::size_t i = 0; i < length; ++i) {
    usart2_write(data[i]);
  }
}

}  // namespace stm32l053
