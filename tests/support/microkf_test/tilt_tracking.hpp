// A tilt filter on the library's scaling against the same code on double, over the whole of a
// shipped recording: at 285.7 Hz and 26 Hz, with and without an injected gyro bias. Shared by
// the scaled KF and EKF tilt tests. Filter<T> has the interface of tilt::ScaledTiltKf.
#pragma once

#include "tilt_csv.hpp"
#include "tilt_decimation.hpp"
#include "tilt_input.hpp"
#include "tilt_metrics.hpp"
#include "tilt_noise.hpp"

#include <microkf/scalar/fixed.hpp>
#include <microkf/status.hpp>

#include <microkf_test/catch.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

namespace microkf_test {

inline tilt::Recording load_tilt_recording(const std::string& file) {
  tilt::Recording rec;
  std::string error;
  const bool loaded = tilt::read_recording(std::string(TILT_DATA_DIR) + "/" + file, rec, error);
  INFO(error);
  REQUIRE(loaded);
  return rec;
}

struct TiltTrace {
  std::vector<double> theta_deg, variance;
  int not_ok = 0;
};

template <class Filter>
TiltTrace run_tilt(const std::vector<tilt::StepInput<double>>& in, const tilt::TiltParams& p,
                   std::size_t factor) {
  constexpr double kDeg = 180.0 / tilt::kPi;
  Filter f(p);
  tilt::Decimator<double> decimator(factor);
  TiltTrace t;
  for (const auto& s : in) {
    if (!decimator.push(s, f.bias())) continue;
    if (f.step(decimator.output()) != microkf::Status::ok) ++t.not_ok;
    t.theta_deg.push_back(f.angle() * kDeg);
    t.variance.push_back(f.angle_variance_now());
  }
  return t;
}

/// The checks of issue 13's tilt goal: every step ok, the RMS of the angle minus double's at
/// most 0.02 degree, and the angle variance within 2x of double's at every step after the first.
/// On a recording whose first 4 s are a rest (the noise window), with gyro biases injected
/// after the calibration (deg/s), at 285.7 Hz and decimated to 26 Hz.
template <template <class> class Filter>
void check_tilt_tracks_double(const tilt::Recording& rec, const std::string& file,
                              std::initializer_list<double> injections = {0.0, 2.0}) {
  constexpr double kDeg = 180.0 / tilt::kPi;
  INFO(file);
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  for (double inject_deg_s : injections) {
    std::vector<tilt::StepInput<double>> in;
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const tilt::ImuSample<double> s{rec.gyr_x[i] + inject_deg_s / kDeg, rec.gyr_y[i], rec.gyr_z[i],
                                      rec.acc_x[i], rec.acc_y[i], rec.acc_z[i]};
      in.push_back(tilt::make_step_input(s, 0.0035, p));
    }
    for (std::size_t factor : {std::size_t{1}, std::size_t{11}}) {  // 285.7 Hz and 26 Hz
      const TiltTrace d = run_tilt<Filter<double>>(in, p, factor);
      const TiltTrace q16 = run_tilt<Filter<microkf::q16_16>>(in, p, factor);
      const TiltTrace q31 = run_tilt<Filter<microkf::q1_31>>(in, p, factor);
      auto compare = [&](const TiltTrace& t, const char* name) {
        double sum2 = 0, ratio = 1;
        for (std::size_t k = 0; k < t.theta_deg.size(); ++k) {
          sum2 += std::pow(tilt::wrap_deg(t.theta_deg[k] - d.theta_deg[k]), 2);
          if (k > 0) ratio = std::max({ratio, t.variance[k] / d.variance[k], d.variance[k] / t.variance[k]});
        }
        const double rms = std::sqrt(sum2 / static_cast<double>(t.theta_deg.size()));
        INFO(name << " at 285.7 / " << factor << " Hz, injected " << inject_deg_s << " deg/s: RMS "
                  << rms << " deg, worst variance ratio " << ratio);
        CHECK(t.not_ok == 0);
        CHECK(t.theta_deg.size() == d.theta_deg.size());
        CHECK(rms <= 0.02);
        CHECK(ratio <= 2.0);
        WARN(file << " " << name << " factor " << factor << " inject " << inject_deg_s << ": RMS " << rms
                  << " deg, variance ratio " << ratio);
      };
      CHECK(d.not_ok == 0);
      compare(q16, "q16_16");
      compare(q31, "q1_31");
    }
  }
}

template <template <class> class Filter>
void check_tilt_tracks_double(const std::string& file) {
  check_tilt_tracks_double<Filter>(load_tilt_recording(file), file);
}

} // namespace microkf_test
