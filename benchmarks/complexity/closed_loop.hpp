// Closing the loop of the complexity method: the STM32L053 cycles predicted for the tilt
// filters beside the cycles measured for the same firmware step on the emulated Cortex-M0+
// (benchmarks/cortex_m0, steps.json: microkf_fw_step(), one predict + update on inputs
// microkf_fw_load() has prepared).
//
// Predicted = counts x measured costs, nothing fitted to the step totals:
//  - the filter's own equations: complexity::step at the tilt dimensions (KF n=2, m=1, p=1 on
//    the accelerometer angle; EKF, UKF, hybrid n=2, m=2, p=1 on the gravity vector), priced by
//    the emulated STM32L053 profile of mcu.hpp;
//  - the model and the runner: hand counts (closed_loop_counts.hpp) priced by the same profile
//    and, for what is not one of its four classes (comparisons, conversions through soft double,
//    trigonometry at the operands the model passes), by the single-operation benchmark's
//    figures (closed_loop_costs.hpp);
//  - the structure-aware variants (fast_ekf_*): the hand count of their whole step priced by
//    the benchmark of their own kernels.
// What it leaves out is listed in closed_loop_counts.hpp; the error column says how much that is.
#pragma once

#include "closed_loop_costs.hpp"
#include "closed_loop_counts.hpp"

#include "microkf/complexity.hpp"
#include "microkf/mcu.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace microkf_bench {

namespace cx = microkf::complexity;
namespace mcu = microkf::mcu;

struct TiltVariant {
  const char* name;  // firmware variant prefix: kf, ekf, ukf, hybrid
  Kind kind;
  cx::Filter filter;
  int m;
};
inline constexpr TiltVariant tilt_variants[] = {
    {"kf", Kind::kf, cx::Filter::kf, 1},  // m = 1: the sequential (scalar) path
    {"ekf", Kind::ekf, cx::Filter::ekf, 2},
    {"ukf", Kind::ukf, cx::Filter::ukf, 2},
    {"hybrid", Kind::hybrid, cx::Filter::hybrid, 2},
};

/// Predicted cycles of one step, by where they go.
struct Prediction {
  double filter = 0;       ///< the filter's equations (complexity.hpp)
  double arithmetic = 0;   ///< model and runner add/mul/div/sqrt, in T and in float
  double trig = 0;         ///< sin, cos, atan2
  double conversions = 0;  ///< float/double <-> T and int64, run-time double constants
  double compares = 0;     ///< float comparisons and finiteness tests of the runner
  double memory = 0;       ///< loads and stores of the filter's and model's matrix elements
  double total() const { return filter + arithmetic + trig + conversions + compares + memory; }
};

inline const mcu::CostProfile& emulated_profile(mcu::Format f) {
  switch (f) {
    case mcu::Format::q16_16: return mcu::emulated::stm32l053_q16_16;
    case mcu::Format::q1_31: return mcu::emulated::stm32l053_q1_31;
    default: return mcu::emulated::stm32l053_float;
  }
}

/// Predicted cycles of one generic tilt step of `v` in format `f`.
inline Prediction predict_generic(const TiltVariant& v, mcu::Format f) {
  const mcu::CostProfile& scalar = emulated_profile(f);
  const mcu::CostProfile& real = mcu::emulated::stm32l053_float;
  const FloatCosts fc;
  const FixedCosts qc = fixed_costs(f);
  const bool fixed = is_fixed(f);
  const cx::StepCost step = cx::step(v.filter, 2, v.m, 1, fixed ? cx::Arithmetic::fixed
                                                                 : cx::Arithmetic::ieee);
  const StepCounts c = generic_step_counts(v.kind, f);
  Prediction p;
  p.filter = mcu::cycles(scalar, step.total());
  p.arithmetic = mcu::cycles(scalar, c.scalar) + mcu::cycles(real, c.real);
  if (fixed) {
    const double pair = 2 * qc.sin;
    p.trig = (c.sin_cos_zero + c.sin_cos_spread + c.sin_cos_frame) * pair;
  } else {
    p.trig = c.sin_cos_zero * (fc.sin_at_zero + fc.cos_at_zero) +
             c.sin_cos_spread * (fc.sin_spread + fc.cos_spread) +
             c.sin_cos_frame * (fc.sin_recording + fc.cos_recording);
  }
  p.trig += c.atan2_frame * fc.atan2_recording;
  p.conversions = c.to_scalar * qc.from_float + c.real_to_int64 * fc.float_to_int64 +
                  c.int_to_real * fc.int_to_float + c.square_to_real * fc.square_to_float +
                  c.half_turn * (fixed ? qc.pi_over : fc.pi_over_to_float) +
                  c.unit_to_scalar * (fixed ? qc.from_double : fc.double_to_float) +
                  c.inverse_power * qc.inverse_power;
  p.compares = c.real_compare * fc.compare;
  // The filter's and the model's additions and multiplications work on Eigen matrices in RAM
  // (the runner's float arithmetic works on locals: not charged).
  const cx::Ops on_elements = step.total() + c.scalar;
  p.memory = static_cast<double>(on_elements.adds + on_elements.muls) * element_overhead(f);
  return p;
}

