// The tilt runs on q1_31 (one scalar per translation unit keeps each compile small).
#include "tilt_run.hpp"

namespace tilt {
RunOutput run_q1_31(FilterKind k, const std::vector<StepInput<double>>& in, const TiltParams& p,
                 const RateConfig& rate) {
  return run_filter_kind<microkf::q1_31>(k, in, p, rate);
}
} // namespace tilt
