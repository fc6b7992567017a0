cmake_minimum_required(VERSION 3.16)

project(microkf
  VERSION 0.1.0
  DESCRIPTION "Header-only Kalman, extended and unscented Kalman filters for microcontrollers"
  HOMEPAGE_URL "https://github.com/microkf/microkf"
  LANGUAGES CXX)

# Tests, examples and benchmarks are for people working on microkf itself. A project that
# pulls microkf in with add_subdirectory() or FetchContent gets only the library target.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MICROKF_IS_TOP_LEVEL ON)
else()
  set(MICROKF_IS_TOP_LEVEL OFF)
endif()

option(MICROKF_BUILD_TESTS "Build the Catch2 test suite" ${MICROKF_IS_TOP_LEVEL})
option(MICROKF_BUILD_EXAMPLES "Build the examples (host demos and, when cross-compiling, firmware)" ${MICROKF_IS_TOP_LEVEL})
option(MICROKF_BUILD_BENCHMARKS "Build the benchmarks" ${MICROKF_IS_TOP_LEVEL})
option(MICROKF_WARNINGS_AS_ERRORS "Build project code with -Werror" OFF)
option(MICROKF_INSTALL "Generate the install target" ${MICROKF_IS_TOP_LEVEL})

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")

# Eigen is the library's only dependency. Debian's libeigen3-dev installs Eigen3Config.cmake.
# On a bare-metal cross build the host's package registry is still the place to find it.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(microkf INTERFACE)
add_library(microkf::microkf ALIAS microkf)
target_compile_features(microkf INTERFACE cxx_std_17)
target_include_directories(microkf INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(microkf INTERFACE Eigen3::Eigen)

if(MICROKF_INSTALL)
  include(microkfInstall)
endif()

if(MICROKF_BUILD_TESTS OR MICROKF_BUILD_EXAMPLES OR MICROKF_BUILD_BENCHMARKS)
  include(microkfWarnings)
endif()

# A cross build (cmake/arm-none-eabi.cmake) makes firmware only: nothing in tests/ or the host
# benchmarks can run on the target.
if(CMAKE_CROSSCOMPILING)
  if(MICROKF_BUILD_EXAMPLES)
    add_subdirectory(examples)
  endif()
  return()
endif()

if(MICROKF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MICROKF_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MICROKF_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
