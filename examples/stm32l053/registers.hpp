// The few STM32L053 peripheral registers this firmware touches (no vendor HAL).
//
// Addresses and bit positions from ST RM0367 (STM32L0x3 reference manual): memory map
// (section 2.2), RCC (7.3), PWR (6.4), FLASH (3.7), GPIO (9.4), TIM2 (19.4), USART (24.8),
// I2C (23.7). Only what is used is defined; each access is a volatile 32-bit load or store.
#pragma once

#include <cstdint>

namespace stm32l053 {

/// A memory-mapped 32-bit register at a fixed address.
inline volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

namespace rcc {
constexpr std::uint32_t base = 0x40021000u;
inline volatile std::uint32_t& CR() { return reg(base + 0x00u); }
inline volatile std::uint32_t& CFGR() { return reg(base + 0x0Cu); }
inline volatile std::uint32_t& IOPENR() { return reg(base + 0x2Cu); }
inline volatile std::uint32_t& APB1ENR() { return reg(base + 0x38u); }
inline volatile std::uint32_t& CCIPR() { return reg(base + 0x4Cu); }
constexpr std::uint32_t CR_HSI16ON = 1u << 0;
constexpr std::uint32_t CR_HSI16RDYF = 1u << 2;
constexpr std::uint32_t CR_PLLON = 1u << 24;
constexpr std::uint32_t CR_PLLRDY = 1u << 25;
constexpr std::uint32_t CFGR_SW_MASK = 3u << 0;
constexpr std::uint32_t CFGR_SW_PLL = 3u << 0;
constexpr std::uint32_t CFGR_SWS_MASK = 3u << 2;
constexpr std::uint32_t CFGR_SWS_PLL = 3u << 2;
constexpr std::uint32_t CFGR_PLLSRC_HSE = 1u << 16;  // cleared: HSI16 feeds the PLL
constexpr std::uint32_t CFGR_PLLMUL_MASK = 0xFu << 18;
constexpr std::uint32_t CFGR_PLLMUL_4 = 1u << 18;
constexpr std::uint32_t CFGR_PLLDIV_MASK = 3u << 22;
constexpr std::uint32_t CFGR_PLLDIV_2 = 1u << 22;
constexpr std::uint32_t IOPENR_GPIOA = 1u << 0;
constexpr std::uint32_t IOPENR_GPIOB = 1u << 1;
constexpr std::uint32_t APB1ENR_TIM2 = 1u << 0;
constexpr std::uint32_t APB1ENR_USART2 = 1u << 17;
constexpr std::uint32_t APB1ENR_I2C1 = 1u << 21;
constexpr std::uint32_t APB1ENR_PWR = 1u << 28;
}  // namespace rcc

namespace pwr {
constexpr std::uint32_t base = 0x40007000u;
inline volatile std::uint32_t& CR() { return reg(base + 0x00u); }
inline volatile std::uint32_t& CSR() { return reg(base + 0x04u); }
constexpr std::uint32_t CR_VOS_MASK = 3u << 11;
constexpr std::uint32_t CR_VOS_RANGE1 = 1u << 11;  // 1.8 V core: needed for 32 MHz
constexpr std::uint32_t CSR_VOSF = 1u << 4;        // set while the regulator is changing
}  // namespace pwr

namespace flash {
constexpr std::uint32_t base = 0x40022000u;
inline volatile std::uint32_t& ACR() { return reg(base + 0x00u); }
constexpr std::uint32_t ACR_LATENCY = 1u << 0;  // one wait state (needed above 16 MHz)
constexpr std::uint32_t ACR_PRFTEN = 1u << 1;   // prefetch
}  // namespace flash

namespace gpio {
constexpr std::uint32_t A = 0x50000000u;
constexpr std::uint32_t B = 0x50000400u;
inline volatile std::uint32_t& MODER(std::uint32_t port) { return reg(port + 0x00u); }
inline volatile std::uint32_t& OTYPER(std::uint32_t port) { return reg(port + 0x04u); }
inline volatile std::uint32_t& OSPEEDR(std::uint32_t port) { return reg(port + 0x08u); }
inline volatile std::uint32_t& PUPDR(std::uint32_t port) { return reg(port + 0x0Cu); }
inline volatile std::uint32_t& AFRL(std::uint32_t port) { return reg(port + 0x20u); }
inline volatile std::uint32_t& AFRH(std::uint32_t port) { return reg(port + 0x24u); }
}  // namespace gpio

namespace tim2 {
constexpr std::uint32_t base = 0x40000000u;
inline volatile std::uint32_t& CR1() { return reg(base + 0x00u); }
inline volatile std::uint32_t& EGR() { return reg(base + 0x14u); }
inline volatile std::uint32_t& CNT() { return reg(base + 0x24u); }
inline volatile std::uint32_t& PSC() { return reg(base + 0x28u); }
inline volatile std::uint32_t& ARR() { return reg(base + 0x2Cu); }
constexpr std::uint32_t CR1_CEN = 1u << 0;
constexpr std::uint32_t EGR_UG = 1u << 0;
}  // namespace tim2

namespace usart2 {
constexpr std::uint32_t base = 0x40004400u;
inline volatile std::uint32_t& CR1() { return reg(base + 0x00u); }
inline volatile std::uint32_t& BRR() { return reg(base + 0x0Cu); }
inline volatile std::uint32_t& ISR() { return reg(base + 0x1Cu); }
inline volatile std::uint32_t& TDR() { return reg(base + 0x28u); }
constexpr std::uint32_t CR1_UE = 1u << 0;
constexpr std::uint32_t CR1_TE = 1u << 3;
constexpr std::uint32_t ISR_TC = 1u << 6;
constexpr std::uint32_t ISR_TXE = 1u << 7;
}  // namespace usart2

namespace i2c1 {
constexpr std::uint32_t base = 0x40005400u;
inline volatile std::uint32_t& CR1() { return reg(base + 0x00u); }
inline volatile std::uint32_t& CR2() { return reg(base + 0x04u); }
inline volatile std::uint32_t& TIMINGR() { return reg(base + 0x10u); }
inline volatile std::uint32_t& ISR() { return reg(base + 0x18u); }
inline volatile std::uint32_t& ICR() { return reg(base + 0x1Cu); }
inline volatile std::uint32_t& RXDR() { return reg(base + 0x24u); }
inline volatile std::uint32_t& TXDR() { return reg(base + 0x28u); }
constexpr std::uint32_t CR1_PE = 1u << 0;
constexpr std::uint32_t CR2_RD_WRN = 1u << 10;
constexpr std::uint32_t CR2_START = 1u << 13;
constexpr std::uint32_t CR2_STOP = 1u << 14;
constexpr std::uint32_t CR2_NBYTES_SHIFT = 16;
constexpr std::uint32_t CR2_AUTOEND = 1u << 25;
constexpr std::uint32_t ISR_TXIS = 1u << 1;
constexpr std::uint32_t ISR_RXNE = 1u << 2;
constexpr std::uint32_t ISR_NACKF = 1u << 4;
constexpr std::uint32_t ISR_STOPF = 1u << 5;
constexpr std::uint32_t ISR_TC = 1u << 6;
constexpr std::uint32_t ISR_BUSY = 1u << 15;
constexpr std::uint32_t ICR_NACKCF = 1u << 4;
constexpr std::uint32_t ICR_STOPCF = 1u << 5;
}  // namespace i2c1

}  // namespace stm32l053
