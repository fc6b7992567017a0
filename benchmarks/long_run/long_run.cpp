// Long run of the fixed-point tilt filters: 10^7 steps (9.7 hours at 285.7 Hz) of every filter
// kind on q16_16 and q1_31 (and the double KF as the reference) on the synthetic IMU of
// long_run_sim.hpp. Prints one line of statistics per filter and exits non-zero if any
// fixed-point run saturated (a step status or the sticky overflow flag), failed a step or
// diverged (|angle error| > 5 deg after the warm-up).
//
//   long_run [steps] [kind...]      kinds: kf ekf ukf hybrid (default: all)
#include "long_run_sim.hpp"

#include <microkf/scalar/fixed.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool selected(int argc, char** argv, const char* kind) {
  if (argc <= 2) return true;
  for (int i = 2; i < argc; ++i)
    if (std::strcmp(argv[i], kind) == 0) return true;
  return false;
}

bool report(const char* kind, const char* scalar, const long_run::Stats& s, bool gated) {
  const bool pass = s.saturated == 0 && s.other_failures == 0 && !s.overflow_flag && !s.diverged;
  std::printf(
      "%-6s %-7s steps %ld  ok %ld  saturated %ld  failed %ld  flag %s  | angle RMS %.4f deg  "
      "max %.3f deg  block RMS first %.4f last %.4f worst %.4f  | bias RMS %.5f deg/s "
      "(final %+.5f)  sigma %.4f deg  | wall %.1f s, cpu %.1f s (%.0f ns/step)%s\n",
      kind, scalar, s.steps, s.ok, s.saturated, s.other_failures, s.overflow_flag ? "RAISED" : "clear",
      s.rms_angle_deg, s.max_angle_deg, s.first_block_rms_deg, s.last_block_rms_deg,
      s.worst_block_rms_deg, s.rms_bias_deg_s, s.final_bias_error_deg_s, s.final_angle_sigma_deg,
      s.seconds, s.cpu_seconds, 1e9 * s.cpu_seconds / static_cast<double>(s.steps),
      gated ? (pass ? "  PASS" : "  FAIL") : "  (reference)");
  std::fflush(stdout);
  return !gated || pass;
}

template <tilt::FilterKind K>
bool both(const long_run::Config& cfg, const char* name) {
  bool ok = report(name, "q16_16", long_run::run<K, microkf::q16_16>(cfg), true);
  ok = report(name, "q1_31", long_run::run<K, microkf::q1_31>(cfg), true) && ok;
  return ok;
}

} // namespace

int main(int argc, char** argv) {
  long_run::Config cfg;
  if (argc > 1) cfg.steps = std::atol(argv[1]);
  if (cfg.steps <= 0) {
    std::fprintf(stderr, "usage: %s [steps] [kf|ekf|ukf|hybrid ...]\n", argv[0]);
    return 2;
  }
  std::printf("long run: %ld steps of %.6f s (%.2f h), seed %#llx\n", cfg.steps, cfg.dt,
              static_cast<double>(cfg.steps) * cfg.dt / 3600.0,
              static_cast<unsigned long long>(cfg.seed));
  bool ok = true;
  if (selected(argc, argv, "kf")) {
    report("kf", "double", long_run::run<tilt::FilterKind::kf, double>(cfg), false);
    ok = both<tilt::FilterKind::kf>(cfg, "kf") && ok;
  }
#ifdef TILT_HAVE_EKF
  if (selected(argc, argv, "ekf")) ok = both<tilt::FilterKind::ekf>(cfg, "ekf") && ok;
#endif
  if (selected(argc, argv, "ukf")) ok = both<tilt::FilterKind::ukf>(cfg, "ukf") && ok;
  if (selected(argc, argv, "hybrid")) ok = both<tilt::FilterKind::hybrid>(cfg, "hybrid") && ok;
  std::printf("long run: %s\n", ok ? "all fixed-point filters passed" : "FAILED");
  return ok ? 0 : 1;
}
