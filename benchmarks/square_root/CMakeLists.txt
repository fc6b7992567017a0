# Square-root against standard Kalman filter on fixed point (docs/square_root.md):
# `compare_fixed_point [steps]`.
add_executable(compare_fixed_point compare_fixed_point.cpp)
target_link_libraries(compare_fixed_point PRIVATE microkf::microkf)
microkf_target_warnings(compare_fixed_point)
