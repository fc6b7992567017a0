// Measured cost of every operation the closed loop counts beyond the four classes of
// complexity::Ops: the emulated STM32L053's cycles per call (M0+ timing table, 0 wait states,
// including the call and the wrapper's push/pop, minus an empty function's), from the
// single-operation benchmark of benchmarks/cortex_m0 (ops.cpp, bench.py op_table), run as
//   cmake --build build/cortex-m0plus -j1 --target microkf_cm0_ops
//   /usr/bin/python3 benchmarks/cortex_m0/bench.py samples
//       examples/tilt/data/02_undisturbed_slow_rotation_B.csv --out out/cortex_m0/samples_26hz.csv
//   /usr/bin/python3 benchmarks/cortex_m0/bench.py ops
//       build/cortex-m0plus/benchmarks/cortex_m0/microkf_cm0_ops.elf --out out/cortex_m0
//       --samples out/cortex_m0/samples_26hz.csv
// (ops.md of that run; run.sh does the same). The add/mul/div/sqrt classes are the profiles of
// include/microkf/mcu.hpp.
//
// Operands where the cost depends on them are the ones the tilt model and runner pass, read off
// the code (not off the step totals): sin/cos at exactly 0 where the EKF evaluates h and its
// Jacobian (at the predicted state, in the frame of the predicted angle), at the sigma-point
// spread +-sqrt(3 P_theta) <= sqrt(3) 5 deg where the unscented update evaluates h, and at the
// recording's accelerometer angles for the frame rotation and the KF's atan2 (64 samples spread
// over the 100 s). Conversions are timed on the values the runner converts (bench.py).
#pragma once

#include "microkf/mcu.hpp"

namespace microkf_bench {

/// Float (newlib libm, libgcc soft float and soft double) operations beyond add/mul/div/sqrt.
struct FloatCosts {
  double compare = 65;           ///< a < b (__aeabi_fcmp*)
  double isfinite = 106;         ///< std::isfinite(float): an unordered and an ordered compare
  double int_to_float = 70;
  double float_to_int = 31;
  double float_to_int64 = 1111;  ///< static_cast<int64_t>(float): libgcc goes through double
  double double_to_float = 70;   ///< a run-time double unit as float (TiltUnits<float>::sin_cos)
  double square_to_float = 435;  ///< float(d * d) of a double parameter (angle_variance's cap)
  double pi_over_to_float = 792; ///< float(pi / unit): the half turn of TiltUnits<float>::wrap
  double sin_at_zero = 85, cos_at_zero = 86;
  double sin_spread = 1845, cos_spread = 2275;        ///< |x| in [1e-3, 0.151] rad
  double sin_recording = 2274, cos_recording = 2578;  ///< the recording's angles
  double atan2_recording = 3946;                      ///< the recording's (a_y, a_z)
  double fast_sin_cos = 986;  ///< FastTiltScalar<float>::sin_cos (binary angle, integer sine)
};

/// The Q formats' operations beyond add/mul/div/sqrt (microkf's kernels; conversions from
/// float and double through libgcc's soft double, as scalar/fixed.hpp writes them).
struct FixedCosts {
  double sin = 324;            ///< q16_16 sin or cos (q1_31: 298)
  double from_float = 2059;    ///< Fixed(float): float -> double -> rounded raw word
  double from_double = 2032;   ///< Fixed(double) of a run-time double (q16_16's angle unit)
  double pi_over = 2751;       ///< Fixed(pi / unit): TiltUnits<q16_16>::wrap's half turn
  double inverse_power = 2566; ///< q1_31(1.0 / (1 << k)): GravityMeasurement::h's 2^-k
};

/// Cycles each addition or multiplication on matrix elements in memory costs beyond the
/// single-operation figure: the loads, stores and unrolled loop of Eigen's kernels. Measured on
/// one 2 x 2 product C = A B in RAM (ops.cpp mat2_product_and_fill minus mat2_fill: q16_16 753
/// cycles, float 1,679) against its 8 multiplications and 4 additions one by one (q16_16
/// 8 x 60 + 4 x 32 = 608, float 8 x 153 + 4 x 100 = 1,624): (753 - 608) / 12 and
/// (1,679 - 1,624) / 12. q1_31 runs the same kernels on the same 32-bit words: q16_16's figure.
inline double element_overhead(microkf::mcu::Format f) {
  return f == microkf::mcu::Format::float32 ? (1679.0 - 1624.0) / 12 : (753.0 - 608.0) / 12;
}

inline FixedCosts fixed_costs(microkf::mcu::Format f) {
  FixedCosts c;
  if (f == microkf::mcu::Format::q1_31) {
    c.sin = 298;
    c.from_float = 2062;
  }
  return c;
}

/// The structure-aware step's q16_16 kernels (examples/tilt/tilt_fast_scalar.hpp).
struct FastFixedCosts {
  double add = 13;               ///< saturating add or subtract (32-bit sign test)
  double mul_unit = 31;          ///< a u, |u| <= 1: two 16 x 16 MULS
  double mul_unit_by_fine = 54;  ///< u v for v at the accumulator's 2^-32
  double mul_gain = 72;          ///< a k, k with 24 fraction bits
  double mul_gain_unit = 53;     ///< a k, 0 <= k <= 1
  double mul_gain_fine = 66;     ///< a k at the accumulator's resolution
  double release = 77;           ///< whole LSB of the pending angle noise
  double sin_cos = 461;          ///< one octant reduction, sine and cosine (recording's angles)
  double gains = 344;            ///< normalised reciprocal of S and both gains
};

} // namespace microkf_bench
