# A separate project that vendors microkf as a subdirectory. microkf is not top-level here, so
# it must define only its library target (no tests, examples or benchmarks).
cmake_minimum_required(VERSION 3.16)
project(microkf_add_subdirectory_consumer LANGUAGES CXX)

if(NOT MICROKF_SOURCE_DIR)
  message(FATAL_ERROR "pass -DMICROKF_SOURCE_DIR=<path to microkf>")
endif()
add_subdirectory("${MICROKF_SOURCE_DIR}" microkf)

if(TARGET test_umbrella_header OR TARGET microkf_catch2_main)
  message(FATAL_ERROR "microkf built its tests although it is not the top-level project")
endif()

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE microkf::microkf)
