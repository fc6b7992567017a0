# The tilt case study: model header (host and firmware), host demo, plot script, shipped data.
add_library(microkf_tilt INTERFACE)
target_include_directories(microkf_tilt INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(microkf_tilt INTERFACE microkf::microkf)

add_executable(tilt_demo
  tilt_demo.cpp tilt_run_double.cpp tilt_run_float.cpp tilt_run_q16_16.cpp tilt_run_q1_31.cpp)
target_link_libraries(tilt_demo PRIVATE microkf_tilt)
target_compile_definitions(tilt_demo PRIVATE
  TILT_DEFAULT_INPUT="${CMAKE_CURRENT_SOURCE_DIR}/data/02_undisturbed_slow_rotation_B.csv"
  TILT_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_tilt.py")
microkf_target_warnings(tilt_demo)
