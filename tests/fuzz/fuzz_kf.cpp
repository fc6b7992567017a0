// libFuzzer harness: KalmanFilter<T, 2, 1, 1> on arbitrary models, inputs and measurement
// sequences (decoding and checks: fuzz_common.hpp). The KF has no model structs: its predict
// takes the process's F, B, Q (a linear model; the nonlinearity byte is ignored).
#include "fuzz_common.hpp"

namespace {

template <class T>
struct Kf {
  static bool variance_checked(const fuzz::Setup<T>& s) { return s.options.covariance_form == microkf::CovarianceForm::joseph; }
  using Filter = microkf::KalmanFilter<T, 2, 1, 1>;
  static Filter make(const fuzz::Setup<T>& s) { return Filter(s.x0, s.P0, s.options); }
  static microkf::Status predict(Filter& f, const fuzz::Setup<T>& s,
                                 const Eigen::Matrix<T, 1, 1>& u, const T&) {
    return f.predict(s.process.F, s.process.B, u, s.process.Q);
  }
  template <int Rows>
  static microkf::UpdateResult<T, Rows> update(Filter& f, const fuzz::Sensor<T, Rows>& s,
                                               const Eigen::Matrix<T, Rows, 1>& z) {
    return f.update(s.H, s.R, z);
  }
};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz::run<Kf>(data, size);
}
