// A user's model evaluated in IntegerFloat, as a scaled fixed-point filter runs it on the
// target: written once in physical units and templated on the scalar S (double on the host),
// with products, sums, a divide, sqrt, sin/cos, atan2 and a hypot-like sqrt(x*x + y*y), and the
// result moved into a Q16.16 word. Compiled for the Cortex-M0+, the object must not refer to any
// floating-point routine or libm (run_consumer.cmake): the constant below is folded by the
// compiler (from_double is constexpr), everything else is integer arithmetic.
#include <microkf/scalar/integer_float.hpp>

#include <cmath>
#include <cstdint>

namespace {

/// A pendulum step and a range-bearing measurement from (px, py), in SI units.
template <class S>
void model(const S& theta, const S& omega, const S& dt, const S& px, const S& py, const S& g_over_l,
           S out[5]) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  S s, c;
  sin_cos(theta, s, c);
  const S omega_next = omega - dt * g_over_l * s;
  const S theta_next = theta + dt * omega_next;
  out[0] = theta_next;
  out[1] = omega_next;
  out[2] = sqrt(px * px + py * py);   // range
  out[3] = atan2(py, px);             // bearing
  out[4] = (c - cos(theta_next)) / dt + sin(theta_next) * omega_next;
}

} // namespace

using microkf::IntegerFloat;

/// The firmware entry point: state words of a Q16.16 filter (units 2^e_theta, 2^e_omega,
/// position words in 2^e_pos), dt in microseconds; writes the model's outputs as Q16.16 words
/// in the units the filter asks for. Returns nonzero when a result saturated.
int integer_float_model_step(const std::int32_t words[4], int e_theta, int e_omega, int e_pos,
                             std::int32_t dt_us, const int units[5], std::int32_t result[5]) {
  constexpr IntegerFloat g_over_l = IntegerFloat::from_double(9.80665 / 0.75);
  const IntegerFloat dt = IntegerFloat(dt_us) / IntegerFloat(1000000);
  IntegerFloat out[5];
  microkf::clear_overflow_flag();
  model(IntegerFloat::from_word(words[0], e_theta - 16), IntegerFloat::from_word(words[1], e_omega - 16), dt,
        IntegerFloat::from_word(words[2], e_pos - 16), IntegerFloat::from_word(words[3], e_pos - 16), g_over_l,
        out);
  bool saturated = microkf::overflow_flag();
  for (int i = 0; i < 5; ++i) {
    const microkf::detail::RawResult r = out[i].to_raw<16>(units[i]);
    result[i] = r.raw;
    saturated = saturated || r.saturated;
  }
  return saturated ? 1 : 0;
}
