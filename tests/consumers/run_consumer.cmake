# Runs one consumption scenario end to end; called by ctest as `cmake -P run_consumer.cmake`.
#   MODE=find_package      install microkf into a fresh prefix, then build a consumer project
#                          with find_package(microkf CONFIG) and check the pkg-config file
#   MODE=add_subdirectory  build a consumer project that add_subdirectory()s the source tree
#   MODE=plain_include     compile a firmware-style source with only -I include (and Eigen),
#                          -fno-exceptions -fno-rtti, as a Makefile-based firmware would
# Inputs: MODE, SOURCE_DIR, BUILD_DIR (microkf's build tree), WORK_DIR, CXX, EIGEN_INCLUDE_DIR,
# VERSION (the project's).
cmake_minimum_required(VERSION 3.16)

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "command failed (${rc}): ${cmd}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(consumers "${SOURCE_DIR}/tests/consumers")

if(MODE STREQUAL "find_package")
  set(prefix "${WORK_DIR}/prefix")
  run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
  foreach(f include/microkf/microkf.hpp share/cmake/microkf/microkfConfig.cmake
            share/cmake/microkf/microkfConfigVersion.cmake share/pkgconfig/microkf.pc)
    if(NOT EXISTS "${prefix}/${f}")
      message(FATAL_ERROR "install did not produce ${f}")
    endif()
  endforeach()
  run(${CMAKE_COMMAND} -S "${consumers}/find_package" -B "${WORK_DIR}/build"
      -DCMAKE_PREFIX_PATH=${prefix} -DMICROKF_EXPECTED_PREFIX=${prefix} -DCMAKE_CXX_COMPILER=${CXX})
  run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
  run("${WORK_DIR}/build/consumer")
  # pkg-config users get the include path and the C++17 flag.
  # pkg-config is one of the host dependencies (.ci/install-deps): its absence is a failure.
  find_program(PKG_CONFIG pkg-config)
  if(NOT PKG_CONFIG)
    message(FATAL_ERROR "pkg-config not found (bash .ci/install-deps host installs it)")
  endif()
  set(ENV{PKG_CONFIG_PATH} "${prefix}/share/pkgconfig")
  run(${PKG_CONFIG} --modversion microkf)
  string(STRIP "${last_output}" pc_version)
  if(NOT pc_version STREQUAL "${VERSION}")
    message(FATAL_ERROR "microkf.pc says version '${pc_version}', the project is ${VERSION}")
  endif()
  run(${PKG_CONFIG} --cflags microkf)
  string(STRIP "${last_output}" pc_cflags)
  separate_arguments(pc_cflags UNIX_COMMAND "${pc_cflags}")
  run(${CXX} ${pc_cflags} "${consumers}/consumer_main.cpp" -o "${WORK_DIR}/pkg_config_consumer")
  run("${WORK_DIR}/pkg_config_consumer")
elseif(MODE STREQUAL "add_subdirectory")
  run(${CMAKE_COMMAND} -S "${consumers}/add_subdirectory" -B "${WORK_DIR}/build"
      -DMICROKF_SOURCE_DIR=${SOURCE_DIR} -DCMAKE_CXX_COMPILER=${CXX})
  run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
  run("${WORK_DIR}/build/consumer")
elseif(MODE STREQUAL "plain_include")
  set(firmware_flags -std=c++17 -O2 -Wall -Wextra -Wpedantic -Wshadow -Werror -fno-exceptions
      -fno-rtti -DNDEBUG -DEIGEN_NO_MALLOC -DEIGEN_DONT_VECTORIZE
      -I "${SOURCE_DIR}/include" -isystem "${EIGEN_INCLUDE_DIR}")
  set(firmware_source "${consumers}/plain_include/firmware_main.cpp")
  run(${CXX} ${firmware_flags} "${firmware_source}" -o "${WORK_DIR}/firmware_main")
  run("${WORK_DIR}/firmware_main")
  # The same source for the Cortex-M0+ (the README's recommended flags): compile only, since
  # linking needs a board's start-up code; the object must not refer to the heap or to the
  # exception runtime. The cross compiler is optional for the host suite.
  find_program(ARM_GXX arm-none-eabi-g++)
  find_program(ARM_NM arm-none-eabi-nm)
  if(ARM_GXX AND ARM_NM)
    run(${ARM_GXX} -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft ${firmware_flags}
        -c "${firmware_source}" -o "${WORK_DIR}/firmware_main_m0plus.o")
    # The firmware build's own symbol check (the same forbidden list), run on the object.
    run(${CMAKE_COMMAND} -DMICROKF_NM=${ARM_NM} -DMICROKF_ELF=${WORK_DIR}/firmware_main_m0plus.o
        -P "${SOURCE_DIR}/cmake/microkfFirmware.cmake")
    message(STATUS "Cortex-M0+ object: no heap or exception references")
    # A scaled filter's step with word inputs, and a user model evaluated in IntegerFloat,
    # refer to no floating-point routine.
    foreach(unit scaled_step_m0plus integer_float_m0plus)
      run(${ARM_GXX} -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft ${firmware_flags}
          -c "${consumers}/plain_include/${unit}.cpp" -o "${WORK_DIR}/${unit}.o")
      execute_process(COMMAND ${ARM_NM} -u "${WORK_DIR}/${unit}.o"
                      OUTPUT_VARIABLE undefined RESULT_VARIABLE nm_rc)
      if(NOT nm_rc EQUAL 0)
        message(FATAL_ERROR "${ARM_NM} failed on ${unit}.o")
      endif()
      string(REGEX MATCHALL
             "U (__aeabi_(d|f|[ul]?[il]2[df])[a-z0-9]*|(sqrt|ldexp|frexp|floor|ceil|fabs|sin|cos|atan2|log|exp)f?)[\r\n]"
             float_refs "${undefined}")
      if(float_refs)
        message(FATAL_ERROR "${unit}.cpp refers to floating point: ${float_refs}")
      endif()
      message(STATUS "Cortex-M0+ ${unit}: no floating-point references")
    endforeach()
  else()
    message(STATUS "arm-none-eabi-g++ not found: Cortex-M0+ compile skipped")
  endif()
else()
  message(FATAL_ERROR "unknown MODE '${MODE}'")
endif()
message(STATUS "consumer scenario ${MODE}: ok")
