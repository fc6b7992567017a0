// LSM6DS3-class IMU (LSM6DS3, LSM6DS3TR-C, LSM6DSL share these registers) on I2C1.
//
// Set-up: accelerometer and gyroscope at 26 Hz output data rate, +-4 g and +-500 dps full
// scale, block data update (low and high bytes of one sample never mix), register address
// auto-increment so one 12-byte burst reads a whole sample. Register map and sensitivities
// from the ST LSM6DS3 datasheet (DocID026899), sections 4 and 9.
#pragma once

#include <cstdint>

namespace lsm6ds3 {

constexpr std::uint8_t i2c_address = 0x6A;  // SA0 low; 0x6B with SA0 high
constexpr std::uint8_t WHO_AM_I = 0x0F;
constexpr std::uint8_t CTRL1_XL = 0x10;
constexpr std::uint8_t CTRL2_G = 0x11;
constexpr std::uint8_t CTRL3_C = 0x12;
constexpr std::uint8_t STATUS_REG = 0x1E;
constexpr std::uint8_t OUTX_L_G = 0x22;  // gyro x, y, z then accel x, y, z (OUTX_L_XL = 0x28)
constexpr std::uint8_t who_am_i_lsm6ds3 = 0x69;
constexpr std::uint8_t who_am_i_lsm6dsl = 0x6A;  // LSM6DS3TR-C and LSM6DSL
constexpr std::uint8_t odr_26hz = 0x2u << 4;
constexpr std::uint8_t xl_fs_4g = 0x2u << 2;
constexpr std::uint8_t g_fs_500dps = 0x1u << 2;
constexpr std::uint8_t ctrl3_bdu = 1u << 6;
constexpr std::uint8_t ctrl3_if_inc = 1u << 2;
constexpr std::uint8_t status_xlda = 1u << 0;
constexpr std::uint8_t status_gda = 1u << 1;

/// Sensitivities of the chosen full scales (datasheet table 3).
constexpr double accel_g_per_lsb = 0.122e-3;    // +-4 g: 0.122 mg/LSB
constexpr double gyro_dps_per_lsb = 17.50e-3;   // +-500 dps: 17.50 mdps/LSB

/// One raw sample in sensor LSB, as the registers hold it.
struct RawSample {
  std::int16_t gyro[3];
  std::int16_t accel[3];
};

/// Checks WHO_AM_I and configures both sensors. False if no supported device answers.
bool init();
/// True when both a new gyro and a new accel sample are ready.
bool data_ready();
/// Reads the latest sample (12-byte burst). False on bus failure.
bool read(RawSample& sample);

}  // namespace lsm6ds3
