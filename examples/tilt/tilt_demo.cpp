// tilt_demo: the tilt case study on a recorded IMU trial (BROAD CSV layout).
//
//   tilt_demo [--filter kf|ekf|ukf|hybrid|all] [--scalar double|float|q16_16|q1_31|all]
//             [--rate native|26|all] [--inject-bias DEG_PER_S[,DEG_PER_S...]]
//             [--mode estimation|calibration|all] [--input FILE] [--output DIR]
//             [--kinematics exact|1axis] [--acc-decimation mean|last] [--no-plots]
//
// For every selected combination it runs the filter over the recording, writes the estimates
// to DIR/tilt_<mode>_<rate>_inj<bias>_<filter>_<scalar>.csv, prints a metrics table (also in
// DIR/metrics.md and DIR/metrics.csv) and calls plot_tilt.py for PNG plots. Metric
// definitions: tilt_metrics.hpp and docs/tilt.md.
#include "tilt_calibration.hpp"
#include "tilt_csv.hpp"
#include "tilt_input.hpp"
#include "tilt_metrics.hpp"
#include "tilt_noise.hpp"
#include "tilt_params.hpp"
#include "tilt_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#ifndef TILT_DEFAULT_INPUT
#define TILT_DEFAULT_INPUT "02_undisturbed_slow_rotation_B.csv"
#endif
#ifndef TILT_PLOT_SCRIPT
#define TILT_PLOT_SCRIPT "plot_tilt.py"
#endif

