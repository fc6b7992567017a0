# A separate project that vendors microkf as a subdirectory. microkf is not top-level here, so
# it must define only its library target (no tests, examples or benchmarks).
cmake_minimum_required(VERSION 3.16)
project(microkf_add_subdirectory_consumer LANGUAGES CXX)

if(NOT MICROKF_SOURCE_DIR)
  message(FATAL_ERROR "pass -DMICROKF_SOURCE_DIR=<path to microkf>")
endif()
add_subdirectory("${MICROKF_SOURCE_DIR}" microkf)

# Only the library target: no test, example or benchmark target anywhere in microkf's tree.
function(collect_targets dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    collect_targets("${sub}" sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()
collect_targets("${MICROKF_SOURCE_DIR}" microkf_targets)
if(NOT microkf_targets STREQUAL "microkf")
  message(FATAL_ERROR "microkf is not the top-level project, yet it defined: ${microkf_targets}")
endif()
if(NOT TARGET microkf::microkf)
  message(FATAL_ERROR "microkf::microkf is missing")
endif()

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE microkf::microkf)
