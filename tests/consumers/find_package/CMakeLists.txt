# A separate project that consumes an installed microkf through its exported package config.
cmake_minimum_required(VERSION 3.16)
project(microkf_find_package_consumer LANGUAGES CXX)

find_package(microkf 0.1 CONFIG REQUIRED)
# The package must come from the fresh install prefix, not from the source or build tree.
if(DEFINED MICROKF_EXPECTED_PREFIX)
  get_filename_component(found_dir "${microkf_DIR}" REALPATH)
  get_filename_component(expected "${MICROKF_EXPECTED_PREFIX}" REALPATH)
  string(FIND "${found_dir}/" "${expected}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "microkf found in ${microkf_DIR}, not under ${MICROKF_EXPECTED_PREFIX}")
  endif()
endif()
# The version file rejects an incompatible request (SameMinorVersion: 0.1.x only).
find_package(microkf 0.2 CONFIG QUIET)
if(microkf_FOUND)
  message(FATAL_ERROR "find_package(microkf 0.2) accepted version ${microkf_VERSION}")
endif()
find_package(microkf 0.1 CONFIG REQUIRED)

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE microkf::microkf)
