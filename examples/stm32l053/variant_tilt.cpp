// The tilt filter of examples/tilt behind the firmware seam (filter_port.hpp).
//
// Build-time choice: MICROKF_FW_FILTER = kf | ekf | ukf | hybrid and
// MICROKF_FW_SCALAR = float | q16_16 | q1_31 | double (one ELF per pair). The sensor-side
// physics (in-plane rate, noise terms: tilt_input.hpp) runs in float, the MCU's "Real"; the
// filter runs in the chosen scalar. The output rate is the IMU's 26 Hz.
#include <cstdint>
#include <cstring>
#include <new>

#include "filter_port.hpp"
#include "state_words.hpp"
#include "tilt/tilt_runner.hpp"
#include "tilt/tilt_units_fixed.hpp"

#ifndef MICROKF_FW_FILTER
#error "define MICROKF_FW_FILTER (kf, ekf, ukf or hybrid)"
#endif
#ifndef MICROKF_FW_SCALAR
#error "define MICROKF_FW_SCALAR (float, q16_16, q1_31 or double)"
#endif

namespace {

// MICROKF_FW_SCALAR names the type; pasted onto "scalar_" it selects one of these aliases.
using scalar_float = float;
using scalar_double = double;
using scalar_q16_16 = microkf::q16_16;
using scalar_q1_31 = microkf::q1_31;
#define MICROKF_FW_CAT2(a, b) a##b
#define MICROKF_FW_CAT(a, b) MICROKF_FW_CAT2(a, b)
using Scalar = MICROKF_FW_CAT(scalar_, MICROKF_FW_SCALAR);
constexpr tilt::FilterKind kind = tilt::FilterKind::MICROKF_FW_FILTER;
using Real = float;
using Runner = tilt::TiltRunner<kind, Scalar, Real>;

#define MICROKF_FW_STR2(x) #x
#define MICROKF_FW_STR(x) MICROKF_FW_STR2(x)
constexpr const char* variant_name = MICROKF_FW_STR(MICROKF_FW_FILTER) "/" MICROKF_FW_STR(MICROKF_FW_SCALAR);

constexpr double rate_hz = 26.0;
constexpr Real dt = Real(1.0 / rate_hz);
constexpr double pi = 3.14159265358979323846;
constexpr Real rad_s_per_lsb = Real(lsm6ds3::gyro_dps_per_lsb * pi / 180.0);
constexpr Real m_s2_per_lsb = Real(lsm6ds3::accel_g_per_lsb * 9.80665);
constexpr Real mdeg_per_rad = Real(180000.0 / pi);

// The runner is constructed in microkf_fw_reset(), not by a static constructor.
alignas(Runner) unsigned char runner_storage[sizeof(Runner)];
Runner* runner = nullptr;
tilt::StepInput<Real> input{};
microkf::Status last_status = microkf::Status::ok;

using microkf_fw::state_word;

}  // namespace

extern "C" const char* microkf_fw_variant() { return variant_name; }

extern "C" void microkf_fw_reset() {
  runner = new (runner_storage) Runner(tilt::TiltParams{}, 1.0 / rate_hz);
  last_status = microkf::Status::ok;
}

extern "C" void microkf_fw_load(const lsm6ds3::RawSample* raw) {
  tilt::ImuSample<Real> s;
  s.gyr_x = Real(raw->gyro[0]) * rad_s_per_lsb;
  s.gyr_y = Real(raw->gyro[1]) * rad_s_per_lsb;
  s.gyr_z = Real(raw->gyro[2]) * rad_s_per_lsb;
  s.acc_x = Real(raw->accel[0]) * m_s2_per_lsb;
  s.acc_y = Real(raw->accel[1]) * m_s2_per_lsb;
  s.acc_z = Real(raw->accel[2]) * m_s2_per_lsb;
  input = tilt::make_step_input(s, dt, runner->params());
}

extern "C" void microkf_fw_step() { last_status = runner->step(input); }

extern "C" void microkf_fw_read(MicrokfFwEstimate* out) {
  out->angle_mdeg = static_cast<std::int32_t>(runner->angle() * mdeg_per_rad);
  out->bias_mdps = static_cast<std::int32_t>(runner->bias() * mdeg_per_rad);
  out->status = static_cast<std::int32_t>(last_status);
}

extern "C" std::uint32_t microkf_fw_state_words(std::uint32_t* out) {
  const auto& x = runner->filter().x();
  const auto& P = runner->filter().P();
  out[0] = state_word(x(0));
  out[1] = state_word(x(1));
  out[2] = state_word(P(0, 0));
  out[3] = state_word(P(0, 1));
  out[4] = state_word(P(1, 0));
  out[5] = state_word(P(1, 1));
  return 6;
}
