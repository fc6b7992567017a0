#include "i2c.hpp"

#include "registers.hpp"

namespace stm32l053 {
namespace {

// Polls give up after this many reads: a missing or stuck sensor must not hang the loop.
// At 400 kHz one byte takes 22.5 us = 720 cycles at 32 MHz, far below this bound.
constexpr std::uint32_t poll_limit = 100000u;

// TIMINGR for 400 kHz from a 32 MHz I2CCLK (RM0367 23.4.10 method: PRESC = 0, SCLL = 0x38,
// SCLH = 0x0F, SDADEL = 0, SCLDEL = 3; t_low 1.8 us, t_high 0.5 us plus rise/fall times).
constexpr std::uint32_t timing_400khz_32mhz = 0x00300F38u;

// Waits for any of `flags`; false on NACK or timeout.
bool wait_for(std::uint32_t flags) {
  for (std::uint32_t i = 0; i < poll_limit; ++i) {
    const std::uint32_t isr = i2c1::ISR();
    if (isr & i2c1::ISR_NACKF) {
      i2c1::ICR() = i2c1::ICR_NACKCF | i2c1::ICR_STOPCF;
      return false;
    }
    if (isr & flags) {
      return true;
    }
  }
  return false;
}

std::uint32_t cr2(std::uint8_t address7, std::size_t nbytes, std::uint32_t extra) {
  return (static_cast<std::uint32_t>(address7) << 1) |
         (static_cast<std::uint32_t>(nbytes) << i2c1::CR2_NBYTES_SHIFT) | extra;
}

bool finish_with_stop() {
  const bool ok = wait_for(i2c1::ISR_STOPF);
  i2c1::ICR() = i2c1::ICR_STOPCF;
  return ok;
}

}  // namespace

void i2c1_init() {
  rcc::IOPENR() |= rcc::IOPENR_GPIOB;
  rcc::APB1ENR() |= rcc::APB1ENR_I2C1;
  rcc::CCIPR() &= ~(3u << 12);  // I2C1 clocked from APB1 (32 MHz)
  // PB8, PB9: alternate function, open drain, pull-up (boards normally add external ones).
  gpio::MODER(gpio::B) = (gpio::MODER(gpio::B) & ~(0xFu << 16)) | (0xAu << 16);
  gpio::OTYPER(gpio::B) |= (1u << 8) | (1u << 9);
  gpio::PUPDR(gpio::B) = (gpio::PUPDR(gpio::B) & ~(0xFu << 16)) | (0x5u << 16);
  gpio::AFRH(gpio::B) = (gpio::AFRH(gpio::B) & ~0xFFu) | 0x44u;
  i2c1::CR1() = 0u;
  i2c1::TIMINGR() = timing_400khz_32mhz;
  i2c1::CR1() = i2c1::CR1_PE;
}

bool i2c1_write_register(std::uint8_t address7, std::uint8_t reg, std::uint8_t value) {
  i2c1::CR2() = cr2(address7, 2u, i2c1::CR2_AUTOEND | i2c1::CR2_START);
  if (!wait_for(i2c1::ISR_TXIS)) return false;
  i2c1::TXDR() = reg;
  if (!wait_for(i2c1::ISR_TXIS)) return false;
  i2c1::TXDR() = value;
  return finish_with_stop();
}

bool i2c1_read_registers(std::uint8_t address7, std::uint8_t reg, std::uint8_t* data,
                         std::size_t length) {
  if (length == 0u || length > 255u) return false;
  // Write the register pointer without a stop (transfer complete), then a repeated start read.
  i2c1::CR2() = cr2(address7, 1u, i2c1::CR2_START);
  if (!wait_for(i2c1::ISR_TXIS)) return false;
  i2c1::TXDR() = reg;
  if (!wait_for(i2c1::ISR_TC)) return false;
  i2c1::CR2() = cr2(address7, length, i2c1::CR2_RD_WRN | i2c1::CR2_AUTOEND | i2c1::CR2_START);
  for (std::size_t i = 0; i < length; ++i) {
    if (!wait_for(i2c1::ISR_RXNE)) return false;
    data[i] = static_cast<std::uint8_t>(i2c1::RXDR());
  }
  return finish_with_stop();
}

}  // namespace stm32l053
