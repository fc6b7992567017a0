# The complexity benchmark (the main job): exact operation counts -> predicted time per MCU.
# Its plot script needs a Python with matplotlib; Debian's /usr/bin/python3 has it.
find_program(MICROKF_PLOT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT MICROKF_PLOT_PYTHON)
  find_program(MICROKF_PLOT_PYTHON NAMES python3)
endif()
if(NOT MICROKF_PLOT_PYTHON)
  set(MICROKF_PLOT_PYTHON python3)
endif()

add_executable(complexity_benchmark complexity_benchmark.cpp)
target_link_libraries(complexity_benchmark PRIVATE microkf::microkf)
target_compile_definitions(complexity_benchmark PRIVATE
  MICROKF_PYTHON="${MICROKF_PLOT_PYTHON}"
  MICROKF_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_complexity.py")
microkf_target_warnings(complexity_benchmark)
