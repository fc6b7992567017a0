// Cost profiles of microcontrollers: cycles per arithmetic operation, per number format.
//
// A profile turns the exact operation counts of microkf/complexity.hpp into a predicted time per
// filter step and a CPU load at a given step rate, before any firmware is written (the method of
// Valade et al., "Embedded Kalman filters", Sensors 2017, 17(12):2810, section 4).
//
// Two kinds of profile are provided:
//  - "paper": the operations-per-second table of that paper, one figure per controller and per
//    number format, applied alike to every operation class (as the paper does).
//  - "emulated": cycles per operation class measured on the emulated Cortex-M0+ of the STM32L053
//    (benchmarks/cortex_m0, M0+ timing table, 0 wait states); divides and square roots cost
//    several times an addition there, and the per-class figures say so. They replace the
//    paper's STM32L053 figures; the paper's stay as a second profile for comparison.
//
// Everything is constexpr; no iostream, no heap: usable on the target itself (for example to
// pick a filter rate at start-up).
#pragma once

#include "microkf/complexity.hpp"

#include <cstddef>
#include <cstdint>

namespace microkf {
namespace mcu {

/// Number format a profile applies to.
enum class Format : std::uint8_t { float32, float64, q16_16, q1_31 };

constexpr const char* to_string(Format f) noexcept {
  switch (f) {
    case Format::float32: return "float";
    case Format::float64: return "double";
    case Format::q16_16: return "q16_16";
    case Format::q1_31: return "q1_31";
  }
  return "?";
}

/// Cycles per operation of each class counted by complexity::Ops (mean, including the call and
/// return of a library routine where the operation is one).
struct OperationCycles {
  double add = 0;   ///< addition or subtraction
  double mul = 0;   ///< multiplication
  double div = 0;   ///< division
  double sqrt = 0;  ///< square root
};

/// One controller running one number format.
struct CostProfile {
  const char* mcu;       ///< controller name, e.g. "STM32L053"
  const char* basis;     ///< "paper" (ops/s table) or "emulated" (measured cycles per class)
  double clock_hz;       ///< core clock the figures assume
  Format format;         ///< number format the figures are for
  OperationCycles cycles;
};

/// Every operation class at the same cost: the paper's model, `ops_per_second` operations of
/// any kind per second at `clock_hz`.
constexpr OperationCycles uniform_cycles(double clock_hz, double ops_per_second) noexcept {
  const double c = clock_hz / ops_per_second;
  return OperationCycles{c, c, c, c};
}

/// Predicted cycles of `ops` under `profile`.
constexpr double cycles(const CostProfile& profile, const complexity::Ops& ops) noexcept {
  return static_cast<double>(ops.adds) * profile.cycles.add +
         static_cast<double>(ops.muls) * profile.cycles.mul +
         static_cast<double>(ops.divs) * profile.cycles.div +
         static_cast<double>(ops.sqrts) * profile.cycles.sqrt;
}

/// Predicted seconds for `ops` (plus `extra_cycles`, e.g. the user's model functions).
constexpr double seconds(const CostProfile& profile, const complexity::Ops& ops,
                         double extra_cycles = 0) noexcept {
  return (cycles(profile, ops) + extra_cycles) / profile.clock_hz;
}

/// Fraction of the CPU taken by one step every 1/rate_hz seconds (1.0 = 100 %).
constexpr double cpu_load(const CostProfile& profile, const complexity::Ops& ops, double rate_hz,
                          double extra_cycles = 0) noexcept {
  return seconds(profile, ops, extra_cycles) * rate_hz;
}

// ---------------------------------------------------------------------------------------------
// The paper's table (Valade et al. 2017, table of operations per second): ATmega328 (8-bit AVR,
// 16 MHz): ~100,000 single-precision float and ~1.5 M fixed-point 32-bit operations per second;
// STM32L053 (Cortex-M0+, 32 MHz): ~180,000 and ~3.6 M; STM32F4x (Cortex-M4/M7, 216 MHz as the
// paper lists it): ~1 M float without the FPU, ~12 M with it, ~100 M fixed point.
// Both Q formats run on 32-bit integer arithmetic, so the paper's fixed-point figure applies to
// q16_16 and q1_31 alike.
namespace paper {
inline constexpr double atmega328_hz = 16e6;
inline constexpr double stm32l053_hz = 32e6;
inline constexpr double stm32f4_hz = 216e6;

inline constexpr CostProfile atmega328_float{"ATmega328", "paper", atmega328_hz, Format::float32,
                                             uniform_cycles(atmega328_hz, 100e3)};
inline constexpr CostProfile atmega328_q16_16{"ATmega328", "paper", atmega328_hz,
                                              Format::q16_16, uniform_cycles(atmega328_hz, 1.5e6)};
inline constexpr CostProfile atmega328_q1_31{"ATmega328", "paper", atmega328_hz, Format::q1_31,
                                             uniform_cycles(atmega328_hz, 1.5e6)};
inline constexpr CostProfile stm32l053_float{"STM32L053", "paper", stm32l053_hz, Format::float32,
                                             uniform_cycles(stm32l053_hz, 180e3)};
inline constexpr CostProfile stm32l053_q16_16{"STM32L053", "paper", stm32l053_hz,
                                              Format::q16_16, uniform_cycles(stm32l053_hz, 3.6e6)};
inline constexpr CostProfile stm32l053_q1_31{"STM32L053", "paper", stm32l053_hz, Format::q1_31,
                                             uniform_cycles(stm32l053_hz, 3.6e6)};
inline constexpr CostProfile stm32f4_soft_float{"STM32F4x (no FPU)", "paper", stm32f4_hz,
                                                Format::float32, uniform_cycles(stm32f4_hz, 1e6)};
inline constexpr CostProfile stm32f4_fpu_float{"STM32F4x (FPU)", "paper", stm32f4_hz,
                                               Format::float32, uniform_cycles(stm32f4_hz, 12e6)};
inline constexpr CostProfile stm32f4_q16_16{"STM32F4x", "paper", stm32f4_hz, Format::q16_16,
                                            uniform_cycles(stm32f4_hz, 100e6)};
inline constexpr CostProfile stm32f4_q1_31{"STM32F4x", "paper", stm32f4_hz, Format::q1_31,
                                           uniform_cycles(stm32f4_hz, 100e6)};
} // namespace paper

// ---------------------------------------------------------------------------------------------
// STM32L053 measured on the emulated Cortex-M0+ (benchmarks/cortex_m0: Unicorn running the
// firmware ELF, each instruction weighted by the Cortex-M0+ timing table, 0 wait states, single-
// cycle multiplier). Mean estimated cycles of one call of each operation on fixed random operands,
// net of an empty call's cost, measured by
//   cmake --preset cortex-m0plus && cmake --build --preset cortex-m0plus --target microkf_cm0_ops
//   /usr/bin/python3 benchmarks/cortex_m0/bench.py ops
//       build/cortex-m0plus/benchmarks/cortex_m0/microkf_cm0_ops.elf --out out/cortex_m0
// (ops.json, "profile"). Float is libgcc's soft float (a subtraction costs 106, an addition
// 100: the class uses the addition); the Q formats are microkf's saturating kernels
// (scalar/fixed.hpp: a multiply from four 16x16 partial products, a shift-subtract divide).
namespace emulated {
inline constexpr double stm32l053_hz = 32e6;
inline constexpr CostProfile stm32l053_float{"STM32L053", "emulated", stm32l053_hz,
                                             Format::float32, OperationCycles{100, 153, 460, 396}};
inline constexpr CostProfile stm32l053_q16_16{"STM32L053", "emulated", stm32l053_hz,
                                              Format::q16_16, OperationCycles{32, 60, 456, 736}};
inline constexpr CostProfile stm32l053_q1_31{"STM32L053", "emulated", stm32l053_hz,
                                             Format::q1_31, OperationCycles{32, 60, 460, 879}};
} // namespace emulated

/// Every profile, for tables and sweeps: the emulated STM32L053 first (it replaces the paper's
/// STM32L053 figures), the paper's table after it for comparison.
inline constexpr CostProfile profiles[] = {
    emulated::stm32l053_float,
    emulated::stm32l053_q16_16,
    emulated::stm32l053_q1_31,
    paper::atmega328_float,
    paper::atmega328_q16_16,
    paper::atmega328_q1_31,
    paper::stm32l053_float,
    paper::stm32l053_q16_16,
    paper::stm32l053_q1_31,
    paper::stm32f4_soft_float,
    paper::stm32f4_fpu_float,
    paper::stm32f4_q16_16,
    paper::stm32f4_q1_31,
};
inline constexpr std::size_t profile_count = sizeof(profiles) / sizeof(profiles[0]);

} // namespace mcu
} // namespace microkf
