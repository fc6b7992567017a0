# Firmware helpers for the arm-none-eabi cross build (cmake/arm-none-eabi.cmake).
#
#   include(microkfFirmware)
#   microkf_add_firmware(<target> LINKER_SCRIPT <file.ld> SOURCES <src>... [LIBRARIES <lib>...]
#                        [DEFINITIONS <def>...] [NO_LINK_WRAP] [EXCLUDE_FROM_ALL])
#
# makes <target>.elf with a linker map (<target>.map) and per-function stack usage
# (-fstack-usage, .su files next to the objects), prints `arm-none-eabi-size` after every link,
# and fails the build when the image holds any heap or exception machinery:
#   1. at link time, every heap entry point is redirected with -Wl,--wrap=<sym> to a
#      __wrap_<sym> that does not exist, so a call to malloc/new is an "undefined reference to
#      `__wrap_malloc'" error naming the caller;
#   2. after the link, a symbol check (this file run in script mode on `nm` output) rejects
#      malloc/free/_sbrk, operator new/delete, __cxa_* and _Unwind_* definitions or references
#      that got in any other way (e.g. a library built without the wrap, or a user definition).
# NO_LINK_WRAP skips step 1; it exists only so the build can prove that step 2 alone catches a
# real newlib malloc.
#
# Script mode (used by the POST_BUILD step):
#   cmake -DMICROKF_NM=<nm> -DMICROKF_ELF=<file.elf> -P microkfFirmware.cmake

# Symbols no firmware image may contain (anchored regular expressions on nm's names).
set(MICROKF_FORBIDDEN_SYMBOLS
  "malloc" "free" "calloc" "realloc" "memalign" "aligned_alloc" "posix_memalign"
  "_malloc_r" "_free_r" "_calloc_r" "_realloc_r" "_memalign_r" "_malloc_trim_r"
  "_sbrk" "_sbrk_r" "__malloc_av_" "__malloc_sbrk_base"
  "_Znw.*" "_Zna.*" "_Zdl.*" "_Zda.*"
  "__cxa_.*" "_Unwind_.*" "__gxx_personality_.*" "__aeabi_unwind_cpp_pr[0-9]"
  "__wrap_.*")

# Entry points redirected at link time (exact names: --wrap takes no patterns).
set(MICROKF_WRAPPED_SYMBOLS
  malloc free calloc realloc memalign _malloc_r _free_r _calloc_r _realloc_r _memalign_r
  _sbrk _sbrk_r
  _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj _ZnwjRKSt9nothrow_t _ZnajRKSt9nothrow_t
  _ZdlPvRKSt9nothrow_t _ZdaPvRKSt9nothrow_t
  __cxa_allocate_exception __cxa_throw __cxa_begin_catch __cxa_end_catch __cxa_rethrow
  __cxa_atexit __cxa_guard_acquire __cxa_guard_release __cxa_pure_virtual
  __cxa_deleted_virtual _Unwind_Resume __gxx_personality_v0)

if(CMAKE_SCRIPT_MODE_FILE AND DEFINED MICROKF_ELF)
  execute_process(COMMAND "${MICROKF_NM}" "${MICROKF_ELF}"
                  OUTPUT_VARIABLE _nm_out RESULT_VARIABLE _nm_rc)
  if(NOT _nm_rc EQUAL 0)
    message(FATAL_ERROR "microkf: '${MICROKF_NM} ${MICROKF_ELF}' failed (${_nm_rc})")
  endif()
  string(REPLACE "\n" ";" _nm_lines "${_nm_out}")
  set(_bad "")
  foreach(_line IN LISTS _nm_lines)
    # nm lines: "<address> <type> <name>" or "         U <name>".
    if(_line MATCHES "^[0-9a-fA-F ]* ([A-Za-z]) ([^ ]+)$")
      set(_name "${CMAKE_MATCH_2}")
      foreach(_pattern IN LISTS MICROKF_FORBIDDEN_SYMBOLS)
        if(_name MATCHES "^${_pattern}$")
          list(APPEND _bad "${_name}")
        endif()
      endforeach()
    endif()
  endforeach()
  if(_bad)
    list(REMOVE_DUPLICATES _bad)
    string(REPLACE ";" ", " _bad_text "${_bad}")
    file(REMOVE "${MICROKF_ELF}")
    message(FATAL_ERROR
      "microkf: forbidden heap/exception symbols in ${MICROKF_ELF}: ${_bad_text}\n"
      "Firmware must not use the heap, exceptions or C++ runtime support; the ELF was deleted.")
  endif()
  message(STATUS "microkf: ${MICROKF_ELF}: no heap or exception symbols")
  return()
endif()

set(_MICROKF_FIRMWARE_SCRIPT "${CMAKE_CURRENT_LIST_FILE}")

function(microkf_add_firmware target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_LINK_WRAP;EXCLUDE_FROM_ALL"
                        "LINKER_SCRIPT" "SOURCES;LIBRARIES;DEFINITIONS")
  if(NOT arg_LINKER_SCRIPT)
    message(FATAL_ERROR "microkf_add_firmware(${target}): LINKER_SCRIPT is required")
  endif()
  get_filename_component(_ld "${arg_LINKER_SCRIPT}" ABSOLUTE)
  set(_exclude "")
  if(arg_EXCLUDE_FROM_ALL)
    set(_exclude EXCLUDE_FROM_ALL)
  endif()
  add_executable(${target} ${_exclude} ${arg_SOURCES})
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${_ld}")
  target_link_libraries(${target} PRIVATE ${arg_LIBRARIES})
  target_compile_definitions(${target} PRIVATE
    EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE ${arg_DEFINITIONS})
  target_compile_options(${target} PRIVATE -fstack-usage)
  target_link_options(${target} PRIVATE
    "-T${_ld}" "-Wl,-Map=$<TARGET_FILE_DIR:${target}>/${target}.map" "-Wl,--print-memory-usage")
  if(NOT arg_NO_LINK_WRAP)
    foreach(_sym IN LISTS MICROKF_WRAPPED_SYMBOLS)
      target_link_options(${target} PRIVATE "-Wl,--wrap=${_sym}")
    endforeach()
  endif()
  if(COMMAND microkf_target_warnings)
    microkf_target_warnings(${target})
  endif()

  set(_nm "${MICROKF_ARM_NM}")
  if(NOT _nm)
    set(_nm "${CMAKE_NM}")
  endif()
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND "${CMAKE_COMMAND}" "-DMICROKF_NM=${_nm}" "-DMICROKF_ELF=$<TARGET_FILE:${target}>"
            -P "${_MICROKF_FIRMWARE_SCRIPT}"
    VERBATIM)
  if(MICROKF_ARM_SIZE)
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND "${MICROKF_ARM_SIZE}" "$<TARGET_FILE:${target}>"
      VERBATIM)
  endif()
endfunction()
