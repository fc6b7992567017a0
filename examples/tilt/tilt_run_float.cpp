// The tilt runs on float (one scalar per translation unit keeps each compile small).

#include "tilt_run.hpp"

namespace tilt {
RunOutput run_float(FilterKind k, const std::vector<StepInput<double>>& in, const TiltParams& p,
                 const RateConfig& rate) {
  return run_filter_kind<float>(k, in, p, rate);
}
} // namespace tilt
