# Finds Catch2 and provides microkf::catch2_main, a library holding Catch2's main() compiled once.
# Catch2 3 is used when it is installed; Debian 12 ships 2.13, which must always work.
# The tests include <microkf_test/catch.hpp>, which picks the right header for either version.
find_package(Catch2 3 QUIET CONFIG)
if(Catch2_FOUND)
  set(MICROKF_CATCH2_MAJOR 3)
  add_library(microkf_catch2_main INTERFACE)
  target_link_libraries(microkf_catch2_main INTERFACE Catch2::Catch2WithMain)
else()
  find_package(Catch2 2.13 REQUIRED CONFIG)
  set(MICROKF_CATCH2_MAJOR 2)
  # Catch2 v2 is header-only: compiling its main once saves ~15 s per test executable.
  add_library(microkf_catch2_main STATIC "${CMAKE_CURRENT_LIST_DIR}/catch2_main.cpp")
  target_link_libraries(microkf_catch2_main PUBLIC Catch2::Catch2)
endif()
target_compile_definitions(microkf_catch2_main INTERFACE MICROKF_CATCH2_MAJOR=${MICROKF_CATCH2_MAJOR})
add_library(microkf::catch2_main ALIAS microkf_catch2_main)
message(STATUS "microkf: using Catch2 ${Catch2_VERSION}")

# Both versions' package configs put Catch.cmake (catch_discover_tests) on CMAKE_MODULE_PATH.
include(Catch)
