// The firmware's side of a scaled filter: one step with word inputs (predict_raw, update_raw)
// on a filter built elsewhere (its set-up converts the double model once). Compiled for the
// Cortex-M0+, the object must not refer to any floating-point routine (run_consumer.cmake):
// changes of unit are shifts and the model's constants are already words.
#include <microkf/microkf.hpp>

using Filter = microkf::Scaled<microkf::KalmanFilter<microkf::q16_16, 2, 1, 1>>;
using Word = microkf::q16_16;

int scaled_step(Filter& filter, std::int32_t gyro_word, std::int32_t angle_word) {
  Eigen::Matrix<Word, 1, 1> u, z;
  u(0) = Word::from_raw(gyro_word);   // e.g. rad/s in units of 2^-4 of the word's value
  z(0) = Word::from_raw(angle_word);
  if (filter.predict_raw(u, -4) != microkf::Status::ok) return 1;
  return filter.update_raw(z, -6).ok() ? 0 : 2;
}

// The scaled EKF with word inputs: the models run in IntegerFloat (integer arithmetic only).
// A cart on a rail at position p with velocity v, seen by a range sensor at height h above the
// rail's origin: z = sqrt(p^2 + h^2). Constants are IntegerFloat values made at set-up.
using S = microkf::IntegerFloat;
using Ekf = microkf::Scaled<microkf::ExtendedKalmanFilter<Word, 2, 1>>;
static_assert(std::is_same_v<Ekf::ModelScalar, S>, "fixed point evaluates models in IntegerFloat");

struct Cart {
  Eigen::Matrix<S, 2, 2> q;
  Eigen::Matrix<S, 2, 1> f(const Eigen::Matrix<S, 2, 1>& x, const Eigen::Matrix<S, 0, 1>&, const S& dt) const {
    Eigen::Matrix<S, 2, 1> n;
    n(0) = x(0) + dt * x(1);
    n(1) = x(1);
    return n;
  }
  Eigen::Matrix<S, 2, 2> jacobian(const Eigen::Matrix<S, 2, 1>&, const Eigen::Matrix<S, 0, 1>&, const S& dt) const {
    Eigen::Matrix<S, 2, 2> F;
    F << S(1), dt, S(0), S(1);
    return F;
  }
  Eigen::Matrix<S, 2, 2> noise(const S&) const { return q; }
};

struct RangeAbove {
  static constexpr int rows = 1;
  S height, variance;
  Eigen::Matrix<S, 1, 1> h(const Eigen::Matrix<S, 2, 1>& x) const {
    Eigen::Matrix<S, 1, 1> z;
    z(0) = sqrt(x(0) * x(0) + height * height);
    return z;
  }
  Eigen::Matrix<S, 1, 2> jacobian(const Eigen::Matrix<S, 2, 1>& x) const {
    Eigen::Matrix<S, 1, 2> H;
    H << x(0) / sqrt(x(0) * x(0) + height * height), S(0);
    return H;
  }
  Eigen::Matrix<S, 1, 1> noise() const {
    Eigen::Matrix<S, 1, 1> r;
    r(0) = variance;
    return r;
  }
};

int scaled_ekf_step(Ekf& filter, const Cart& cart, const RangeAbove& sensor, const S& dt,
                    std::int32_t range_word) {
  Eigen::Matrix<Word, 1, 1> z;
  z(0) = Word::from_raw(range_word);  // metres in units of 2^-8 of the word's value
  if (filter.predict_raw(cart, dt) != microkf::Status::ok) return 1;
  return filter.update_raw(sensor, z, -8).ok() ? 0 : 2;
}
