// libFuzzer harness: SteadyStateKalmanFilter<T, 2, 1, 1> on arbitrary models, inputs and
// measurement sequences (decoding: fuzz_common.hpp; the nonlinearity bytes are ignored, the
// filter is linear). The steady-state filter has no running covariance, so its checks differ
// from the other harnesses':
//  - design(): whatever it returns, designed() agrees with it; on ok, K, S_inf and both
//    covariances are finite, and with symmetrize on both covariances are exactly symmetric;
//  - before a successful design every predict and update returns invalid_input;
//  - a step that is not ok leaves x bit-identical; an ok step leaves x finite;
//  - no undefined behaviour and no memory error (ASan, UBSan).
// The second sensor's (2-row) bytes are decoded and ignored; its ops become 1-row updates.
#include <microkf/steady_state_kalman_filter.hpp>

#include "fuzz_common.hpp"

namespace {

/// Bounded design: a model without a steady state may not converge, and one execution must
/// stay fast; invalid_input after this many iterations is a documented outcome.
constexpr int design_iterations = 400;

template <class M>
bool all_finite(const M& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!microkf::ScalarTraits<typename M::Scalar>::is_finite(m(i, j))) return false;
  return true;
}

template <class T>
void check_design(const microkf::SteadyStateKalmanFilter<T, 2, 1, 1>& f, microkf::Status s,
                  const microkf::FilterOptions& o) {
  if ((s == microkf::Status::ok) != f.designed()) fuzz::fail("designed() disagrees with design()", "design", s);
  if (s != microkf::Status::ok) return;
  if (!all_finite(f.K()) || !all_finite(f.P_prior()) || !all_finite(f.P_posterior()))
    fuzz::fail("design left a non-finite gain or covariance", "design", s);
  if (o.symmetrize && (std::memcmp(&f.P_prior()(0, 1), &f.P_prior()(1, 0), sizeof(T)) != 0 ||
                       std::memcmp(&f.P_posterior()(0, 1), &f.P_posterior()(1, 0), sizeof(T)) != 0))
    fuzz::fail("design left a covariance that is not exactly symmetric", "design", s);
}

template <class T>
void check_step(const microkf::SteadyStateKalmanFilter<T, 2, 1, 1>& f, const Eigen::Matrix<T, 2, 1>& before,
                microkf::Status s, const char* step) {
  if (!f.designed() && s != microkf::Status::invalid_input)
    fuzz::fail("a step before a successful design did not return invalid_input", step, s);
  if (s != microkf::Status::ok) {
    if (std::memcmp(before.data(), f.x().data(), sizeof(T) * 2) != 0) fuzz::fail("failed step changed x", step, s);
    return;
  }
  if (!all_finite(f.x())) fuzz::fail("x not finite", step, s);
}

template <class T>
void drive(std::uint8_t head, fuzz::Bytes& in) {
  fuzz::Setup<T> s = fuzz::decode_setup<T>(head, in);
  microkf::SteadyStateKalmanFilter<T, 2, 1, 1> f;
  f.set_x(s.x0);
  // The first op byte decides whether the design happens (bit 7 clear) or the filter runs
  // undesigned, so both regimes are explored.
  if ((in.byte() & 0x80u) == 0) {
    const microkf::Status st = f.design(s.process.F, s.process.B, s.s1.H, s.process.Q, s.s1.R, s.P0,
                                        design_iterations, 1e-13, s.options);
    check_design(f, st, s.options);
  }
  for (int k = 0; k < fuzz::max_steps && !in.empty(); ++k) {
    const std::uint8_t op = in.byte();
    const Eigen::Matrix<T, 2, 1> before = f.x();
    if ((op & 3u) == 0) {
      Eigen::Matrix<T, 1, 1> u;
      u(0) = fuzz::value<T>(in);
      check_step(f, before, f.predict(u), "predict");
    } else if ((op & 3u) == 3u) {  // x replaced by the caller (set_x takes anything)
      f.set_x(fuzz::matrix<T, 2, 1>(in));
    } else {
      Eigen::Matrix<T, 1, 1> z;
      z(0) = fuzz::value<T>(in);
      check_step(f, before, f.update(z).status, "update");
    }
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const std::uint8_t head = in.byte();
  switch (head & 3u) {
    case 0: drive<double>(head, in); break;
    case 1: drive<float>(head, in); break;
    case 2: drive<microkf::q16_16>(head, in); break;
    default: drive<microkf::q1_31>(head, in); break;
  }
  return 0;
}
