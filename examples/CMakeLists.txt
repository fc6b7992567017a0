# Host examples build with the host compiler; firmware examples only with the arm-none-eabi
# toolchain (cmake/arm-none-eabi.cmake, preset cortex-m0plus).
if(CMAKE_CROSSCOMPILING)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/stm32l053/CMakeLists.txt")
    add_subdirectory(stm32l053)
  endif()
else()
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tilt/CMakeLists.txt")
    add_subdirectory(tilt)
  endif()
endif()
