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
  startup.cpp clock.cpp usart.cpp i2c.cpp lsm6ds3.cpp timer.cpp errno.cpp)
target_compile_options(microkf_stm32l053_board PRIVATE -fstack-usage)
target_include_directories(microkf_stm32l053_board PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
microkf_target_warnings(microkf_stm32l053_board)

# The main loop and its output format: the same for every variant, compiled once.
add_library(microkf_stm32l053_app OBJECT main.cpp format.cpp)
target_compile_options(microkf_stm32l053_app PRIVATE -fstack-usage)
target_include_directories(microkf_stm32l053_app PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
microkf_target_warnings(microkf_stm32l053_app)

# microkf_stm32l053_variant(<name> <variant source> [definitions...])
function(microkf_stm32l053_variant name source)
  microkf_add_firmware(microkf_stm32l053_${name}
    LINKER_SCRIPT "${_ld}"
    SOURCES ${source} $<TARGET_OBJECTS:microkf_stm32l053_app>
            $<TARGET_OBJECTS:microkf_stm32l053_board>
    LIBRARIES microkf::microkf
    DEFINITIONS ${ARGN})
  target_include_directories(microkf_stm32l053_${name} PRIVATE
    "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/examples")
  # The main loop never reads the raw state; keep it for the emulator's bit-for-bit check.
  target_link_options(microkf_stm32l053_${name} PRIVATE "-Wl,--undefined=microkf_fw_state_words")
  # Manifest entry for the emulator harness, which builds the same variant for the host and
  # compares outputs: sources, definitions and include directories of this ELF.
  set(_defs "")
  foreach(_d IN LISTS ARGN)
    string(APPEND _defs "\"${_d}\", ")
  endforeach()
  set_property(GLOBAL APPEND_STRING PROPERTY MICROKF_FIRMWARE_MANIFEST
    "  \"${name}\": {\"sources\": [\"${CMAKE_CURRENT_SOURCE_DIR}/${source}\", \"${CMAKE_CURRENT_SOURCE_DIR}/format.cpp\"], \"definitions\": [${_defs}\"\"], \"includes\": [\"${CMAKE_CURRENT_SOURCE_DIR}\", \"${PROJECT_SOURCE_DIR}/examples\", \"${PROJECT_SOURCE_DIR}/include\"], \"system_includes\": [\"$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,\", \">\"]},\n")
endfunction()

microkf_stm32l053_variant(integrator_float variant_integrator_float.cpp)

# The tilt filter (examples/tilt) in every filter x scalar pair the MCU can run.
set(MICROKF_FIRMWARE_FILTERS kf ekf ukf hybrid CACHE STRING "Tilt filters built as firmware")
set(MICROKF_FIRMWARE_SCALARS float q16_16 q1_31 CACHE STRING "Scalars built as firmware")
if(EXISTS "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_runner.hpp")
  foreach(_filter IN LISTS MICROKF_FIRMWARE_FILTERS)
    foreach(_scalar IN LISTS MICROKF_FIRMWARE_SCALARS)
      microkf_stm32l053_variant(${_filter}_${_scalar} variant_tilt.cpp
        MICROKF_FW_FILTER=${_filter} MICROKF_FW_SCALAR=${_scalar})
    endforeach()
  endforeach()
endif()

# The structure-aware tilt EKF (examples/tilt/tilt_fast_filter.hpp): fast_ekf_<scalar>.
# Built for the flash goal: the filter step (fast_tilt_step.cpp, the code the benchmark times)
# at the build type's -O2, everything else at -Os, including own -Os copies of the start-up
# code, drivers and main loop (the generic variants keep theirs at -O2).
set(MICROKF_FIRMWARE_FAST_SCALARS float q16_16 CACHE STRING
  "Scalars of the structure-aware tilt EKF built as firmware")
if(EXISTS "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_fast_filter.hpp" AND MICROKF_FIRMWARE_FAST_SCALARS)
  add_library(microkf_stm32l053_board_os OBJECT
    startup.cpp clock.cpp usart.cpp i2c.cpp lsm6ds3.cpp timer.cpp errno.cpp)
  add_library(microkf_stm32l053_app_os OBJECT main.cpp format.cpp)
  foreach(_lib microkf_stm32l053_board_os microkf_stm32l053_app_os)
    # No memcpy/memset for the start-up copy loops: their library versions are 300 bytes.
    target_compile_options(${_lib} PRIVATE -Os -fno-tree-loop-distribute-patterns -fstack-usage)
    target_include_directories(${_lib} PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
    microkf_target_warnings(${_lib})
  endforeach()
  set_source_files_properties(variant_fast_tilt.cpp PROPERTIES COMPILE_OPTIONS
    "-Os;-fno-tree-loop-distribute-patterns")
  foreach(_scalar IN LISTS MICROKF_FIRMWARE_FAST_SCALARS)
    set(_name fast_ekf_${_scalar})
    microkf_add_firmware(microkf_stm32l053_${_name}
      LINKER_SCRIPT "${_ld}"
      SOURCES variant_fast_tilt.cpp fast_tilt_step.cpp $<TARGET_OBJECTS:microkf_stm32l053_app_os>
              $<TARGET_OBJECTS:microkf_stm32l053_board_os>
      LIBRARIES microkf::microkf
      DEFINITIONS MICROKF_FW_SCALAR=${_scalar})
    target_include_directories(microkf_stm32l053_${_name} PRIVATE
      "${CMAKE_CURRENT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/examples")
    target_link_options(microkf_stm32l053_${_name} PRIVATE "-Wl,--undefined=microkf_fw_state_words")
    set_property(GLOBAL APPEND_STRING PROPERTY MICROKF_FIRMWARE_MANIFEST
      "  \"${_name}\": {\"sources\": [\"${CMAKE_CURRENT_SOURCE_DIR}/variant_fast_tilt.cpp\", \"${CMAKE_CURRENT_SOURCE_DIR}/fast_tilt_step.cpp\", \"${CMAKE_CURRENT_SOURCE_DIR}/format.cpp\"], \"definitions\": [\"MICROKF_FW_SCALAR=${_scalar}\", \"\"], \"includes\": [\"${CMAKE_CURRENT_SOURCE_DIR}\", \"${PROJECT_SOURCE_DIR}/examples\", \"${PROJECT_SOURCE_DIR}/include\"], \"system_includes\": [\"$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,\", \">\"]},\n")
  endforeach()
endif()

get_property(_manifest GLOBAL PROPERTY MICROKF_FIRMWARE_MANIFEST)
file(GENERATE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/microkf_firmware_variants.json"
  CONTENT "{\n${_manifest}  \"\": {}\n}\n")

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