namespace {

using namespace tilt;
constexpr double kDeg = 180.0 / kPi;

struct Options {
  std::vector<FilterKind> filters{FilterKind::kf, FilterKind::ekf, FilterKind::ukf, FilterKind::hybrid};
  std::vector<ScalarKind> scalars{ScalarKind::double_};
  std::vector<int> rates{0};  // 0: native, else the target rate in Hz
  std::vector<double> inject{0.0};
  std::vector<std::string> modes{"estimation"};
  std::string input = TILT_DEFAULT_INPUT;
  std::string output = "tilt_out";
  bool exact_kinematics = true;
  AccelDecimation acc_decimation = AccelDecimation::aligned_mean;
  bool plots = true;
  double noise_begin = 0.0, noise_end = 4.0;  // rest window for the noise measurement
  double cal_begin = 5.0, cal_end = 40.0;     // rest window with reference for calibration
  MetricWindows windows{};
  // Parameter overrides for sensitivity studies (NaN: keep the physical default).
  double max_angle_sigma_deg = std::nan("");
  double max_state_sigma_deg = std::nan("");
  double motion_gain = std::nan("");
  double model_error_gain = std::nan("");
  double bias_random_walk_deg = std::nan("");
  double min_bias_sigma_deg = std::nan("");
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream ss(s);
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

void usage() {
  std::printf(
      "usage: tilt_demo [--filter kf|ekf|ukf|hybrid|all] [--scalar double|float|q16_16|q1_31|all]\n"
      "                 [--rate native|26|all] [--inject-bias DEG_PER_S[,...]]\n"
      "                 [--mode estimation|calibration|all] [--input FILE] [--output DIR]\n"
      "                 [--kinematics exact|1axis] [--acc-decimation mean|last] [--no-plots]\n"
      "                 [--noise-window T0,T1] [--calibration-window T0,T1]\n"
      "                 [--still-window T0,T1] [--end-rest T0,T1] [--first T] [--rest-end T]\n"
      "  sensitivity: [--max-angle-sigma DEG] [--max-state-sigma DEG] [--motion-gain K]\n"
      "               [--model-error-gain K] [--bias-random-walk DEG_PER_S_SQRT_S] [--min-bias-sigma DEG_PER_S]\n");
}

bool parse_window(const std::string& v, double& a, double& b) {
  const std::vector<std::string> p = split(v, ',');
  if (p.size() != 2) return false;
  a = std::atof(p[0].c_str());
  b = std::atof(p[1].c_str());
  return b > a;
}

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--filter") {
      const std::string v = value();
      o.filters.clear();
      for (const std::string& f : split(v, ',')) {
        if (f == "all") o.filters = {FilterKind::kf, FilterKind::ekf, FilterKind::ukf, FilterKind::hybrid};
        else if (f == "kf") o.filters.push_back(FilterKind::kf);
        else if (f == "ekf") o.filters.push_back(FilterKind::ekf);
        else if (f == "ukf") o.filters.push_back(FilterKind::ukf);
        else if (f == "hybrid") o.filters.push_back(FilterKind::hybrid);
        else return false;
      }
    } else if (a == "--scalar") {
      const std::string v = value();
      o.scalars.clear();
      for (const std::string& s : split(v, ',')) {
        if (s == "all") o.scalars = {ScalarKind::double_, ScalarKind::float_, ScalarKind::q16_16, ScalarKind::q1_31};
        else if (s == "double") o.scalars.push_back(ScalarKind::double_);
        else if (s == "float") o.scalars.push_back(ScalarKind::float_);
        else if (s == "q16_16") o.scalars.push_back(ScalarKind::q16_16);
        else if (s == "q1_31") o.scalars.push_back(ScalarKind::q1_31);
        else return false;
      }
    } else if (a == "--rate") {
      const std::string v = value();
      o.rates.clear();
      for (const std::string& r : split(v, ',')) {
        if (r == "all") o.rates = {0, 26};
        else if (r == "native") o.rates.push_back(0);
        else if (std::atoi(r.c_str()) > 0) o.rates.push_back(std::atoi(r.c_str()));
        else return false;
      }
    } else if (a == "--inject-bias") {
      o.inject.clear();
      for (const std::string& b : split(value(), ',')) o.inject.push_back(std::atof(b.c_str()));
      if (o.inject.empty()) return false;
    } else if (a == "--mode") {
      const std::string v = value();
      if (v == "all") o.modes = {"estimation", "calibration"};
      else if (v == "estimation" || v == "calibration") o.modes = {v};
      else return false;
    } else if (a == "--input") {
      o.input = value();
    } else if (a == "--output") {
      o.output = value();
    } else if (a == "--kinematics") {
      const std::string v = value();
      if (v != "exact" && v != "1axis") return false;
      o.exact_kinematics = v == "exact";
    } else if (a == "--acc-decimation") {
      const std::string v = value();
      if (v != "mean" && v != "last") return false;
      o.acc_decimation = v == "mean" ? AccelDecimation::aligned_mean : AccelDecimation::last_sample;
    } else if (a == "--no-plots") {
      o.plots = false;
    } else if (a == "--noise-window") {
      if (!parse_window(value(), o.noise_begin, o.noise_end)) return false;
    } else if (a == "--calibration-window") {
      if (!parse_window(value(), o.cal_begin, o.cal_end)) return false;
    } else if (a == "--still-window") {
      if (!parse_window(value(), o.windows.still.begin, o.windows.still.end)) return false;
    } else if (a == "--end-rest") {
      if (!parse_window(value(), o.windows.end_rest.begin, o.windows.end_rest.end)) return false;
    } else if (a == "--first") {
      o.windows.t_first = std::atof(value().c_str());
    } else if (a == "--rest-end") {
      o.windows.rest_end = std::atof(value().c_str());
    } else if (a == "--max-angle-sigma") {
      o.max_angle_sigma_deg = std::atof(value().c_str());
    } else if (a == "--max-state-sigma") {
      o.max_state_sigma_deg = std::atof(value().c_str());
    } else if (a == "--motion-gain") {
      o.motion_gain = std::atof(value().c_str());
    } else if (a == "--model-error-gain") {
      o.model_error_gain = std::atof(value().c_str());
    } else if (a == "--min-bias-sigma") {
      o.min_bias_sigma_deg = std::atof(value().c_str());
    } else if (a == "--bias-random-walk") {
      o.bias_random_walk_deg = std::atof(value().c_str());
    } else if (a == "--help" || a == "-h") {
      usage();
      std::exit(0);
    } else {
      return false;
    }
  }
  return !o.filters.empty() && !o.scalars.empty() && !o.rates.empty();
}

