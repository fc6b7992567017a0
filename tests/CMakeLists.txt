include(microkfCatch2)

# Test-only helpers (Catch2 include shim, JSON reader for the reference vectors, ...).
add_library(microkf_test_support INTERFACE)
target_include_directories(microkf_test_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/support")
target_compile_definitions(microkf_test_support INTERFACE
  MICROKF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(microkf_test_support INTERFACE microkf::microkf microkf::catch2_main)

# microkf_add_test(<name> <source>...): one Catch2 executable; each TEST_CASE becomes a ctest test.
# Keep one executable per header under test: Eigen templates compile slowly, and small
# translation units let the two cores of a CI machine build in parallel.
function(microkf_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE microkf_test_support)
  microkf_target_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}.")
endfunction()

microkf_add_test(test_umbrella_header test_umbrella_header.cpp)

# Consumption paths a user relies on (find_package after install, add_subdirectory, plain -I).
add_subdirectory(consumers)

# Filters (KF, EKF, steady state) against the FilterPy reference vectors and each other.
microkf_add_test(test_kalman_filter_oracle test_kalman_filter_oracle.cpp)

# Unscented filter against FilterPy (double), on every scalar, and the hybrid filter.
# -ffp-contract=off: FilterPy's numbers are separate IEEE multiplies and adds; an FMA target
# would otherwise fuse them and move the last bits of the bit-exact comparison.
microkf_add_test(test_unscented_kalman_filter test_unscented_kalman_filter.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(test_unscented_kalman_filter PRIVATE -ffp-contract=off)
endif()
microkf_add_test(test_unscented_kalman_filter_scalars test_unscented_kalman_filter_scalars.cpp)
microkf_add_test(test_unscented_kalman_filter_equivalence test_unscented_kalman_filter_equivalence.cpp)
microkf_add_test(test_hybrid_filter test_hybrid_filter.cpp)

microkf_add_test(test_extended_kalman_filter_oracle test_extended_kalman_filter_oracle.cpp)

# Scalars: fixed-point arithmetic and trig against exact references, the counting wrapper,
# and Eigen matrices of every scalar.
microkf_add_test(test_fixed test_fixed.cpp)
microkf_add_test(test_fixed_trig test_fixed_trig.cpp)
microkf_add_test(test_integer_float test_integer_float.cpp)
microkf_add_test(test_counted test_counted.cpp)
microkf_add_test(test_scalar_eigen test_scalar_eigen.cpp)
microkf_add_test(test_scalar_eigen_solve test_scalar_eigen_solve.cpp)

# Operation counts of every filter step on Counted<double> equal microkf/complexity.hpp. The
# sweep over (n, m, p) is split into slices, one translation unit each, so the Eigen
# instantiations build in parallel. Counting needs no optimisation, and -O0 builds these
# instantiation-heavy units about three times faster; the operations executed, and so the
# counts, do not depend on it.
# The sweep is the slowest part of the build (Eigen instantiations for every point); it is on
# by default, and a second compiler's CI build may skip it (the clang preset does: the same
# counts are compiler-independent and the GCC build runs them).
option(MICROKF_BUILD_COMPLEXITY_SWEEP "Build the operation-count sweep tests" ON)
if(MICROKF_BUILD_COMPLEXITY_SWEEP)
  microkf_add_test(test_complexity_kf test_complexity_kf_1.cpp test_complexity_kf_2.cpp
    test_complexity_kf_3.cpp)
  microkf_add_test(test_complexity_ukf test_complexity_ukf_1.cpp test_complexity_ukf_2.cpp)
  microkf_add_test(test_complexity_steady_state test_complexity_steady_state_1.cpp
    test_complexity_steady_state_2.cpp)
  foreach(t test_complexity_kf test_complexity_ukf test_complexity_steady_state)
    target_compile_options(${t} PRIVATE -O0)
  endforeach()
endif()
# The KF's IEEE-type kernels counted by switching them on for Counted<double> (own executable:
# the switch must hold in every translation unit that instantiates the filter). Off by default:
# it adds the full-product instantiations of every sweep point to the build (minutes of CPU).
option(MICROKF_COMPLEXITY_IEEE_TEST "Build the IEEE-kernel operation-count test" OFF)
if(MICROKF_COMPLEXITY_IEEE_TEST)
  microkf_add_test(test_complexity_ieee test_complexity_ieee.cpp)
  target_compile_options(test_complexity_ieee PRIVATE -O0)
endif()

# Reliability (docs/reliability.md): the bad-input matrix on every filter and scalar.
microkf_add_test(test_bad_input_kf test_bad_input_kf.cpp)
microkf_add_test(test_bad_input_ekf test_bad_input_ekf.cpp)
microkf_add_test(test_bad_input_ukf test_bad_input_ukf.cpp)
# Monte-Carlo NEES/NIS consistency (500 runs of 200 steps per filter and scalar).
microkf_add_test(test_consistency_linear test_consistency_linear.cpp)
microkf_add_test(test_consistency_tilt test_consistency_tilt.cpp)
target_include_directories(test_consistency_tilt PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")

microkf_add_test(test_kalman_filter_scalars test_kalman_filter_scalars.cpp)
# The scaled KF: physical models on fixed point, units chosen and moved by the filter.
microkf_add_test(test_scaled_kalman_filter test_scaled_kalman_filter.cpp)
microkf_add_test(test_scaled_extended_kalman_filter test_scaled_extended_kalman_filter.cpp)
microkf_add_test(test_representability test_representability.cpp)
microkf_add_test(test_extended_kalman_filter_scalars test_extended_kalman_filter_scalars.cpp)

# The tilt case study (examples/tilt): model, host pipeline, runners on the shipped recording.
foreach(t test_tilt_model test_tilt_pipeline test_tilt_filters)
  microkf_add_test(${t} ${t}.cpp)
  target_include_directories(${t} PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")
  target_compile_definitions(${t} PRIVATE TILT_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/tilt/data")
endforeach()
# The tilt KF and EKF on the library's scaling (examples/tilt/tilt_scaled_*.hpp), whole recordings.
foreach(t test_tilt_scaled_kf test_tilt_scaled_ekf)
  microkf_add_test(${t} ${t}.cpp)
  target_include_directories(${t} PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")
  target_compile_definitions(${t} PRIVATE TILT_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/tilt/data")
endforeach()
# The structure-aware tilt EKF (examples/tilt/tilt_fast_filter.hpp) against the library EKF.
microkf_add_test(test_tilt_fast_filter test_tilt_fast_filter.cpp)
target_include_directories(test_tilt_fast_filter PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")
target_compile_definitions(test_tilt_fast_filter PRIVATE
  TILT_DATA_DIR="${PROJECT_SOURCE_DIR}/examples/tilt/data")
target_sources(test_tilt_filters PRIVATE
  "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_run_double.cpp"
  "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_run_float.cpp"
  "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_run_q16_16.cpp"
  "${PROJECT_SOURCE_DIR}/examples/tilt/tilt_run_q1_31.cpp")
# The long run of the fixed-point tilt filters, 10^5 steps (the 10^7-step run is the
# long_run benchmark program).
microkf_add_test(test_long_run test_long_run.cpp)
target_include_directories(test_long_run PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks/long_run"
  "${PROJECT_SOURCE_DIR}/examples/tilt")

microkf_add_test(test_kalman_filter_status test_kalman_filter_status.cpp)

microkf_add_test(test_kalman_filter_equivalence test_kalman_filter_equivalence.cpp)
microkf_add_test(test_steady_state_kalman_filter test_steady_state_kalman_filter.cpp)
# Zero heap during filter steps (counting global operator new).
microkf_add_test(test_long_run_no_heap test_long_run_no_heap.cpp)
target_include_directories(test_long_run_no_heap PRIVATE "${PROJECT_SOURCE_DIR}/benchmarks/long_run"
  "${PROJECT_SOURCE_DIR}/examples/tilt")

# libFuzzer harnesses (Clang only; tests/fuzz/run_fuzzers.sh builds and runs them).
option(MICROKF_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (Clang)" OFF)
if(MICROKF_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
microkf_add_test(test_bad_input_steady_state test_bad_input_steady_state.cpp)

microkf_add_test(test_no_heap test_no_heap.cpp)
# The filter headers build and run without exceptions and RTTI, as in firmware.
add_executable(test_no_exceptions test_no_exceptions.cpp)
target_link_libraries(test_no_exceptions PRIVATE microkf::microkf)
target_compile_options(test_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
microkf_target_warnings(test_no_exceptions)
add_test(NAME test_no_exceptions COMMAND test_no_exceptions)
# The square-root (Cholesky-factor) filter: references, failure paths, operation counts.
microkf_add_test(test_square_root_kalman_filter test_square_root_kalman_filter.cpp)
