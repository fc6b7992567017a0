# The three ways a user consumes microkf, each exercised end to end by ctest.
get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET _eigen_includes 0 MICROKF_EIGEN_INCLUDE_DIR)

foreach(mode find_package add_subdirectory plain_include)
  add_test(NAME consumer.${mode}
    COMMAND ${CMAKE_COMMAND}
      -DMODE=${mode}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${mode}
      -DCXX=${CMAKE_CXX_COMPILER}
      -DEIGEN_INCLUDE_DIR=${MICROKF_EIGEN_INCLUDE_DIR}
      -DVERSION=${PROJECT_VERSION}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
endforeach()
