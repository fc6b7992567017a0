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
