# Host speed benchmarks: microkf against plain textbook Eigen filters written in the benchmark
# sources, in the same run. Meaningful only in a Release build (-O3 -DNDEBUG):
#   cmake -S . -B build-release -DCMAKE_BUILD_TYPE=Release && cmake --build build-release \
#     --target bench_kf && build-release/benchmarks/host_speed/bench_kf
add_executable(bench_kf bench_kf.cpp)
target_link_libraries(bench_kf PRIVATE microkf::microkf)
microkf_target_warnings(bench_kf)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench_ukf.cpp")
  add_executable(bench_ukf bench_ukf.cpp)
  target_link_libraries(bench_ukf PRIVATE microkf::microkf)
  microkf_target_warnings(bench_ukf)
endif()

# The scaled KF's step against the unscaled one (the cost of the library's units).
add_executable(bench_scaled bench_scaled.cpp)
target_link_libraries(bench_scaled PRIVATE microkf::microkf)
target_include_directories(bench_scaled PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")
microkf_target_warnings(bench_scaled)
