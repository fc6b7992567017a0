# Long run of the fixed-point tilt filters (docs/reliability.md): `long_run [steps] [kinds]`.
add_executable(long_run long_run.cpp)
target_include_directories(long_run PRIVATE "${PROJECT_SOURCE_DIR}/examples/tilt")
target_link_libraries(long_run PRIVATE microkf::microkf)
microkf_target_warnings(long_run)
