# Host benchmarks. The emulated Cortex-M0+ benchmark (cortex_m0/) runs on the firmware built by
# the cross preset and is driven from .ci/ and the main job, not from this host build.
foreach(dir complexity host_speed)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()

# Long run of the fixed-point tilt filters (docs/reliability.md).
add_subdirectory(long_run)
# Square-root covariance against the standard forms on fixed point (docs/square_root.md).
add_subdirectory(square_root)
