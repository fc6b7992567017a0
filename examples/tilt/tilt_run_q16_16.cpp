// The tilt runs on q16_16 (one scalar per translation unit keeps each compile small).
#include "tilt_run.hpp"

namespace tilt {
RunOutput run_q16_16(FilterKind k, const std::vector<StepInput<double>>& in, const TiltParams& p,
                 const RateConfig& rate) {
  return run_filter_kind<microkf::q16_16>(k, in, p, rate);
}
} // namespace tilt
