# microkf_target_warnings(<target>): the warning set every project target builds with.
# The library itself is header-only: its users' flags apply to it, so the test suite compiles the
# headers under this strict set (and CI adds -Werror) on GCC and Clang alike.
function(microkf_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
    if(MICROKF_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()
