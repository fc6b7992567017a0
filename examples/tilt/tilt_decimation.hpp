// Decimation of per-sample step inputs into one input per window (e.g. 285.7 Hz -> 26 Hz).
//
// The gyro is integrated, not sampled: the window's angle increment is the sum of rate_i dt_i,
// exactly what the native-rate filter integrates over the same samples, so decimation adds no
// integration error. Process noise variances add (independent per sample).
//
// The accelerometer is averaged, but each sample is first turned to the END of the window by
// the gyro increment still to come (rotation of (a_y, a_z) by delta_i = sum_{j>i} rate_j dt_j):
// a plain mean would describe the window's middle and lag by (n-1)/2 samples (17.5 ms at
// n = 11: 1.75 deg at 100 deg/s). The mean of n samples lowers the white noise variance by n;
// the motion part (linear acceleration, correlated over the window) is kept as the mean of the
// per-sample values. The alternative "last sample" keeps one sample's full white noise.
// The rotation uses rate - b with the filter's current bias estimate b (pass it to push()):
// with a 2 deg/s bias the raw rate would tilt the mean by 2 deg/s * 17.5 ms = 0.035 deg.
#pragma once

#include "tilt_input.hpp"

#include <cmath>
#include <cstddef>

namespace tilt {

enum class AccelDecimation { aligned_mean, last_sample };

template <class Real, std::size_t Capacity = 32>
class Decimator {
 public:
  explicit Decimator(std::size_t factor, AccelDecimation mode = AccelDecimation::aligned_mean)
      : factor_(factor < 1 ? 1 : (factor > Capacity ? Capacity : factor)), mode_(mode) {}

  std::size_t factor() const { return factor_; }

  /// Adds one sample's input; returns true when a window is complete (then read output()).
  /// `bias` (rad/s): the current gyro bias estimate, used only to turn the accelerometer.
  bool push(const StepInput<Real>& in, Real bias = Real(0)) {
    window_[count_++] = in;
    if (count_ < factor_) return false;
    combine(bias);
    count_ = 0;
    return true;
  }
  const StepInput<Real>& output() const { return out_; }

 private:
  void combine(Real bias) {
    using std::cos;
    using std::sin;
    StepInput<Real> o;
    Real increment = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      o.dt += window_[i].dt;
      increment += window_[i].rate * window_[i].dt;
      o.q_angle += window_[i].q_angle;
    }
    o.rate = increment / o.dt;
    const StepInput<Real>& last = window_[count_ - 1];
    if (mode_ == AccelDecimation::last_sample) {
      o.acc_y = last.acc_y;
      o.acc_z = last.acc_z;
      o.r_white = last.r_white;
      o.r_motion = last.r_motion;
    } else {
      // Walk backwards so the remaining increment is a running sum.
      Real remaining = 0, sy = 0, sz = 0, white = 0, motion = 0;
      for (std::size_t k = count_; k-- > 0;) {
        const Real c = cos(remaining), s = sin(remaining);
        sy += window_[k].acc_y * c + window_[k].acc_z * s;
        sz += window_[k].acc_z * c - window_[k].acc_y * s;
        white += window_[k].r_white;
        motion += window_[k].r_motion;
        remaining += (window_[k].rate - bias) * window_[k].dt;
      }
      const Real n = Real(count_);
      o.acc_y = sy / n;
      o.acc_z = sz / n;
      o.r_white = white / (n * n);
      o.r_motion = motion / n;
    }
    out_ = o;
  }

  std::size_t factor_;
  AccelDecimation mode_;
  std::size_t count_ = 0;
  StepInput<Real> window_[Capacity];
  StepInput<Real> out_{};
};

} // namespace tilt
