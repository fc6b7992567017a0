// Host build of one firmware variant: the same variant source, the same output format, fed the
// same raw IMU samples the emulated firmware reads over I2C. The emulator harness compares the
// firmware's UART text and its raw filter state with this program's output.
//
//   host_reference <samples.csv> uart    lines exactly as the firmware prints them (step_us = 0)
//   host_reference <samples.csv> state   per sample: hex words of microkf_fw_state_words
//
// samples.csv rows: gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z in sensor LSB (imu_samples.py).
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "filter_port.hpp"
#include "format.hpp"

int main(int argc, char** argv) {
  if (argc != 3 || (std::strcmp(argv[2], "uart") != 0 && std::strcmp(argv[2], "state") != 0)) {
    std::fprintf(stderr, "usage: %s <samples.csv> uart|state\n", argv[0]);
    return 2;
  }
  const bool uart = std::strcmp(argv[2], "uart") == 0;
  std::FILE* in = std::fopen(argv[1], "r");
  if (in == nullptr) {
    std::fprintf(stderr, "cannot open %s\n", argv[1]);
    return 1;
  }
  if (uart) {
    // The firmware's banner (main.cpp).
    std::printf("# microkf tilt %s\r\n# sample,angle_mdeg,bias_mdps,status,step_us\r\n",
                microkf_fw_variant());
  }
  microkf_fw_reset();
  int g[3];
  int a[3];
  char line[microkf_fw::line_capacity];
  for (std::uint32_t sample = 0;
       std::fscanf(in, "%d,%d,%d,%d,%d,%d", &g[0], &g[1], &g[2], &a[0], &a[1], &a[2]) == 6;
       ++sample) {
    lsm6ds3::RawSample raw{};
    for (int i = 0; i < 3; ++i) {
      raw.gyro[i] = static_cast<std::int16_t>(g[i]);
      raw.accel[i] = static_cast<std::int16_t>(a[i]);
    }
    microkf_fw_load(&raw);
    microkf_fw_step();
    if (uart) {
      MicrokfFwEstimate e{};
      microkf_fw_read(&e);
      const std::size_t n = microkf_fw::format_line(sample, e, 0u, line);
      std::fwrite(line, 1, n, stdout);
    } else {
      std::uint32_t words[microkf_fw_max_state_words] = {};
      const std::uint32_t count = microkf_fw_state_words(words);
      for (std::uint32_t i = 0; i < count; ++i) {
        std::printf(i == 0 ? "%08x" : " %08x", static_cast<unsigned>(words[i]));
      }
      std::printf("\n");
    }
  }
  std::fclose(in);
  return 0;
}