/// Predicted cycles of one structure-aware step (fast_ekf_float, fast_ekf_q16_16).
inline Prediction predict_fast(mcu::Format f) {
  const FastCounts c = fast_step_counts(f);
  Prediction p;
  if (f == mcu::Format::float32) {
    const mcu::CostProfile& pr = mcu::emulated::stm32l053_float;
    const FloatCosts fc;
    p.arithmetic = c.add * pr.cycles.add + c.mul * pr.cycles.mul + c.div * pr.cycles.div;
    p.trig = c.sin_cos * fc.fast_sin_cos;
    p.compares = c.compare * fc.compare + c.isfinite * fc.isfinite;
  } else {
    const FastFixedCosts k;
    p.arithmetic = c.add * k.add + c.mul_unit * k.mul_unit +
                   c.mul_unit_by_fine * k.mul_unit_by_fine + c.mul_gain * k.mul_gain +
                   c.mul_gain_unit * k.mul_gain_unit + c.mul_gain_fine * k.mul_gain_fine +
                   c.release * k.release + c.gains * k.gains;
    p.trig = c.sin_cos * k.sin_cos;
  }
  return p;
}

/// `field` (default step_cycles_mean) of `variant` in a steps.json written by
/// benchmarks/cortex_m0/bench.py step; negative when absent.
inline double measured_step_cycles(const std::string& json, const std::string& variant,
                                   const char* name = "step_cycles_mean") {
  const std::string key = "\"variant\": \"" + variant + "\"";
  const std::size_t at = json.find(key);
  if (at == std::string::npos) return -1;
  const std::string field = std::string("\"") + name + "\":";
  const std::size_t f = json.find(field, at);
  const std::size_t next = json.find("\"variant\":", at + key.size());
  if (f == std::string::npos || (next != std::string::npos && f > next)) return -1;
  return std::strtod(json.c_str() + f + field.size(), nullptr);
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Mean step cycles of the committed firmware on the emulated Cortex-M0+, used when no
/// steps.json of a fresh run is found (in steps.json's format), measured by
///   MICROKF_CM0_GATED_VARIANTS= bash benchmarks/cortex_m0/run.sh build/cortex-m0plus
///       out/cortex_m0        (or bench.py step on the variant ELFs, see docs/complexity.md)
/// over 35 of the 2,599 samples of BROAD trial 02 at 26 Hz, spread over rest and motion.
inline const char* recorded_steps_json() {
  return "{\"variant\": \"kf_float\", \"step_cycles_mean\": 18934, \"soft_double_cycles_mean\": 937}"
         "{\"variant\": \"kf_q16_16\", \"step_cycles_mean\": 32516, \"soft_double_cycles_mean\": 15964}"
         "{\"variant\": \"kf_q1_31\", \"step_cycles_mean\": 24780, \"soft_double_cycles_mean\": 9763}"
         "{\"variant\": \"ekf_float\", \"step_cycles_mean\": 28999, \"soft_double_cycles_mean\": 1055}"
         "{\"variant\": \"ekf_q16_16\", \"step_cycles_mean\": 42664, \"soft_double_cycles_mean\": 20923}"
         "{\"variant\": \"ekf_q1_31\", \"step_cycles_mean\": 34075, \"soft_double_cycles_mean\": 13487}"
         "{\"variant\": \"ukf_float\", \"step_cycles_mean\": 68395, \"soft_double_cycles_mean\": 1291}"
         "{\"variant\": \"ukf_q16_16\", \"step_cycles_mean\": 73303, \"soft_double_cycles_mean\": 26614}"
         "{\"variant\": \"ukf_q1_31\", \"step_cycles_mean\": 72182, \"soft_double_cycles_mean\": 24541}"
         "{\"variant\": \"hybrid_float\", \"step_cycles_mean\": 56858, \"soft_double_cycles_mean\": 1291}"
         "{\"variant\": \"hybrid_q16_16\", \"step_cycles_mean\": 62417, \"soft_double_cycles_mean\": 24762}"
         "{\"variant\": \"hybrid_q1_31\", \"step_cycles_mean\": 61534, \"soft_double_cycles_mean\": 22682}"
         "{\"variant\": \"fast_ekf_float\", \"step_cycles_mean\": 6371, \"soft_double_cycles_mean\": 0}"
         "{\"variant\": \"fast_ekf_q16_16\", \"step_cycles_mean\": 1696, \"soft_double_cycles_mean\": 0}";
}

/// The goal of the closed loop: every prediction within 15 % of the measured step.
inline constexpr double closed_loop_goal = 0.15;

/// Prints the comparison for every tilt variant found in `steps_json` (a path; the recorded
/// figures when it does not exist); returns false when there is nothing to compare.
inline bool print_closed_loop(const std::string& steps_json, const std::string& csv_path) {
  std::string json = read_file(steps_json);
  std::printf("\n== closed loop: predicted against emulated STM32L053 cycles, tilt case (n=2, p=1)\n");
  if (json.empty()) {
    json = recorded_steps_json();
    std::printf("   measured: no %s (run benchmarks/cortex_m0/run.sh, or --measured FILE);\n"
                "   using the figures recorded in benchmarks/complexity/closed_loop.hpp\n",
                steps_json.c_str());
  } else {
    std::printf("   measured: %s (step_cycles_mean: microkf_fw_step, 0 wait states)\n",
                steps_json.c_str());
  }
  std::printf("   predicted = counts x measured cycles per operation (closed_loop_counts.hpp,\n"
              "   closed_loop_costs.hpp); goal: within %.0f %%\n", 100 * closed_loop_goal);
  std::printf("   soft dbl: measured self cycles of libgcc's double routines in the step (steps.json\n"
              "   soft_double_cycles_mean), the measured part of what 'convert' predicts (its\n"
              "   inline rounding and saturation run in the caller)\n");
  std::printf("%-16s %7s %6s %6s %7s %6s %6s %9s %9s %7s %5s %8s\n", "variant", "filter",
              "arith", "trig", "convert", "compare", "memory", "predicted", "measured", "error",
              "goal", "soft dbl");
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (csv)
    std::fprintf(csv, "variant,filter_cycles,arithmetic_cycles,trig_cycles,conversion_cycles,"
                      "compare_cycles,memory_cycles,predicted_cycles,measured_cycles,error,"
                      "measured_soft_double_cycles\n");
  const auto row = [&](const std::string& name, const Prediction& p) {
    const double measured = measured_step_cycles(json, name);
    if (measured <= 0) return false;
    const double soft = measured_step_cycles(json, name, "soft_double_cycles_mean");
    const double predicted = p.total();
    const double error = (predicted - measured) / measured;
    char soft_text[16] = "-";
    if (soft >= 0) std::snprintf(soft_text, sizeof soft_text, "%.0f", soft);
    std::printf("%-16s %7.0f %6.0f %6.0f %7.0f %6.0f %6.0f %9.0f %9.0f %+6.1f%% %5s %8s\n",
                name.c_str(), p.filter, p.arithmetic, p.trig, p.conversions, p.compares,
                p.memory, predicted, measured, 100.0 * error,
                std::fabs(error) <= closed_loop_goal ? "met" : "MISS", soft_text);
    if (csv)
      std::fprintf(csv, "%s,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%.4f,%.0f\n",
                   name.c_str(), p.filter, p.arithmetic, p.trig, p.conversions, p.compares,
                   p.memory, predicted,
                   measured, error, soft);
    return true;
  };
  const mcu::Format formats[] = {mcu::Format::float32, mcu::Format::q16_16, mcu::Format::q1_31};
  bool any = false;
  for (const auto& v : tilt_variants)
    for (const auto f : formats)
      any |= row(std::string(v.name) + "_" + mcu::to_string(f), predict_generic(v, f));
  for (const auto f : {mcu::Format::float32, mcu::Format::q16_16})
    any |= row(std::string("fast_ekf_") + mcu::to_string(f), predict_fast(f));
  if (csv) std::fclose(csv);
  if (!any) std::printf("   (no tilt variant in that file)\n");
  return any;
}

} // namespace microkf_bench
