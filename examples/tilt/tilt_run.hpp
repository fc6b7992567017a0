// Host driver: runs one (filter kind, scalar) over a sequence of step inputs (host only).
#pragma once

#include "tilt_decimation.hpp"
#include "tilt_input.hpp"
#include "tilt_params.hpp"
#include "tilt_runner.hpp"

#include <microkf/status.hpp>

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

namespace tilt {

struct RunOutput {
  std::vector<std::size_t> index;  ///< input sample at the end of each step
  std::vector<double> theta_deg;   ///< after each step
  std::vector<double> bias_deg_s;
  std::vector<double> theta_sigma_deg;
  std::size_t steps = 0;
  std::size_t saturated = 0;       ///< steps that returned Status::saturated
  std::size_t failed = 0;          ///< steps with any other non-ok status
  std::string first_failure;       ///< status of the first failing step
  double ns_per_step = 0;          ///< host wall time
};

/// How the runs see the recording: every sample, or windows of `factor` samples.
struct RateConfig {
  std::size_t factor = 1;
  double dt_nominal = 0;  ///< s
  AccelDecimation accel = AccelDecimation::aligned_mean;
};

template <FilterKind K, class T>
RunOutput run_filter(const std::vector<StepInput<double>>& samples, const TiltParams& params,
                     const RateConfig& rate) {
  constexpr double deg = 180.0 / kPi;
  TiltRunner<K, T, double> runner(params, rate.dt_nominal);
  Decimator<double> decimator(rate.factor, rate.accel);
  RunOutput out;
  const std::size_t steps = samples.size() / decimator.factor();
  out.index.reserve(steps);
  out.theta_deg.reserve(steps);
  out.bias_deg_s.reserve(steps);
  out.theta_sigma_deg.reserve(steps);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!decimator.push(samples[i], runner.bias())) continue;
    const microkf::Status s = runner.step(decimator.output());
    if (s == microkf::Status::saturated) ++out.saturated;
    else if (s != microkf::Status::ok) ++out.failed;
    if (s != microkf::Status::ok && out.first_failure.empty()) out.first_failure = microkf::to_string(s);
    out.index.push_back(i);
    out.theta_deg.push_back(runner.angle() * deg);
    out.bias_deg_s.push_back(runner.bias() * deg);
    out.theta_sigma_deg.push_back(runner.angle_sigma() * deg);
  }
  const auto stop = std::chrono::steady_clock::now();
  out.steps = out.index.size();
  out.ns_per_step = out.steps == 0 ? 0.0
      : std::chrono::duration<double, std::nano>(stop - start).count() / static_cast<double>(out.steps);
  return out;
}

/// Dispatch on the kind at run time (one scalar per translation unit: tilt_run_<scalar>.cpp).
template <class T>
RunOutput run_filter_kind(FilterKind k, const std::vector<StepInput<double>>& inputs,
                          const TiltParams& params, const RateConfig& rate) {
  switch (k) {
    case FilterKind::kf: return run_filter<FilterKind::kf, T>(inputs, params, rate);
#ifdef TILT_HAVE_EKF
    case FilterKind::ekf: return run_filter<FilterKind::ekf, T>(inputs, params, rate);
#else
    case FilterKind::ekf: break;
#endif
    case FilterKind::ukf: return run_filter<FilterKind::ukf, T>(inputs, params, rate);
    case FilterKind::hybrid: return run_filter<FilterKind::hybrid, T>(inputs, params, rate);
  }
  RunOutput none;
  none.first_failure = "not built";
  return none;
}

/// Scalars the demo offers; each has its own translation unit.
enum class ScalarKind { double_, float_, q16_16, q1_31 };
inline const char* to_string(ScalarKind s) {
  switch (s) {
    case ScalarKind::double_: return "double";
    case ScalarKind::float_: return "float";
    case ScalarKind::q16_16: return "q16_16";
    case ScalarKind::q1_31: return "q1_31";
  }
  return "?";
}

RunOutput run_double(FilterKind, const std::vector<StepInput<double>>&, const TiltParams&, const RateConfig&);
RunOutput run_float(FilterKind, const std::vector<StepInput<double>>&, const TiltParams&, const RateConfig&);
RunOutput run_q16_16(FilterKind, const std::vector<StepInput<double>>&, const TiltParams&, const RateConfig&);
RunOutput run_q1_31(FilterKind, const std::vector<StepInput<double>>&, const TiltParams&, const RateConfig&);

inline RunOutput run_scalar(ScalarKind s, FilterKind k, const std::vector<StepInput<double>>& in,
                            const TiltParams& p, const RateConfig& rate) {
  switch (s) {
    case ScalarKind::double_: return run_double(k, in, p, rate);
    case ScalarKind::float_: return run_float(k, in, p, rate);
    case ScalarKind::q16_16: return run_q16_16(k, in, p, rate);
    case ScalarKind::q1_31: return run_q1_31(k, in, p, rate);
  }
  return RunOutput{};
}

} // namespace tilt
