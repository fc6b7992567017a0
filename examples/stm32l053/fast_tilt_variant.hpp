// The scalar of a fast_ekf_<scalar> firmware variant (MICROKF_FW_SCALAR = float | q16_16) and
// its filter, shared by the variant's two translation units: variant_fast_tilt.cpp (the seam,
// input conversion and output; built for size) and fast_tilt_step.cpp (the filter step; built
// for speed), see CMakeLists.txt.
#pragma once

#include "tilt/tilt_fast_filter.hpp"

#ifndef MICROKF_FW_SCALAR
#error "define MICROKF_FW_SCALAR (float or q16_16)"
#endif

namespace microkf_fw_fast {

using scalar_float = float;
using scalar_double = double;
using scalar_q16_16 = microkf::q16_16;
#define MICROKF_FW_FAST_CAT2(a, b) a##b
#define MICROKF_FW_FAST_CAT(a, b) MICROKF_FW_FAST_CAT2(a, b)
using Scalar = MICROKF_FW_FAST_CAT(scalar_, MICROKF_FW_SCALAR);
using Filter = tilt::FastTiltFilter<Scalar>;

}  // namespace microkf_fw_fast

// Instantiated in fast_tilt_step.cpp only.
extern template microkf::Status tilt::FastTiltFilter<microkf_fw_fast::Scalar>::step(
    const tilt::FastTiltInput<microkf_fw_fast::Scalar>&);
