#include "clock.hpp"

#include "registers.hpp"

namespace stm32l053 {

void clock_init_32mhz() {
  // 32 MHz needs the 1.8 V core voltage (range 1, RM0367 6.1.5); the reset default is range 2.
  rcc::APB1ENR() |= rcc::APB1ENR_PWR;
  pwr::CR() = (pwr::CR() & ~pwr::CR_VOS_MASK) | pwr::CR_VOS_RANGE1;
  while (pwr::CSR() & pwr::CSR_VOSF) {
  }

  // Flash: one wait state above 16 MHz in range 1 (RM0367 table 13); set before the switch.
  flash::ACR() |= flash::ACR_LATENCY | flash::ACR_PRFTEN;
  while ((flash::ACR() & flash::ACR_LATENCY) == 0u) {
  }

  rcc::CR() |= rcc::CR_HSI16ON;
  while ((rcc::CR() & rcc::CR_HSI16RDYF) == 0u) {
  }

  // PLL: HSI16 x4 = 64 MHz VCO (max 96 MHz in range 1), /2 = 32 MHz.
  rcc::CR() &= ~rcc::CR_PLLON;
  while (rcc::CR() & rcc::CR_PLLRDY) {
  }
  std::uint32_t cfgr = rcc::CFGR();
  cfgr &= ~(rcc::CFGR_PLLSRC_HSE | rcc::CFGR_PLLMUL_MASK | rcc::CFGR_PLLDIV_MASK);
  cfgr |= rcc::CFGR_PLLMUL_4 | rcc::CFGR_PLLDIV_2;
  rcc::CFGR() = cfgr;
  rcc::CR() |= rcc::CR_PLLON;
  while ((rcc::CR() & rcc::CR_PLLRDY) == 0u) {
  }

  rcc::CFGR() = (rcc::CFGR() & ~rcc::CFGR_SW_MASK) | rcc::CFGR_SW_PLL;
  while ((rcc::CFGR() & rcc::CFGR_SWS_MASK) != rcc::CFGR_SWS_PLL) {
  }
}

}  // namespace stm32l053
