// The tilt runs on double (one scalar per translation unit keeps each compile small).

#include "tilt_run.hpp"

namespace tilt {
RunOutput run_double(FilterKind k, const std::vector<StepInput<double>>& in, const TiltParams& p,
                 const RateConfig& rate) {
  return run_filter_kind<double>(k, in, p, rate);
}
} // namespace tilt
