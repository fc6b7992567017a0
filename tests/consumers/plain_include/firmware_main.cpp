// A firmware-style translation unit built without CMake: `-I include` plus Eigen, no
// exceptions, no RTTI, no heap for Eigen. It must compile and run with nothing but the headers,
// on the host and, when arm-none-eabi-g++ is installed, compile for the Cortex-M0+ with no
// reference to the heap or the exception runtime (run_consumer.cmake checks the object).
#include <microkf/microkf.hpp>

namespace {

// A 2-state constant-velocity filter on Q16.16 with a position input and measurement, the size
// of a typical sensor filter on the target.
using T = microkf::q16_16;
using Filter = microkf::KalmanFilter<T, 2, 1, 1>;

int one_step() {
  Filter::State x0;
  x0 << T(0), T(0);
  Filter::Covariance P0;
  P0 << T(1), T(0), T(0), T(1);
  Filter kf{x0, P0};
  Filter::Transition F;
  F << T(1), T(0.01), T(0), T(1);
  Filter::InputMatrix B;
  B << T(0.00005), T(0.01);
  Filter::Input u;
  u << T(0.5);
  Filter::ProcessNoise Q;
  Q << T(0.001), T(0), T(0), T(0.001);
  Filter::MeasurementMatrix H;
  H << T(1), T(0);
  Filter::MeasurementNoise R;
  R << T(0.04);
  Filter::Measurement z;
  z << T(0.1);
  if (kf.predict(F, B, u, Q) != microkf::Status::ok) return 1;
  const microkf::UpdateResult<T, 1> r = kf.update(H, R, z);
  if (r.status != microkf::Status::ok) return 2;
  // The measurement pulls the position towards z, but not past it.
  if (!(kf.x()(0) > T(0) && kf.x()(0) < T(0.1))) return 3;
  return microkf::overflow_flag() ? 4 : 0;
}

} // namespace

int main() {
  microkf::clear_overflow_flag();
  return one_step();
}
