// Closing the loop of the complexity method: the STM32L053 cycles predicted for the tilt
// filters (operation counts x measured cycles per operation) beside the cycles measured for the
// whole firmware step on the emulated Cortex-M0+ (benchmarks/cortex_m0, steps.json).
//
// Predicted = the filter's own arithmetic (complexity::step at the tilt dimensions, priced by the
// emulated STM32L053 profile of mcu.hpp) + the tilt model's arithmetic and trigonometry per call
// (hand-counted from examples/tilt/tilt_model.hpp and tilt_units.hpp, priced alike, with the
// measured cost of sinf, cosf, atan2f or their fixed-point versions) + the runner's accelerometer
// angle (one atan2, KF) or frame rotation (one sin/cos pair and 5 mul, 2 add; EKF, UKF, hybrid).
// What it leaves out is what an operation count cannot see: loads, stores, loop control, calls,
// comparisons and the runner's sample conversion; the error column says how much that is.
#pragma once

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

/// Measured cost of one transcendental call on the emulated M0+ (bench.py ops, ops.json): float
/// sinf 2876, cosf 2965, atan2f 4430; q16_16 sin 373, atan2 3080; q1_31 sin 338, atan2 3145
/// (cos of the Q formats taken equal to their sin: the same kernel with a quarter-turn shift).
struct Trig {
  double sin, cos, atan2;
};
inline Trig trig_cycles(mcu::Format f) {
  switch (f) {
    case mcu::Format::q16_16: return {373, 373, 3080};
    case mcu::Format::q1_31: return {338, 338, 3145};
    default: return {2876, 2965, 4430};
  }
}

struct TiltVariant {
  const char* name;  // firmware variant prefix: kf, ekf, ukf, hybrid
  cx::Filter filter;
  int m;
};
inline constexpr TiltVariant tilt_variants[] = {
    {"kf", cx::Filter::kf, 1},  // m = 1: the sequential (scalar) path
    {"ekf", cx::Filter::ekf, 2},
    {"ukf", cx::Filter::ukf, 2},
    {"hybrid", cx::Filter::hybrid, 2},
};

/// Predicted cycles of one tilt step of `v` on `profile`.
inline double predicted_tilt_cycles(const TiltVariant& v, const mcu::CostProfile& profile,
                                    double* filter_part = nullptr) {
  const cx::Arithmetic arith =
      (profile.format == mcu::Format::q16_16 || profile.format == mcu::Format::q1_31)
          ? cx::Arithmetic::fixed
          : cx::Arithmetic::ieee;
  const cx::StepCost step = cx::step(v.filter, 2, v.m, 1, arith);
  const cx::Calls calls = step.calls();
  const Trig t = trig_cycles(profile.format);
  // Per call (tilt_model.hpp): f = F x + B u written out, 2 add 4 mul; h = g [sin, cos] of
  // (theta - center), with sin_cos scaling the angle once: 1 add 3 mul + sin + cos;
  // dh/dx: 2 add 3 mul + sin + cos.
  cx::Ops model = static_cast<cx::count_t>(calls.f) * cx::Ops{2, 4, 0, 0} +
                  static_cast<cx::count_t>(calls.h) * cx::Ops{1, 3, 0, 0} +
                  static_cast<cx::count_t>(calls.h_jacobian) * cx::Ops{2, 3, 0, 0};
  double trig = static_cast<double>(calls.h + calls.h_jacobian) * (t.sin + t.cos);
  if (v.filter == cx::Filter::kf) {
    trig += t.atan2;  // the accelerometer angle atan2(a_y, a_z)
  } else {
    model += cx::Ops{2, 5, 0, 0};  // z turned into the predicted frame
    trig += t.sin + t.cos;
  }
  const double filter_cycles = mcu::cycles(profile, step.total());
  if (filter_part != nullptr) *filter_part = filter_cycles;
  return filter_cycles + mcu::cycles(profile, model) + trig;
}

