// microkf version, kept equal to project(VERSION) in the top-level CMakeLists.txt.
#pragma once

#define MICROKF_VERSION_MAJOR 0
#define MICROKF_VERSION_MINOR 1
#define MICROKF_VERSION_PATCH 0

namespace microkf {
inline constexpr int version_major = MICROKF_VERSION_MAJOR;
inline constexpr int version_minor = MICROKF_VERSION_MINOR;
inline constexpr int version_patch = MICROKF_VERSION_PATCH;
} // namespace microkf
