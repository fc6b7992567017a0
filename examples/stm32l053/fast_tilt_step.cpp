// The fast tilt EKF step of a fast_ekf_<scalar> variant, alone in this translation unit so
// that the build can compile it for speed (-O2) and the rest of the image for size (-Os): the
// step is the only code whose cycles the benchmark counts, and the rest (start-up, drivers,
// the once-per-sample input conversion, printing) is most of the flash.
#include "fast_tilt_variant.hpp"

template microkf::Status tilt::FastTiltFilter<microkf_fw_fast::Scalar>::step(
    const tilt::FastTiltInput<microkf_fw_fast::Scalar>&);
