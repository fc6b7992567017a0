# STM32L053 firmware (cross build only: cmake/arm-none-eabi.cmake or the cortex-m0plus preset).
#
# One ELF per (filter, scalar) variant, all sharing the start-up code, drivers and main loop:
#   microkf_stm32l053_<filter>_<scalar>.elf
# Each link prints arm-none-eabi-size and fails if heap or exception symbols got in
# (cmake/microkfFirmware.cmake).
include(microkfFirmware)

set(_ld "${CMAKE_CURRENT_SOURCE_DIR}/stm32l053.ld")

# Start-up, clock and drivers: everything but the main loop and the filter.
add_library(microkf_stm32l053_board OBJECT
  startup.cpp clock.cpp usart.cpp i2c.cpp lsm6ds3.cpp timer.cpp)
target_compile_options(microkf_stm32l053_board PRIVATE -fstack-usage)
target_include_directories(microkf_stm32l053_board PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
microkf_target_warnings(microkf_stm32l053_board)

# microkf_stm32l053_variant(<name> <variant source> [definitions...])
function(microkf_stm32l053_variant name source)
  microkf_add_firmware(microkf_stm32l053_${name}
    LINKER_SCRIPT "${_ld}"
    SOURCES main.cpp format.cpp ${source} $<TARGET_OBJECTS:microkf_stm32l053_board>
    LIBRARIES microkf::microkf
    DEFINITIONS ${ARGN})
  target_include_directories(microkf_stm32l053_${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY MICROKF_FIRMWARE_VARIANTS microkf_stm32l053_${name})
endfunction()

microkf_stm32l053_variant(integrator_float variant_integrator_float.cpp)

# Proof that the heap guard works: these two targets must FAIL to build
# (check_heap_guard.sh builds them and expects the failure). Not part of `all`.
#  - heap_probe_wrapped: calls malloc; the link-time --wrap turns it into an undefined
#    reference to __wrap_malloc.
#  - heap_probe_nm: the same call linked without --wrap, so newlib's real malloc is linked;
#    the post-build nm check must reject the ELF.
microkf_add_firmware(microkf_heap_probe_wrapped EXCLUDE_FROM_ALL
  LINKER_SCRIPT "${_ld}"
  SOURCES heap_probe.cpp $<TARGET_OBJECTS:microkf_stm32l053_board>)
microkf_add_firmware(microkf_heap_probe_nm EXCLUDE_FROM_ALL NO_LINK_WRAP
  LINKER_SCRIPT "${_ld}"
  SOURCES heap_probe.cpp $<TARGET_OBJECTS:microkf_stm32l053_board>)
# newlib's _sbrk needs the heap start symbol `end`, which our linker script deliberately lacks;
# give it one so this probe links like a firmware whose script has a heap would.
target_link_options(microkf_heap_probe_nm PRIVATE "-Wl,--defsym=end=__bss_end")

# The emulated Cortex-M0+ benchmark firmware lives with its harness.
if(EXISTS "${PROJECT_SOURCE_DIR}/benchmarks/cortex_m0/CMakeLists.txt")
  add_subdirectory("${PROJECT_SOURCE_DIR}/benchmarks/cortex_m0"
                   "${CMAKE_BINARY_DIR}/benchmarks/cortex_m0")
endif()