/// Per-sample inputs with an optional injected gyro bias (added to gyr_x, in rad/s).
std::vector<StepInput<double>> sample_inputs(const Recording& r, const TiltParams& p,
                                             double inject_rad_s) {
  std::vector<StepInput<double>> in(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double dt = i > 0 ? r.t[i] - r.t[i - 1] : (r.t[1] - r.t[0]);
    const ImuSample<double> s{r.gyr_x[i] + inject_rad_s, r.gyr_y[i], r.gyr_z[i],
                              r.acc_x[i], r.acc_y[i], r.acc_z[i]};
    in[i] = make_step_input(s, dt, p);
  }
  return in;
}

RateConfig make_rate(int rate_hz, double dt_sample, AccelDecimation mode, std::string& name) {
  RateConfig r;
  r.accel = mode;
  r.factor = rate_hz <= 0 ? 1 : static_cast<std::size_t>(std::lround(1.0 / (dt_sample * rate_hz)));
  if (r.factor < 1) r.factor = 1;
  r.dt_nominal = dt_sample * static_cast<double>(r.factor);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1fHz", 1.0 / r.dt_nominal);
  name = buf;
  return r;
}

struct Row {
  std::string mode, rate, filter, scalar;
  double inject = 0;
  TiltMetrics m;
  double bias_ref = 0;
  double rmse_vs_double = std::nan("");
  double rms_diff_vs_double = std::nan("");  ///< RMS of theta - theta_double over the mask, first part
  RunOutput run;
};

