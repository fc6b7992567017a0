// The tilt demo's host pipeline (examples/tilt): in-plane rate kinematics, decimation,
// noise measurement, metrics and the CSV reader, on synthetic data with known answers.
#include "tilt_csv.hpp"
#include "tilt_decimation.hpp"
#include "tilt_input.hpp"
#include "tilt_metrics.hpp"
#include "tilt_noise.hpp"
#include "tilt_units.hpp"

#include <microkf_test/catch.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <vector>

using tilt::kPi;

namespace {
constexpr double kG = 9.81;

/// Up vector in the sensor frame for in-plane angle theta and out-of-plane tilt phi.
Eigen::Vector3d up(double theta, double phi) {
  return Eigen::Vector3d(std::sin(phi), std::cos(phi) * std::sin(theta), std::cos(phi) * std::cos(theta));
}
} // namespace

TEST_CASE("in-plane rate equals the exact 2D kinematics for an out-of-plane sensor") {
  // The up vector is fixed in the world, so in the sensor frame du/dt = u x omega; the true
  // rate of theta = atan2(u_y, u_z) is (u_z du_y - u_y du_z) / (u_y^2 + u_z^2).
  tilt::TiltParams p;
  p.gravity = kG;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), tilt_out(-0.4, 0.4), rate(-3.0, 3.0);
  for (int k = 0; k < 200; ++k) {
    const double theta = ang(rng), phi = tilt_out(rng);
    const Eigen::Vector3d w(rate(rng), rate(rng), rate(rng));
    const Eigen::Vector3d u = up(theta, phi);
    const Eigen::Vector3d du = u.cross(w);
    const double truth = (u.z() * du.y() - u.y() * du.z()) / (u.y() * u.y() + u.z() * u.z());
    const tilt::ImuSample<double> s{w.x(), w.y(), w.z(), kG * u.x(), kG * u.y(), kG * u.z()};
    const tilt::StepInput<double> in = tilt::make_step_input(s, 0.0035, p);
    CHECK(in.rate == Approx(truth).margin(1e-12)); // |phi| < 30 deg: no clipping
    // The 1-axis model (correction off) is gyr_x.
    tilt::TiltParams one_axis = p;
    one_axis.max_out_of_plane_tan = 0.0;
    CHECK(tilt::make_step_input(s, 0.0035, one_axis).rate == w.x());
  }
}

TEST_CASE("step input noise: white and motion variances of the accelerometer angle") {
  tilt::TiltParams p;
  p.gravity = kG;
  p.accel_noise = 0.05;
  p.motion_gain = 1.0;
  // At rest, in the plane: r_white = (sigma_a / g)^2, no motion part.
  tilt::ImuSample<double> s{0, 0, 0, 0, kG * std::sin(0.3), kG * std::cos(0.3)};
  tilt::StepInput<double> in = tilt::make_step_input(s, 0.0035, p);
  CHECK(in.r_white == Approx(std::pow(0.05 / kG, 2)).epsilon(1e-12));
  CHECK(in.r_motion == Approx(0.0).margin(1e-20));
  // |a| = 1.2 g in the plane: motion part (0.2 g / (1.2 g))^2.
  s.acc_y *= 1.2;
  s.acc_z *= 1.2;
  in = tilt::make_step_input(s, 0.0035, p);
  CHECK(in.r_motion == Approx(std::pow(0.2 / 1.2, 2)).epsilon(1e-12));
  CHECK(tilt::angle_variance(in, p) == Approx(std::pow(p.max_angle_sigma, 2))); // capped
}

TEST_CASE("decimation integrates the gyro exactly and adds the process noise") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> r(-4.0, 4.0), q(0.0, 1e-6);
  tilt::Decimator<double> dec(11);
  double increment = 0, qsum = 0, time = 0;
  int windows = 0;
  for (int i = 0; i < 11 * 20; ++i) {
    tilt::StepInput<double> in;
    in.dt = 0.0035 * (1.0 + 0.01 * (i % 3)); // jitter
    in.rate = r(rng);
    in.q_angle = q(rng);
    in.acc_z = kG;
    increment += in.rate * in.dt;
    qsum += in.q_angle;
    time += in.dt;
    if (dec.push(in)) {
      ++windows;
      const tilt::StepInput<double>& o = dec.output();
      CHECK(o.dt == Approx(time).epsilon(1e-14));
      CHECK(o.rate * o.dt == Approx(increment).margin(1e-14)); // exact angle increment
      CHECK(o.q_angle == Approx(qsum).epsilon(1e-13));
      increment = qsum = time = 0;
    }
  }
  CHECK(windows == 20);
}

TEST_CASE("decimation: the averaged accelerometer is turned to the end of the window") {
  // Constant rotation at 2 rad/s, exact gravity samples: the aligned mean is the gravity at
  // the window's end; the plain mean would lag by (n - 1) / 2 samples; last_sample is exact.
  const double w = 2.0, dt = 0.0035;
  tilt::Decimator<double> aligned(11), last(11, tilt::AccelDecimation::last_sample);
  double theta = 0.1;
  for (int i = 0; i < 11; ++i) {
    theta += w * dt;
    tilt::StepInput<double> in;
    in.dt = dt;
    in.rate = w;
    in.acc_y = kG * std::sin(theta);
    in.acc_z = kG * std::cos(theta);
    in.r_white = 1e-4;
    in.r_motion = 2e-4;
    const bool done = aligned.push(in);
    CHECK(last.push(in) == done);
  }
  const tilt::StepInput<double>& a = aligned.output();
  CHECK(std::atan2(a.acc_y, a.acc_z) == Approx(theta).margin(1e-12));
  CHECK(std::hypot(a.acc_y, a.acc_z) == Approx(kG).epsilon(1e-12));
  CHECK(a.r_white == Approx(1e-4 / 11).epsilon(1e-12)); // n averaged white samples
  CHECK(a.r_motion == Approx(2e-4).epsilon(1e-12));     // correlated part kept
  CHECK(std::atan2(last.output().acc_y, last.output().acc_z) == Approx(theta).margin(1e-12));
  CHECK(last.output().r_white == 1e-4);
}

