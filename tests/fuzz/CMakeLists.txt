# libFuzzer harnesses, one per filter (Clang only: -fsanitize=fuzzer is Clang's). Built with
# -DMICROKF_BUILD_FUZZERS=ON; run them with tests/fuzz/run_fuzzers.sh <build-dir> <seconds>.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "MICROKF_BUILD_FUZZERS needs Clang (libFuzzer); no fuzzers are built")
  return()
endif()

set(MICROKF_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
  -fno-omit-frame-pointer -g -O1)
foreach(harness fuzz_kf fuzz_ekf fuzz_ukf fuzz_hybrid fuzz_steady_state)
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE microkf::microkf)
  target_compile_options(${harness} PRIVATE ${MICROKF_FUZZ_FLAGS})
  target_link_options(${harness} PRIVATE ${MICROKF_FUZZ_FLAGS})
  microkf_target_warnings(${harness})
endforeach()
