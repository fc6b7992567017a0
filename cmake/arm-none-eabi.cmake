# CMake toolchain file: bare-metal Arm Cortex-M0+ (ARMv6-M) with Debian's arm-none-eabi GCC.
#
#   cmake -S . -B build/cortex-m0plus -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake \
#         -DCMAKE_BUILD_TYPE=Release            (or: cmake --preset cortex-m0plus)
#
# Needs only gcc-arm-none-eabi, binutils-arm-none-eabi, libnewlib-arm-none-eabi and
# libstdc++-arm-none-eabi-dev (headers). The firmware uses no libstdc++ code, so the 1.5 GB
# libstdc++-arm-none-eabi-newlib is not needed: C++ executables are linked through the C driver,
# which does not add -lstdc++.
#
# Override the CPU with -DMICROKF_ARM_CPU=cortex-m0 (or any ARMv6-M/ARMv7-M core without FPU).

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(MICROKF_ARM_CPU "cortex-m0plus" CACHE STRING "-mcpu value for the firmware build")
set(MICROKF_ARM_PREFIX "arm-none-eabi-" CACHE STRING "Prefix of the cross binutils and compilers")

find_program(MICROKF_ARM_GCC ${MICROKF_ARM_PREFIX}gcc REQUIRED)
find_program(MICROKF_ARM_GXX ${MICROKF_ARM_PREFIX}g++ REQUIRED)
find_program(MICROKF_ARM_SIZE ${MICROKF_ARM_PREFIX}size)
find_program(MICROKF_ARM_NM ${MICROKF_ARM_PREFIX}nm)
find_program(MICROKF_ARM_OBJCOPY ${MICROKF_ARM_PREFIX}objcopy)

set(CMAKE_C_COMPILER "${MICROKF_ARM_GCC}")
set(CMAKE_CXX_COMPILER "${MICROKF_ARM_GXX}")
set(CMAKE_ASM_COMPILER "${MICROKF_ARM_GCC}")

# Compiler checks cannot link a program without a linker script and start-up code.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Code generation for the core: Thumb only, no FPU (soft float through libgcc), one function
# and one object per section so that --gc-sections drops what is not called.
set(_microkf_arch "-mcpu=${MICROKF_ARM_CPU} -mthumb -mfloat-abi=soft")
set(_microkf_common "${_microkf_arch} -ffunction-sections -fdata-sections")
# No exceptions, no RTTI, no guard variables for function-local statics (single core, no
# threads), no __cxa_atexit registration of destructors (firmware never exits).
set(_microkf_cxx "-fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")

set(CMAKE_C_FLAGS_INIT "${_microkf_common}")
set(CMAKE_CXX_FLAGS_INIT "${_microkf_common} ${_microkf_cxx}")
set(CMAKE_ASM_FLAGS_INIT "${_microkf_arch}")
# -O2 rather than -Os: at -Os GCC stops inlining Eigen's assignment kernels and the code ends
# up both larger and about 1.5x slower; -O3 (CMake's default for Release) unrolls and inlines
# far more than 64 KB of flash allows. NDEBUG also keeps Eigen's asserts (printf, abort) out.
# Set as cache entries: CMake appends its own defaults to the *_INIT variables.
foreach(_lang C CXX ASM)
  set(CMAKE_${_lang}_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Release flags (firmware)")
  set(CMAKE_${_lang}_FLAGS_MINSIZEREL "-Os -DNDEBUG" CACHE STRING "MinSizeRel flags (firmware)")
  set(CMAKE_${_lang}_FLAGS_RELWITHDEBINFO "-O2 -g -DNDEBUG" CACHE STRING
      "RelWithDebInfo flags (firmware)")
  set(CMAKE_${_lang}_FLAGS_DEBUG "-Og -g" CACHE STRING "Debug flags (firmware)")
endforeach()
# The firmware's own start-up code replaces crt0; newlib-nano and no-op system calls.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${_microkf_arch} -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")

# Link C++ through the C driver: g++ would add -lstdc++, which is absent without the big
# libstdc++-arm-none-eabi-newlib package, and the firmware must not use it anyway.
set(CMAKE_CXX_LINK_EXECUTABLE
    "\"${MICROKF_ARM_GCC}\" <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES>")

# g++ would also have added libm; the C driver needs it spelled out (newlib's sinf, atan2f...).
set(CMAKE_CXX_STANDARD_LIBRARIES_INIT "-lm")

set(CMAKE_EXECUTABLE_SUFFIX_CXX ".elf")
set(CMAKE_EXECUTABLE_SUFFIX_C ".elf")

# Programs run on the build host; libraries and headers come from the cross toolchain; CMake
# packages may come from the host too, because header-only ones (Eigen3 from libeigen3-dev in
# /usr/share/eigen3/cmake) are valid for any target.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# The Generic platform has no system prefixes; let find_package() look where Debian installs.
list(APPEND CMAKE_SYSTEM_PREFIX_PATH /usr /usr/local)
