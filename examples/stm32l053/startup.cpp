// Start-up code and vector table for the STM32L053 (Cortex-M0+).
//
// The core loads SP from word 0 of the vector table and jumps to word 1 (Reset_Handler). The
// reset handler copies .data from flash, clears .bss, runs any static constructors, sets the
// clock and calls main(). All symbols it uses come from stm32l053.ld.
#include <cstdint>

#include "clock.hpp"

extern "C" {
extern std::uint32_t _estack;
extern std::uint32_t __data_start, __data_end, __data_load;
extern std::uint32_t __bss_start, __bss_end;
using InitFunction = void (*)();
extern InitFunction __init_array_start[], __init_array_end[];

// main() itself may not be called from C++ code; this declaration names the same symbol.
int application_main() __asm__("main");
void Reset_Handler();
void Default_Handler();
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler() __attribute__((weak, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
}

namespace {

using Handler = void (*)();

// Armv6-M exception vectors (ARM DDI0419, B1.5.3) followed by the 32 STM32L0 interrupt lines.
// None of the interrupts is enabled by this firmware; all point at the default handler.
struct VectorTable {
  const void* initial_sp;
  Handler core[15];
  Handler irq[32];
};


}  // namespace

// The table must stay constant data (constant-initialised), so no constructor runs for it.
extern "C" __attribute__((section(".isr_vector"), used)) const VectorTable vector_table = {
    &_estack,
    {Reset_Handler, NMI_Handler, HardFault_Handler, nullptr, nullptr, nullptr, nullptr, nullptr,
     nullptr, nullptr, SVC_Handler, nullptr, nullptr, PendSV_Handler, SysTick_Handler},
    {Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler, Default_Handler,
     Default_Handler, Default_Handler}};

extern "C" void Reset_Handler() {
  for (std::uint32_t *src = &__data_load, *dst = &__data_start; dst < &__data_end;) {
    *dst++ = *src++;
  }
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) {
    *dst++ = 0u;
  }
  for (InitFunction* f = __init_array_start; f < __init_array_end; ++f) {
    (*f)();
  }
  stm32l053::clock_init_32mhz();
  application_main();
  for (;;) {
  }
}

// An unexpected interrupt or fault: stop here so a debugger (or the emulator) sees where.
extern "C" void Default_Handler() {
  for (;;) {
  }
}
