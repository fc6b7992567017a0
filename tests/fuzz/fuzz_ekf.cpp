// libFuzzer harness: ExtendedKalmanFilter<T, 2, 1, 1> with model-based predict and update on
// arbitrary (optionally nonlinear) models, inputs, dt and measurement sequences (fuzz_common.hpp).
#include "fuzz_common.hpp"

namespace {

template <class T>
struct Ekf {
  static bool variance_checked(const fuzz::Setup<T>& s) { return s.options.covariance_form == microkf::CovarianceForm::joseph; }
  using Filter = microkf::ExtendedKalmanFilter<T, 2, 1, 1>;
  static Filter make(const fuzz::Setup<T>& s) { return Filter(s.x0, s.P0, s.options); }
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
  return fuzz::run<Ekf>(data, size);
}