/// step_cycles_mean of `variant` in a steps.json written by benchmarks/cortex_m0/bench.py step;
/// negative when absent.
inline double measured_step_cycles(const std::string& json, const std::string& variant) {
  const std::string key = "\"variant\": \"" + variant + "\"";
  const std::size_t at = json.find(key);
  if (at == std::string::npos) return -1;
  const std::string field = "\"step_cycles_mean\":";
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

/// Mean step cycles recorded in docs/cortex_m0_benchmark.md (bash benchmarks/cortex_m0/run.sh
/// build/cortex-m0plus out/cortex_m0: 2,599 steps of BROAD trial 02 at 26 Hz, 0 wait states),
/// used when no steps.json of a fresh run is found. In steps.json's format.
inline const char* recorded_steps_json() {
  return "{\"variant\": \"kf_float\", \"step_cycles_mean\": 20456}"
         "{\"variant\": \"kf_q16_16\", \"step_cycles_mean\": 30510}"
         "{\"variant\": \"kf_q1_31\", \"step_cycles_mean\": 22089}"
         "{\"variant\": \"ekf_float\", \"step_cycles_mean\": 30406}"
         "{\"variant\": \"ekf_q16_16\", \"step_cycles_mean\": 40794}"
         "{\"variant\": \"ekf_q1_31\", \"step_cycles_mean\": 31529}"
         "{\"variant\": \"ukf_float\", \"step_cycles_mean\": 72885}"
         "{\"variant\": \"ukf_q16_16\", \"step_cycles_mean\": 71124}"
         "{\"variant\": \"ukf_q1_31\", \"step_cycles_mean\": 69148}"
         "{\"variant\": \"hybrid_float\", \"step_cycles_mean\": 60514}"
         "{\"variant\": \"hybrid_q16_16\", \"step_cycles_mean\": 60719}"
         "{\"variant\": \"hybrid_q1_31\", \"step_cycles_mean\": 58461}";
}

/// Prints the comparison for every tilt variant and scalar found in `steps_json` (a path; the
/// recorded figures when it does not exist); returns false when there is nothing to compare.
inline bool print_closed_loop(const std::string& steps_json, const std::string& csv_path) {
  std::string json = read_file(steps_json);
  std::printf("\n== closed loop: predicted against emulated STM32L053 cycles, tilt case (n=2, p=1)\n");
  if (json.empty()) {
    json = recorded_steps_json();
    std::printf("   measured: no %s (run benchmarks/cortex_m0/run.sh, or --measured FILE);\n"
                "   using the figures recorded in docs/cortex_m0_benchmark.md\n",
                steps_json.c_str());
  } else {
    std::printf("   measured: %s (step_cycles_mean: the whole firmware step, 0 wait states)\n",
                steps_json.c_str());
  }
  std::printf("%-18s %14s %16s %16s %9s\n", "variant", "filter ops", "predicted", "measured",
              "error");
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (csv) std::fprintf(csv, "variant,filter_cycles,predicted_cycles,measured_cycles,error\n");
  const mcu::CostProfile* emulated[] = {&mcu::emulated::stm32l053_float,
                                        &mcu::emulated::stm32l053_q16_16,
                                        &mcu::emulated::stm32l053_q1_31};
  bool any = false;
  for (const auto& v : tilt_variants) {
    for (const auto* pr : emulated) {
      const std::string name = std::string(v.name) + "_" + mcu::to_string(pr->format);
      const double measured = measured_step_cycles(json, name);
      if (measured <= 0) continue;
      double filter = 0;
      const double predicted = predicted_tilt_cycles(v, *pr, &filter);
      const double error = (predicted - measured) / measured;
      std::printf("%-18s %14.0f %16.0f %16.0f %+8.1f%%\n", name.c_str(), filter, predicted,
                  measured, 100.0 * error);
      if (csv) std::fprintf(csv, "%s,%.0f,%.0f,%.0f,%.4f\n", name.c_str(), filter, predicted, measured, error);
      any = true;
    }
  }
  if (csv) std::fclose(csv);
  if (!any) std::printf("   (no tilt variant in that file)\n");
  return any;
}

} // namespace microkf_bench
