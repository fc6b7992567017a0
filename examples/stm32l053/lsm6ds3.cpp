#include "lsm6ds3.hpp"

#include "i2c.hpp"

namespace lsm6ds3 {

namespace {
std::int16_t little_endian16(const std::uint8_t* bytes) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(bytes[0]) |
                                   (static_cast<std::uint16_t>(bytes[1]) << 8));
}
}  // namespace

bool init() {
  std::uint8_t id = 0;
  if (!stm32l053::i2c1_read_registers(i2c_address, WHO_AM_I, &id, 1u)) return false;
  if (id != who_am_i_lsm6ds3 && id != who_am_i_lsm6dsl) return false;
  return stm32l053::i2c1_write_register(i2c_address, CTRL3_C, ctrl3_bdu | ctrl3_if_inc) &&
         stm32l053::i2c1_write_register(i2c_address, CTRL1_XL, odr_26hz | xl_fs_4g) &&
         stm32l053::i2c1_write_register(i2c_address, CTRL2_G, odr_26hz | g_fs_500dps);
}

bool data_ready() {
  std::uint8_t status = 0;
  if (!stm32l053::i2c1_read_registers(i2c_address, STATUS_REG, &status, 1u)) return false;
  return (status & (status_xlda | status_gda)) == (status_xlda | status_gda);
}

bool read(RawSample& sample) {
  std::uint8_t bytes[12];
  if (!stm32l053::i2c1_read_registers(i2c_address, OUTX_L_G, bytes, sizeof bytes)) return false;
  for (int axis = 0; axis < 3; ++axis) {
    sample.gyro[axis] = little_endian16(bytes + 2 * axis);
    sample.accel[axis] = little_endian16(bytes + 6 + 2 * axis);
  }
  return true;
}

}  // namespace lsm6ds3
