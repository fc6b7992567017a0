// STM32L053 tilt estimator: reads the IMU at its 26 Hz output rate, runs one filter step per
// sample, and prints the estimate and the step's duration over USART2 (115200 8N1).
#include <cstdint>

#include "filter_port.hpp"
#include "format.hpp"
#include "i2c.hpp"
#include "lsm6ds3.hpp"
#include "timer.hpp"
#include "usart.hpp"

int main() {
  stm32l053::timer_init_1mhz();
  stm32l053::usart2_init(115200u);
  stm32l053::i2c1_init();
  stm32l053::usart2_write("# microkf tilt ");
  stm32l053::usart2_write(microkf_fw_variant());
  stm32l053::usart2_write("\r\n# sample,angle_mdeg,bias_mdps,status,step_us\r\n");
  if (!lsm6ds3::init()) {
    stm32l053::usart2_write("# error: no LSM6DS3 answers on I2C1\r\n");
    for (;;) {
    }
  }
  microkf_fw_reset();
  char line[microkf_fw::line_capacity];
  for (std::uint32_t sample = 0;; ++sample) {
    while (!lsm6ds3::data_ready()) {
    }
    lsm6ds3::RawSample raw;  // filled by read() whenever it is used
    if (!lsm6ds3::read(raw)) {
      stm32l053::usart2_write("# error: I2C read failed\r\n");
      continue;
    }
    // Time conversion plus filter step: what the loop spends per sample on estimation.
    const std::uint16_t start = stm32l053::timer_now_us();
    microkf_fw_load(&raw);
    microkf_fw_step();
    const std::uint16_t end = stm32l053::timer_now_us();
    MicrokfFwEstimate estimate;  // every field written by microkf_fw_read()
    microkf_fw_read(&estimate);
    const std::size_t n = microkf_fw::format_line(
        sample, estimate, stm32l053::timer_elapsed_us(start, end), line);
    stm32l053::usart2_write(line, n);
  }
}
