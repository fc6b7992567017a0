// libFuzzer harness: UnscentedKalmanFilter<T, 2, 1, 1>, unscented predict and update, on
// arbitrary (optionally nonlinear) models, inputs, dt and measurement sequences
// (fuzz_common.hpp). Sigma points alpha = 1, beta = 0, kappa = 1 (weights in [0, 1], so every
// scalar holds them); the decoded options byte also picks the FilterPy 1.4.5 convention.
#include "fuzz_common.hpp"

namespace {

template <class T>
struct Ukf {
  static bool variance_checked(const fuzz::Setup<T>& s) { return !s.options.sequential_update; }
  using Filter = microkf::UnscentedKalmanFilter<T, 2, 1, 1>;
  static Filter make(const fuzz::Setup<T>& s) {
    Filter f(s.x0, s.P0, microkf::MerweSigmaPoints<T>{1.0, 0.0, 1.0}, s.options);
    // The sequential-update bit means nothing to the UKF: reuse it for the convention.
    if (s.options.sequential_update) f.set_convention(microkf::SigmaPointConvention::propagated_points);
    return f;
  }
  static microkf::Status predict(Filter& f, const fuzz::Setup<T>& s,
                                 const Eigen::Matrix<T, 1, 1>& u, const T& dt) {
    return f.predict(s.process, u, dt);
  }
  template <int Rows>
  static microkf::UpdateResult<T, Rows> update(Filter& f, const fuzz::Sensor<T, Rows>& s,
                                               const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s, z);
  }
};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::run<Ukf>(data, size);
}
