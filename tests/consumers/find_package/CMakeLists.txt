# A separate project that consumes an installed microkf through its exported package config.
cmake_minimum_required(VERSION 3.16)
project(microkf_find_package_consumer LANGUAGES CXX)

find_package(microkf 0.1 CONFIG REQUIRED)

add_executable(consumer ../consumer_main.cpp)
target_link_libraries(consumer PRIVATE microkf::microkf)
