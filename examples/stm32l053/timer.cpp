#include "timer.hpp"

#include "clock.hpp"
#include "registers.hpp"

namespace stm32l053 {

void timer_init_1mhz() {
  rcc::APB1ENR() |= rcc::APB1ENR_TIM2;
  tim2::CR1() = 0u;
  tim2::PSC() = sysclk_hz / 1000000u - 1u;  // 32 MHz / 32 = 1 MHz
  tim2::ARR() = 0xFFFFu;
  tim2::EGR() = tim2::EGR_UG;  // load the prescaler now, not at the first overflow
  tim2::CR1() = tim2::CR1_CEN;
}

}  // namespace stm32l053
