// I2C1 master (PB8 = SCL, PB9 = SDA, alternate function 4; the Nucleo-L053R8 Arduino D15/D14),
// 400 kHz fast mode, polled. Register-oriented transfers as sensors use them.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stm32l053 {

void i2c1_init();
/// Writes one register. False on NACK or timeout.
bool i2c1_write_register(std::uint8_t address7, std::uint8_t reg, std::uint8_t value);
/// Reads `length` (1..255) consecutive registers from `reg` (repeated start). False on failure.
bool i2c1_read_registers(std::uint8_t address7, std::uint8_t reg, std::uint8_t* data,
                         std::size_t length);

}  // namespace stm32l053