TEST_CASE("metrics: wrapped errors, RMSE on the mask, convergence, still noise, repeatability") {
  CHECK(tilt::wrap_deg(179.0 - -179.0) == Approx(-2.0));
  CHECK(tilt::wrap_deg(-180.0) == Approx(180.0));
  CHECK(tilt::wrap_deg(540.0) == Approx(180.0));
  tilt::TrackSeries s;
  const int n = 2000; // 0.1 s steps: 200 s
  for (int i = 0; i < n; ++i) {
    const double t = 0.1 * i;
    s.t.push_back(t);
    const bool moving = t >= 40.0 && t < 150.0;
    s.movement.push_back(moving ? 1.0 : 0.0);
    s.oop_deg.push_back(t >= 120.0 && t < 130.0 ? 20.0 : 1.0); // excluded by |oop| < 10
    s.ref_deg.push_back(179.5);
    // error +1 deg on even, -1 deg on odd samples in motion (wrapping across 180), 30 deg
    // where the mask excludes; at rest: offset 0.2 deg (start) and 0.25 deg (end), noise +-0.01.
    double e = moving ? (i % 2 == 0 ? 1.0 : -1.0) : (t < 100 ? 0.2 : 0.25) + (i % 2 ? 0.01 : -0.01);
    if (t >= 120.0 && t < 130.0) e = 30.0;
    s.est_deg.push_back(tilt::wrap_deg(179.5 + e));
    // bias: 0 until 1.0 s, then within 0.05 of the reference 0.2 except one excursion at 3 s
    s.bias_deg_s.push_back(t < 1.0 ? 0.0 : (std::fabs(t - 3.0) < 1e-9 ? 0.5 : 0.22));
  }
  tilt::MetricWindows w;
  w.end_rest = {160.0, 1e9};
  const tilt::TiltMetrics m = tilt::compute_metrics(s, 0.2, w);
  CHECK(m.first.rmse == Approx(1.0));
  CHECK(m.first.max_abs == Approx(1.0));
  CHECK(m.whole.rmse == Approx(1.0)); // the 30 deg errors are out of the mask
  CHECK(m.first.count == 600);        // 40..100 s
  CHECK(m.convergence_s == Approx(3.1));
  CHECK(m.still_noise_deg == Approx(0.01).epsilon(1e-6));
  CHECK(m.start_offset_deg == Approx(0.2));
  CHECK(m.end_offset_deg == Approx(0.25));
  CHECK(m.repeatability_deg == Approx(0.05));
  // A bias that never settles gives NaN, not a time.
  for (double& b : s.bias_deg_s) b = 1.0;
  CHECK(std::isnan(tilt::compute_metrics(s, 0.2, w).convergence_s));
}

TEST_CASE("rest noise and the parameters derived from it") {
  tilt::Recording r;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 0.002), a(0.0, 0.05);
  for (int i = 0; i < 20000; ++i) {
    r.t.push_back(0.0035 * i);
    r.gyr_x.push_back(0.0035 + g(rng));
    r.gyr_y.push_back(0.0);
    r.gyr_z.push_back(0.0);
    r.acc_x.push_back(0.0);
    r.acc_y.push_back(a(rng));
    r.acc_z.push_back(kG);
  }
  const tilt::RestNoise n = tilt::measure_rest_noise(r, 0.0, 60.0);
  CHECK(n.samples == 17143);
  CHECK(n.dt == Approx(0.0035).epsilon(1e-9));
  CHECK(n.gyro_mean[0] == Approx(0.0035).margin(3 * 0.002 / std::sqrt(17143.0)));
  CHECK(n.gyro_std_x == Approx(0.002).epsilon(0.03));
  CHECK(n.acc_angle_std == Approx(0.05 / kG).epsilon(0.03));
  const tilt::TiltParams p = tilt::params_from_rest_noise(n);
  CHECK(p.gyro_noise_density == Approx(0.002 * std::sqrt(0.0035)).epsilon(0.03));
  CHECK(p.accel_noise == Approx(0.05).epsilon(0.03));
  CHECK(p.gravity == Approx(kG).epsilon(1e-4));
}

TEST_CASE("CSV reader: columns by name, any order, nan, missing optional columns") {
  const std::string path = "test_tilt_pipeline_input.csv";
  {
    std::ofstream f(path);
    f << "acc_z,t_s,gyr_x,gyr_y,gyr_z,acc_x,acc_y,theta_x_ref_deg\n"
         "9.8,0.0,0.1,0.2,0.3,0.4,0.5,nan\n"
         "9.7,0.0035,0.1,0.2,0.3,0.4,0.5,1.25\n";
  }
  tilt::Recording r;
  std::string error;
  REQUIRE(tilt::read_recording(path, r, error));
  CHECK(r.size() == 2);
  CHECK(r.acc_z[1] == 9.7);
  CHECK(r.t[1] == 0.0035);
  CHECK(std::isnan(r.theta_ref_deg[0]));
  CHECK(r.theta_ref_deg[1] == 1.25);
  CHECK(std::isnan(r.movement[0])); // absent column
  CHECK(r.has_reference);
  {
    std::ofstream f(path);
    f << "t_s,gyr_x\n0,0\n0.1,0\n";
  }
  CHECK_FALSE(tilt::read_recording(path, r, error));
  CHECK(error.find("gyr_y") != std::string::npos);
  std::remove(path.c_str());
}