std::string fmt(double v, const char* f = "%.3f") {
  if (std::isnan(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse(argc, argv, opt)) {
    usage();
    return 2;
  }
  Recording rec;
  std::string error;
  if (!read_recording(opt.input, rec, error)) {
    std::fprintf(stderr, "tilt_demo: %s\n", error.c_str());
    return 1;
  }
  if (std::system(("mkdir -p '" + opt.output + "'").c_str()) != 0) {
    std::fprintf(stderr, "tilt_demo: cannot create %s\n", opt.output.c_str());
    return 1;
  }
  const auto wall_start = std::chrono::steady_clock::now();

  // ---- sensor noise at rest: the physical basis of Q and R --------------------------------
  const RestNoise noise = measure_rest_noise(rec, opt.noise_begin, opt.noise_end);
  TiltParams base = params_from_rest_noise(noise);
  if (!opt.exact_kinematics) base.max_out_of_plane_tan = 0.0;
  if (!std::isnan(opt.max_angle_sigma_deg)) base.max_angle_sigma = opt.max_angle_sigma_deg / kDeg;
  if (!std::isnan(opt.max_state_sigma_deg)) base.max_angle_state_sigma = opt.max_state_sigma_deg / kDeg;
  if (!std::isnan(opt.motion_gain)) base.motion_gain = opt.motion_gain;
  if (!std::isnan(opt.model_error_gain)) base.model_error_gain = opt.model_error_gain;
  if (!std::isnan(opt.bias_random_walk_deg)) base.bias_random_walk = opt.bias_random_walk_deg / kDeg;
  if (!std::isnan(opt.min_bias_sigma_deg)) base.min_bias_sigma = opt.min_bias_sigma_deg / kDeg;
  std::printf("input: %s (%zu samples, %.1f s, dt %.4f ms)\n", opt.input.c_str(), rec.size(),
              rec.t.back() - rec.t.front(), noise.dt * 1e3);
  std::printf("rest noise over [%.1f, %.1f) s (%zu samples):\n", noise.begin, noise.end, noise.samples);
  std::printf("  gyro x: std %.4f deg/s (quantum %.4f deg/s: q/sqrt(12) = %.4f deg/s), mean %.4f deg/s"
              " (y %.4f, z %.4f; reported only)\n",
              noise.gyro_std_x * kDeg, noise.gyro_quantum * kDeg, noise.gyro_quantum * kDeg / std::sqrt(12.0),
              noise.gyro_mean[0] * kDeg, noise.gyro_mean[1] * kDeg, noise.gyro_mean[2] * kDeg);
  std::printf("  -> gyro noise density N = %.3e rad/s/sqrt(Hz) (%.4f deg/sqrt(h) angle random walk)\n",
              base.gyro_noise_density, base.gyro_noise_density * kDeg * 60.0);
  std::printf("  accelerometer: std y %.4f z %.4f m/s^2, angle std %.4f deg, |a| mean %.4f m/s^2\n",
              noise.acc_std_y, noise.acc_std_z, noise.acc_angle_std * kDeg, noise.acc_norm_mean);
  std::printf("  bias random walk K = %.2e rad/s/sqrt(s) (%.4f deg/s/sqrt(s)), motion gain %.2f, model error gain %.2f,"
              " R cap %.1f deg, out-of-plane clip %s\n",
              base.bias_random_walk, base.bias_random_walk * kDeg, base.motion_gain, base.model_error_gain,
              base.max_angle_sigma * kDeg,
              opt.exact_kinematics ? "tan(30 deg)" : "off (1-axis model)");

  std::vector<Row> rows;
  std::ofstream calib_out(opt.output + "/calibration.txt");
  for (const std::string& mode : opt.modes) {
    for (double inj : opt.inject) {
      const double inj_rad = inj / kDeg;
      TiltParams params = base;
      if (mode == "calibration") {
        // Calibrate on the start rest where the orientation is known from the reference.
        if (!rec.has_reference) {
          std::fprintf(stderr, "tilt_demo: calibration mode needs theta_x_ref_deg\n");
          return 1;
        }
        const std::vector<StepInput<double>> raw = sample_inputs(rec, base, inj_rad);
        // The sensor is still, so the known angle is ONE number: the mean reference over the
        // window. Per-sample reference values would feed the motion-capture noise into H and
        // bias the scale towards zero (errors in variables).
        double sum_theta = 0, sum_oop = 0;
        std::size_t n_ref = 0;
        for (std::size_t i = 0; i < rec.size(); ++i) {
          if (rec.t[i] < opt.cal_begin || !(rec.t[i] < opt.cal_end)) continue;
          if (std::isnan(rec.theta_ref_deg[i]) || std::isnan(rec.oop_deg[i])) continue;
          sum_theta += rec.theta_ref_deg[i];
          sum_oop += rec.oop_deg[i];
          ++n_ref;
        }
        if (n_ref == 0) {
          std::fprintf(stderr, "tilt_demo: no reference in the calibration window\n");
          return 1;
        }
        const double known_theta = sum_theta / static_cast<double>(n_ref) / kDeg;
        const double known_oop = sum_oop / static_cast<double>(n_ref) / kDeg;
        CalibrationFilter<double> cal(base, noise.dt);
        for (std::size_t i = 0; i < rec.size(); ++i) {
          if (rec.t[i] < opt.cal_begin || !(rec.t[i] < opt.cal_end)) continue;
          cal.step(raw[i].rate, rec.acc_y[i], rec.acc_z[i], known_theta, known_oop, raw[i].dt);
        }
        params = cal.calibrated(base);
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "calibration (inject %+.2f deg/s) over [%.1f, %.1f) s, %ld samples, known angle %.3f deg"
                      " (out of plane %.3f deg):\n"
                      "  gyro bias %.4f +- %.4f deg/s, acc offset y %.4f +- %.4f, z %.4f +- %.4f m/s^2,"
                      " scale %.5f +- %.5f\n",
                      inj, opt.cal_begin, opt.cal_end, cal.samples(), known_theta * kDeg, known_oop * kDeg,
                      cal.bias() * kDeg, cal.sigma(0) * kDeg,
                      cal.offset_y(), cal.sigma(1), cal.offset_z(), cal.sigma(2), cal.scale(), cal.sigma(3));
        std::printf("%s", buf);
        calib_out << buf;
      }
      const std::vector<StepInput<double>> samples = sample_inputs(rec, params, inj_rad);
      for (int rate : opt.rates) {
        std::string rate_name;
        const RateConfig rate_cfg = make_rate(rate, noise.dt, opt.acc_decimation, rate_name);
        // Bias reference: mean in-plane rate over the start rest (includes the injection): the
        // sensor is still there, so this mean is the bias a filter has to find.
        double angle_sum = 0, rest_time = 0;
        for (std::size_t i = 0; i < samples.size(); ++i) {
          if (rec.t[i] < opt.windows.rest_end) {
            angle_sum += samples[i].rate * samples[i].dt;
            rest_time += samples[i].dt;
          }
        }
        const double bias_ref = rest_time > 0 ? angle_sum / rest_time * kDeg : std::nan("");

        for (FilterKind fk : opt.filters) {
          double double_rmse = std::nan("");
          std::vector<double> double_theta;
          for (ScalarKind sk : opt.scalars) {
            Row row;
            row.mode = mode;
            row.rate = rate_name;
            row.filter = to_string(fk);
            row.scalar = to_string(sk);
            row.inject = inj;
            row.bias_ref = bias_ref;
            row.run = run_scalar(sk, fk, samples, params, rate_cfg);
            if (row.run.steps == 0) {
              std::fprintf(stderr, "tilt_demo: %s/%s not available (%s)\n", row.filter.c_str(),
                           row.scalar.c_str(), row.run.first_failure.c_str());
              continue;
            }
            TrackSeries ts;
            for (std::size_t k = 0; k < row.run.index.size(); ++k) {
              const std::size_t i = row.run.index[k];
              ts.t.push_back(rec.t[i]);
              ts.ref_deg.push_back(rec.theta_ref_deg[i]);
              ts.movement.push_back(rec.movement[i]);
              ts.oop_deg.push_back(rec.oop_deg[i]);
            }
            ts.est_deg = row.run.theta_deg;
            ts.bias_deg_s = row.run.bias_deg_s;
            row.m = compute_metrics(ts, bias_ref, opt.windows);
            if (sk == ScalarKind::double_) {
              double_rmse = row.m.first.rmse;
              double_theta = row.run.theta_deg;
            } else if (!double_theta.empty() && double_theta.size() == ts.est_deg.size()) {
              row.rmse_vs_double = row.m.first.rmse - double_rmse;
              double sum2 = 0;
              std::size_t cnt = 0;
              for (std::size_t k = 0; k < ts.t.size(); ++k) {
                if (!(ts.t[k] < opt.windows.t_first) || !(ts.movement[k] == 1.0) ||
                    !(std::fabs(ts.oop_deg[k]) < opt.windows.oop_limit_deg) || std::isnan(ts.ref_deg[k]))
                  continue;
                const double d = wrap_deg(ts.est_deg[k] - double_theta[k]);
                sum2 += d * d;
                ++cnt;
              }
              row.rms_diff_vs_double = cnt > 0 ? std::sqrt(sum2 / static_cast<double>(cnt)) : std::nan("");
            }
            // Estimates to CSV.
            char name[256];
            std::snprintf(name, sizeof name, "%s/tilt_%s_%s_inj%+.1f_%s_%s.csv", opt.output.c_str(),
                          mode.c_str(), rate_name.c_str(), inj, row.filter.c_str(), row.scalar.c_str());
            std::ofstream csv(name);
            csv << "t_s,theta_ref_deg,theta_est_deg,error_deg,bias_est_deg_s,bias_ref_deg_s,"
                   "theta_sigma_deg,in_mask\n";
            for (std::size_t k = 0; k < ts.t.size(); ++k) {
              const bool in_mask = ts.movement[k] == 1.0 && std::fabs(ts.oop_deg[k]) < opt.windows.oop_limit_deg &&
                                   !std::isnan(ts.ref_deg[k]);
              const double e = std::isnan(ts.ref_deg[k]) ? std::nan("") : wrap_deg(ts.est_deg[k] - ts.ref_deg[k]);
              char line[256];
              std::snprintf(line, sizeof line, "%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%d\n", ts.t[k], ts.ref_deg[k],
                            ts.est_deg[k], e, ts.bias_deg_s[k], bias_ref, row.run.theta_sigma_deg[k],
                            in_mask ? 1 : 0);
              csv << line;
            }
            rows.push_back(row);
          }
        }
      }
    }
  }

  // ---- metrics table ------------------------------------------------------------------------
  std::ostringstream md;
  md << "| mode | rate | inj deg/s | filter | scalar | RMSE 100 s | max 100 s | RMSE all | max all |"
        " bias conv s | still deg | start off | end off | repeat deg | dRMSE vs double | RMS diff vs double | sat | ns/step |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    md << "| " << r.mode << " | " << r.rate << " | " << fmt(r.inject, "%+.1f") << " | " << r.filter << " | "
       << r.scalar << " | " << fmt(r.m.first.rmse) << " | " << fmt(r.m.first.max_abs, "%.2f") << " | "
       << fmt(r.m.whole.rmse) << " | " << fmt(r.m.whole.max_abs, "%.2f") << " | "
       << (std::isnan(r.m.convergence_s) ? std::string("never") : fmt(r.m.convergence_s, "%.2f")) << " | "
       << fmt(r.m.still_noise_deg, "%.4f") << " | " << fmt(r.m.start_offset_deg, "%+.3f") << " | "
       << fmt(r.m.end_offset_deg, "%+.3f") << " | " << fmt(r.m.repeatability_deg, "%+.4f") << " | "
       << fmt(r.rmse_vs_double, "%+.4f") << " | " << fmt(r.rms_diff_vs_double, "%.4f") << " | " << r.run.saturated << (r.run.failed ? "+" + std::to_string(r.run.failed) + " failed" : "")
       << " | " << fmt(r.run.ns_per_step, "%.0f") << " |\n";
  }
  std::printf("\nmask: movement==1 && |oop_x_deg|<%.0f; first %.0f s and whole trial; still noise over [%.0f, %.0f) s;"
              " repeatability = mean error over end rest [%.0f, end) - over [%.0f, %.0f) s;\n"
              "bias convergence: time after which |b - b_ref| <= %.2f deg/s until %.0f s, b_ref = mean in-plane gyro"
              " rate over [0, %.0f) s (includes the injection)\n\n%s",
              opt.windows.oop_limit_deg, opt.windows.t_first, opt.windows.still.begin, opt.windows.still.end,
              opt.windows.end_rest.begin, opt.windows.still.begin, opt.windows.still.end,
              opt.windows.bias_tolerance_deg_s, opt.windows.rest_end, opt.windows.rest_end, md.str().c_str());
  std::ofstream(opt.output + "/metrics.md") << md.str();
  {
    std::ofstream csv(opt.output + "/metrics.csv");
    csv << "mode,rate,inject_deg_s,filter,scalar,rmse_first,max_first,rmse_all,max_all,bias_convergence_s,"
           "still_noise_deg,start_offset_deg,end_offset_deg,repeatability_deg,rmse_vs_double,saturated,failed,"
           "ns_per_step,bias_ref_deg_s,rms_diff_vs_double\n";
    for (const Row& r : rows) {
      char line[512];
      std::snprintf(line, sizeof line, "%s,%s,%.2f,%s,%s,%.5f,%.4f,%.5f,%.4f,%.4f,%.6f,%.5f,%.5f,%.5f,%.5f,%zu,%zu,%.1f,%.5f,%.5f\n",
                    r.mode.c_str(), r.rate.c_str(), r.inject, r.filter.c_str(), r.scalar.c_str(), r.m.first.rmse,
                    r.m.first.max_abs, r.m.whole.rmse, r.m.whole.max_abs, r.m.convergence_s, r.m.still_noise_deg,
                    r.m.start_offset_deg, r.m.end_offset_deg, r.m.repeatability_deg, r.rmse_vs_double,
                    r.run.saturated, r.run.failed, r.run.ns_per_step, r.bias_ref, r.rms_diff_vs_double);
      csv << line;
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::printf("\n%zu runs in %.1f s; estimates, metrics.md and metrics.csv in %s\n", rows.size(), seconds,
              opt.output.c_str());

  if (opt.plots && !rows.empty()) {
    const std::string cmd = "/usr/bin/python3 '" + std::string(TILT_PLOT_SCRIPT) + "' '" + opt.output + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "tilt_demo: plotting failed (%s)\n", cmd.c_str());
  }
  return 0;
}
