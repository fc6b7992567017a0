// Error metrics of a tilt estimate against the motion-capture reference (host only).
//
// Definitions (docs/tilt.md repeats them):
//  - error e = wrap(theta_est - theta_ref) into (-180, 180] deg;
//  - RMSE and max |e| over the samples with movement == 1 && |oop_x| < oop_limit (and a
//    reference), optionally only up to t_end;
//  - bias convergence time: the earliest time t_c after which |b_est - b_ref| <= tolerance for
//    every sample of the start rest [0, rest_end); b_ref is the mean in-plane gyro rate over
//    the start rest (the sensor does not move, so that mean IS the bias the filter must find;
//    it includes any injected offset). "Never" is reported as NaN;
//  - still noise: standard deviation of theta_est over a rest window;
//  - repeatability: mean(e) over the end rest minus mean(e) over the start rest window: how
//    much the estimate's offset from the reference changed across the whole motion, with the
//    sensor still both times.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace tilt {

/// Wraps an angle difference in degrees into (-180, 180].
inline double wrap_deg(double d) {
  double w = std::fmod(d, 360.0);
  if (w > 180.0) w -= 360.0;
  if (w <= -180.0) w += 360.0;
  return w;
}

struct Window {
  double begin = 0, end = 0; ///< s, half-open [begin, end)
  bool contains(double t) const { return t >= begin && t < end; }
};

struct TrackSeries {
  std::vector<double> t;          ///< s
  std::vector<double> est_deg;    ///< estimated angle
  std::vector<double> ref_deg;    ///< reference (NaN: none)
  std::vector<double> bias_deg_s; ///< estimated bias
  std::vector<double> movement;   ///< 0/1 (NaN: none)
  std::vector<double> oop_deg;    ///< out-of-plane angle (NaN: none)
};

struct ErrorStats {
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double max_abs = std::numeric_limits<double>::quiet_NaN();
  std::size_t count = 0;
};

/// RMSE and max error over the evaluation mask, for t < t_end.
inline ErrorStats masked_error(const TrackSeries& s, double oop_limit_deg, double t_end) {
  ErrorStats st;
  double sum2 = 0, mx = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (!(s.t[i] < t_end)) continue;
    if (!(s.movement[i] == 1.0)) continue;
    if (!(std::fabs(s.oop_deg[i]) < oop_limit_deg)) continue; // NaN fails too
    if (std::isnan(s.ref_deg[i])) continue;
    const double e = wrap_deg(s.est_deg[i] - s.ref_deg[i]);
    sum2 += e * e;
    mx = std::fabs(e) > mx ? std::fabs(e) : mx;
    ++st.count;
  }
  if (st.count > 0) {
    st.rmse = std::sqrt(sum2 / static_cast<double>(st.count));
    st.max_abs = mx;
  }
  return st;
}

/// Earliest time after which the bias error stays within tolerance until rest_end.
inline double bias_convergence_time(const TrackSeries& s, double bias_ref_deg_s, double tolerance,
                                    double rest_end) {
  double t_conv = 0;
  bool any = false;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (!(s.t[i] < rest_end)) break;
    any = true;
    if (!(std::fabs(s.bias_deg_s[i] - bias_ref_deg_s) <= tolerance)) {
      // This sample is out: convergence can come at the next sample at the earliest.
      t_conv = (i + 1 < s.t.size()) ? s.t[i + 1] : std::numeric_limits<double>::quiet_NaN();
    }
  }
  if (!any || !(t_conv < rest_end)) return std::numeric_limits<double>::quiet_NaN();
  return t_conv;
}

/// Mean and standard deviation of the estimate (or of the error) over a window.
struct MeanStd {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std = std::numeric_limits<double>::quiet_NaN();
  std::size_t count = 0;
};

inline MeanStd window_stats(const std::vector<double>& t, const std::vector<double>& v, Window w) {
  MeanStd r;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!w.contains(t[i]) || std::isnan(v[i])) continue;
    sum += v[i];
    ++r.count;
  }
  if (r.count == 0) return r;
  r.mean = sum / static_cast<double>(r.count);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!w.contains(t[i]) || std::isnan(v[i])) continue;
    sum2 += (v[i] - r.mean) * (v[i] - r.mean);
  }
  r.std = std::sqrt(sum2 / static_cast<double>(r.count));
  return r;
}

inline std::vector<double> wrapped_errors(const TrackSeries& s) {
  std::vector<double> e(s.t.size());
  for (std::size_t i = 0; i < s.t.size(); ++i)
    e[i] = std::isnan(s.ref_deg[i]) ? std::numeric_limits<double>::quiet_NaN()
                                    : wrap_deg(s.est_deg[i] - s.ref_deg[i]);
  return e;
}

struct TiltMetrics {
  ErrorStats first, whole;     ///< up to t_first, and the whole recording
  double convergence_s = std::numeric_limits<double>::quiet_NaN();
  double still_noise_deg = std::numeric_limits<double>::quiet_NaN();
  double start_offset_deg = std::numeric_limits<double>::quiet_NaN(); ///< mean e, start rest
  double end_offset_deg = std::numeric_limits<double>::quiet_NaN();   ///< mean e, end rest
  double repeatability_deg = std::numeric_limits<double>::quiet_NaN();
};

struct MetricWindows {
  double oop_limit_deg = 10.0;
  double t_first = 100.0;      ///< "first 100 s"
  double rest_end = 40.0;      ///< start rest [0, rest_end) for the bias convergence
  Window still{10.0, 40.0};    ///< still-noise window; also the start-rest offset window
  Window end_rest{155.0, 1e9}; ///< end rest (until the end of the reference)
  double bias_tolerance_deg_s = 0.1;
};

inline TiltMetrics compute_metrics(const TrackSeries& s, double bias_ref_deg_s,
                                   const MetricWindows& w) {
  TiltMetrics m;
  m.first = masked_error(s, w.oop_limit_deg, w.t_first);
  m.whole = masked_error(s, w.oop_limit_deg, std::numeric_limits<double>::infinity());
  m.convergence_s = bias_convergence_time(s, bias_ref_deg_s, w.bias_tolerance_deg_s, w.rest_end);
  m.still_noise_deg = window_stats(s.t, s.est_deg, w.still).std;
  const std::vector<double> e = wrapped_errors(s);
  m.start_offset_deg = window_stats(s.t, e, w.still).mean;
  m.end_offset_deg = window_stats(s.t, e, w.end_rest).mean;
  m.repeatability_deg = m.end_offset_deg - m.start_offset_deg;
  return m;
}

} // namespace tilt
