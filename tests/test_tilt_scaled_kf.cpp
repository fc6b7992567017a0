// The tilt KF on the library's scaling (examples/tilt/tilt_scaled_kf.hpp) on the whole of both
// shipped recordings (BROAD trials 02 and 05, CC BY 4.0; examples/tilt/data/README.md): q16_16
// and q1_31 against the same code on double, at 285.7 Hz and 26 Hz, with and without an
// injected gyro bias.
#include "tilt_csv.hpp"
#include "tilt_decimation.hpp"
#include "tilt_input.hpp"
#include "tilt_metrics.hpp"
#include "tilt_noise.hpp"
#include "tilt_scaled_kf.hpp"

#include <microkf_test/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace {

constexpr double kDeg = 180.0 / tilt::kPi;

tilt::Recording load(const std::string& file) {
  tilt::Recording rec;
  std::string error;
  const bool loaded = tilt::read_recording(std::string(TILT_DATA_DIR) + "/" + file, rec, error);
  INFO(error);
  REQUIRE(loaded);
  return rec;
}

struct Trace {
  std::vector<double> theta_deg, variance;
  int not_ok = 0;
};

template <class T>
Trace run(const std::vector<tilt::StepInput<double>>& in, const tilt::TiltParams& p, std::size_t factor) {
  tilt::ScaledTiltKf<T> kf(p);
  tilt::Decimator<double> decimator(factor);
  Trace t;
  for (const auto& s : in) {
    if (!decimator.push(s, kf.bias())) continue;
    if (kf.step(decimator.output()) != microkf::Status::ok) ++t.not_ok;
    t.theta_deg.push_back(kf.angle() * kDeg);
    t.variance.push_back(kf.angle_variance_now());
  }
  return t;
}

} // namespace

TEST_CASE("Scaled tilt KF: q16_16 and q1_31 track double over the whole recording") {
  // Trial 02 (slow rotations about one axis) and trial 05 (rests between mostly 3D motions:
  // the rotation axis comes near vertical, the in-plane accelerometer vanishes).
  const std::string file = GENERATE(as<std::string>{}, "02_undisturbed_slow_rotation_B.csv",
                                    "05_undisturbed_slow_rotation_with_breaks_B.csv");
  INFO(file);
  const tilt::Recording rec = load(file);
  const tilt::TiltParams p = tilt::params_from_rest_noise(tilt::measure_rest_noise(rec, 0.0, 4.0));
  for (double inject_deg_s : {0.0, 2.0}) {
    std::vector<tilt::StepInput<double>> in;
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const tilt::ImuSample<double> s{rec.gyr_x[i] + inject_deg_s / kDeg, rec.gyr_y[i], rec.gyr_z[i],
                                      rec.acc_x[i], rec.acc_y[i], rec.acc_z[i]};
      in.push_back(tilt::make_step_input(s, 0.0035, p));
    }
    for (std::size_t factor : {std::size_t{1}, std::size_t{11}}) {  // 285.7 Hz and 26 Hz
      const Trace d = run<double>(in, p, factor);
      const Trace q16 = run<microkf::q16_16>(in, p, factor);
      const Trace q31 = run<microkf::q1_31>(in, p, factor);
      auto compare = [&](const Trace& t, const char* name) {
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
