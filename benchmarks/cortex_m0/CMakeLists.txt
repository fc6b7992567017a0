# Firmware side of the emulated Cortex-M0+ benchmark (cross build only; added from
# examples/stm32l053/CMakeLists.txt so that it shares that board's start-up code and linker
# script). The Python harness next to this file runs the ELFs; see README.md.
microkf_add_firmware(microkf_cm0_ops
  LINKER_SCRIPT "${PROJECT_SOURCE_DIR}/examples/stm32l053/stm32l053.ld"
  SOURCES ops.cpp $<TARGET_OBJECTS:microkf_stm32l053_board>
  LIBRARIES microkf::microkf)
# The structure-aware tilt step's kernels (examples/tilt/tilt_fast_scalar.hpp) are measured too.
target_include_directories(microkf_cm0_ops PRIVATE "${PROJECT_SOURCE_DIR}/examples")
