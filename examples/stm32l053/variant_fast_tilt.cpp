// The structure-aware tilt EKF (examples/tilt/tilt_fast_filter.hpp) behind the firmware seam
// (filter_port.hpp): variants fast_ekf_<scalar>, alongside the generic library ones. The step
// itself is compiled in fast_tilt_step.cpp.
//
// MICROKF_FW_SCALAR = q16_16: raw IMU words to the filter's inputs in integer arithmetic
// (FastTiltRawInput), every constant formed at compile time; the image contains no floating-point
// code at all. MICROKF_FW_SCALAR = float: the sensor-side physics of tilt_input.hpp in float
// (as the generic variants), then the fast step in float. The output rate is the IMU's 26 Hz.
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>

#include "fast_tilt_variant.hpp"
#include "filter_port.hpp"
#include "state_words.hpp"
#include "tilt/tilt_fast_input.hpp"

namespace {

using microkf_fw_fast::Filter;
using microkf_fw_fast::Scalar;

#define MICROKF_FW_STR2(x) #x
#define MICROKF_FW_STR(x) MICROKF_FW_STR2(x)
constexpr const char* variant_name = "fast_ekf/" MICROKF_FW_STR(MICROKF_FW_SCALAR);

constexpr double rate_hz = 26.0;
constexpr double dt = 1.0 / rate_hz;
constexpr double pi = 3.14159265358979323846;
constexpr double rad_s_per_lsb = lsm6ds3::gyro_dps_per_lsb * pi / 180.0;
constexpr double m_s2_per_lsb = lsm6ds3::accel_g_per_lsb * 9.80665;
constexpr tilt::TiltParams params{};
constexpr tilt::FastTiltConfig<Scalar> config = tilt::make_fast_tilt_config<Scalar>(params, dt);

// The filter is constructed in microkf_fw_reset(), not by a static constructor.
alignas(Filter) unsigned char filter_storage[sizeof(Filter)];
Filter* filter = nullptr;
tilt::FastTiltInput<Scalar> input{};
microkf::Status last_status = microkf::Status::ok;

// ---- fixed point: integer input conversion and integer output ----------------------------
constexpr tilt::FastTiltRawInput raw_input{params, dt, rad_s_per_lsb, m_s2_per_lsb};

/// Millidegrees (and millidegrees per second) per raw word of the stored angle (bias), with 32
/// fraction bits: mdeg = trunc(raw * k / 2^32), formed at compile time.
constexpr std::uint64_t q32(double v) { return static_cast<std::uint64_t>(v * 4294967296.0 + 0.5); }
constexpr std::uint64_t mdeg_per_angle_raw = q32(config.units.angle / 65536.0 * 180000.0 / pi);
constexpr std::uint64_t mdps_per_bias_raw = q32(config.units.bias / 65536.0 * 180000.0 / pi);

/// trunc(raw * k / 2^32) from 32 x 32-bit products (no 64-bit library multiply); the integer
/// part of k times |raw| must fit 32 bits (|raw| * k / 2^32 is an output in mdeg or mdeg/s).
[[maybe_unused]] std::int32_t scaled_truncated(std::int32_t raw, std::uint64_t k) {
  const std::uint32_t m = microkf::detail::magnitude32(raw);
  const std::uint32_t whole = m * static_cast<std::uint32_t>(k >> 32);
  const auto part = static_cast<std::uint32_t>(
      microkf::detail::umul32_wide(m, static_cast<std::uint32_t>(k)) >> 32);
  const auto v = static_cast<std::int32_t>(whole + part);
  return raw < 0 ? -v : v;
}

// ---- float: the sensor-side physics in float, as the generic variants -----------------------
constexpr auto float_scales = tilt::FastTiltInputScales<float>::make(config);
constexpr float f_rad_s_per_lsb = static_cast<float>(rad_s_per_lsb);
constexpr float f_m_s2_per_lsb = static_cast<float>(m_s2_per_lsb);
constexpr float mdeg_per_rad = static_cast<float>(180000.0 / pi);

using microkf_fw::state_word;


// Templates, so that only the branch of the variant's scalar is instantiated.
template <class S>
tilt::FastTiltInput<S> load(const lsm6ds3::RawSample& raw) {
  if constexpr (tilt::FastTiltScalar<S>::is_fixed_point) {
    return raw_input.convert(raw.gyro, raw.accel);
  } else {
    tilt::ImuSample<float> s;
    s.gyr_x = float(raw.gyro[0]) * f_rad_s_per_lsb;
    s.gyr_y = float(raw.gyro[1]) * f_rad_s_per_lsb;
    s.gyr_z = float(raw.gyro[2]) * f_rad_s_per_lsb;
    s.acc_x = float(raw.accel[0]) * f_m_s2_per_lsb;
    s.acc_y = float(raw.accel[1]) * f_m_s2_per_lsb;
    s.acc_z = float(raw.accel[2]) * f_m_s2_per_lsb;
    return tilt::fast_tilt_input<S>(tilt::make_step_input(s, float(dt), params), params,
                                    float_scales);
  }
}

template <class S>
std::int32_t printable(S stored, std::uint64_t k_fixed) {
  if constexpr (tilt::FastTiltScalar<S>::is_fixed_point) {
    return scaled_truncated(stored.raw(), k_fixed);
  } else {
    return static_cast<std::int32_t>(float(stored) * mdeg_per_rad);
  }
}

}  // namespace

extern "C" const char* microkf_fw_variant() { return variant_name; }

extern "C" void microkf_fw_reset() {
  filter = new (filter_storage) Filter(config);
  last_status = microkf::Status::ok;
}

// Constructed in place (guaranteed copy elision) rather than assigned: no struct copy.
extern "C" void microkf_fw_load(const lsm6ds3::RawSample* raw) {
  new (&input) tilt::FastTiltInput<Scalar>(load<Scalar>(*raw));
}

extern "C" void microkf_fw_step() { last_status = filter->step(input); }

extern "C" void microkf_fw_read(MicrokfFwEstimate* out) {
  out->angle_mdeg = printable(filter->angle(), mdeg_per_angle_raw);
  out->bias_mdps = printable(filter->bias(), mdps_per_bias_raw);
  out->status = static_cast<std::int32_t>(last_status);
}

extern "C" std::uint32_t microkf_fw_state_words(std::uint32_t* out) {
  out[0] = state_word(filter->angle());
  out[1] = state_word(filter->bias());
  out[2] = state_word(filter->p00());
  out[3] = state_word(filter->p01());
  out[4] = state_word(filter->p01());
  out[5] = state_word(filter->p11());
  return 6;
}
