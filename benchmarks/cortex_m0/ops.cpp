// Single-operation benchmark firmware for the emulated Cortex-M0+ (benchmarks/cortex_m0/).
//
// Each `cm0_op_<name>(a, b)` performs one operation on raw 32-bit operands (float bit
// patterns or fixed-point raw values) and returns the raw result. The harness calls them one
// by one from the firmware's own post-reset state and counts instructions and estimated cycles;
// `cm0_op_nop` is the call-and-return baseline subtracted from every figure. noinline + used
// keeps each in the ELF as its own function; the volatile-free raw interface keeps the
// compiler from folding anything at build time, since the operands only arrive at run time.
#include <cmath>
#include <cstdint>
#include <cstring>

#if __has_include(<microkf/scalar/fixed.hpp>)
#include <microkf/scalar/fixed.hpp>
#define MICROKF_CM0_HAVE_FIXED 1
#else
#define MICROKF_CM0_HAVE_FIXED 0
#endif
#if MICROKF_CM0_HAVE_FIXED && __has_include(<tilt/tilt_fast_scalar.hpp>)
#include <tilt/tilt_fast_scalar.hpp>
#define MICROKF_CM0_HAVE_FAST 1
#else
#define MICROKF_CM0_HAVE_FAST 0
#endif

namespace {
inline float as_float(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
inline std::uint32_t as_bits(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}
/// A double from its two 32-bit halves (AAPCS order: low word first).
inline double as_double(std::uint32_t lo, std::uint32_t hi) {
  const std::uint64_t bits = (std::uint64_t{hi} << 32) | lo;
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

#define CM0_OP extern "C" __attribute__((noinline, used)) std::uint32_t

CM0_OP cm0_op_nop(std::uint32_t a, std::uint32_t) { return a; }

CM0_OP cm0_op_fadd(std::uint32_t a, std::uint32_t b) { return as_bits(as_float(a) + as_float(b)); }
CM0_OP cm0_op_fsub(std::uint32_t a, std::uint32_t b) { return as_bits(as_float(a) - as_float(b)); }
CM0_OP cm0_op_fmul(std::uint32_t a, std::uint32_t b) { return as_bits(as_float(a) * as_float(b)); }
CM0_OP cm0_op_fdiv(std::uint32_t a, std::uint32_t b) { return as_bits(as_float(a) / as_float(b)); }
CM0_OP cm0_op_fcmp(std::uint32_t a, std::uint32_t b) { return as_float(a) < as_float(b) ? 1u : 0u; }
CM0_OP cm0_op_i2f(std::uint32_t a, std::uint32_t) {
  return as_bits(static_cast<float>(static_cast<std::int32_t>(a)));
}
CM0_OP cm0_op_f2i(std::uint32_t a, std::uint32_t) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(as_float(a)));
}
CM0_OP cm0_op_sqrtf(std::uint32_t a, std::uint32_t) { return as_bits(std::sqrt(as_float(a))); }
CM0_OP cm0_op_sinf(std::uint32_t a, std::uint32_t) { return as_bits(std::sin(as_float(a))); }
CM0_OP cm0_op_cosf(std::uint32_t a, std::uint32_t) { return as_bits(std::cos(as_float(a))); }
CM0_OP cm0_op_atan2f(std::uint32_t a, std::uint32_t b) {
  return as_bits(std::atan2(as_float(a), as_float(b)));
}
// Conversions the tilt runner performs at run time (examples/tilt/tilt_runner.hpp,
// tilt_units.hpp), each as written there: a double parameter squared into float (the angle
// variance cap of angle_variance()), half a turn pi / unit into float (TiltUnits<float>::wrap),
// a double unit into float (TiltUnits<float>::sin_cos), a float into a 64-bit integer (release(),
// schedule_bias_unit()).
CM0_OP cm0_op_dsquare_to_float(std::uint32_t lo, std::uint32_t hi) {
  const double d = as_double(lo, hi);
  return as_bits(static_cast<float>(d * d));
}
CM0_OP cm0_op_pi_over_to_float(std::uint32_t lo, std::uint32_t hi) {
  return as_bits(static_cast<float>(kPi / as_double(lo, hi)));
}
CM0_OP cm0_op_d2f(std::uint32_t lo, std::uint32_t hi) {
  return as_bits(static_cast<float>(as_double(lo, hi)));
}
CM0_OP cm0_op_f2l(std::uint32_t a, std::uint32_t) {
  return static_cast<std::uint32_t>(static_cast<std::int64_t>(as_float(a)));
}

#if MICROKF_CM0_HAVE_FIXED
namespace {
template <class Q>
Q q(std::uint32_t raw) {
  return Q::from_raw(static_cast<std::int32_t>(raw));
}
template <class Q>
std::uint32_t r(Q x) {
  return static_cast<std::uint32_t>(x.raw());
}
}  // namespace
using microkf::q16_16;
using microkf::q1_31;
CM0_OP cm0_op_q16_add(std::uint32_t a, std::uint32_t b) { return r(q<q16_16>(a) + q<q16_16>(b)); }
CM0_OP cm0_op_q16_mul(std::uint32_t a, std::uint32_t b) { return r(q<q16_16>(a) * q<q16_16>(b)); }
CM0_OP cm0_op_q16_div(std::uint32_t a, std::uint32_t b) { return r(q<q16_16>(a) / q<q16_16>(b)); }
CM0_OP cm0_op_q16_sqrt(std::uint32_t a, std::uint32_t) { return r(sqrt(q<q16_16>(a))); }
CM0_OP cm0_op_q16_sin(std::uint32_t a, std::uint32_t) { return r(sin(q<q16_16>(a))); }
CM0_OP cm0_op_q16_atan2(std::uint32_t a, std::uint32_t b) {
  return r(atan2(q<q16_16>(a), q<q16_16>(b)));
}
CM0_OP cm0_op_q16_reciprocal(std::uint32_t a, std::uint32_t) {
  return r(reciprocal(q<q16_16>(a)));
}
// Conversions of the runner into the filter's scalar: Fixed(float) (goes through double:
// scalar/fixed.hpp), Fixed(double) of a run-time double (TiltUnits<q16_16>::sin_cos's unit),
// Fixed(pi / unit) (TiltUnits<q16_16>::wrap's half turn), and q1_31's 2^-k of the UKF's
// measurement model (GravityMeasurement::h, 1.0 / (1 << spread_shift)).
CM0_OP cm0_op_q16_from_float(std::uint32_t a, std::uint32_t) { return r(q16_16(as_float(a))); }
CM0_OP cm0_op_q16_from_double(std::uint32_t lo, std::uint32_t hi) {
  return r(q16_16(as_double(lo, hi)));
}
CM0_OP cm0_op_q16_pi_over(std::uint32_t lo, std::uint32_t hi) {
  return r(q16_16(kPi / as_double(lo, hi)));
}
CM0_OP cm0_op_q31_from_float(std::uint32_t a, std::uint32_t) { return r(q1_31(as_float(a))); }
CM0_OP cm0_op_q31_inverse_power(std::uint32_t a, std::uint32_t) {
  return r(q1_31(1.0 / static_cast<double>(1L << a)));
}
CM0_OP cm0_op_q31_add(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) + q<q1_31>(b)); }
CM0_OP cm0_op_q31_mul(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) * q<q1_31>(b)); }
CM0_OP cm0_op_q31_div(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) / q<q1_31>(b)); }
CM0_OP cm0_op_q31_sqrt(std::uint32_t a, std::uint32_t) { return r(sqrt(q<q1_31>(a))); }
CM0_OP cm0_op_q31_sin(std::uint32_t a, std::uint32_t) { return r(sin(q<q1_31>(a))); }
CM0_OP cm0_op_q31_atan2(std::uint32_t a, std::uint32_t b) {
  return r(atan2(q<q1_31>(a), q<q1_31>(b)));
}
#endif

#if MICROKF_CM0_HAVE_FAST
// The kernels of the structure-aware tilt step (tilt_fast_filter.hpp, tilt_fast_scalar.hpp),
// one call each, for the closed loop's hand count of that step. Their operands are raw words;
// the harness draws them in the ranges the step meets (bench.py, op_table).
namespace {
using FastQ = tilt::FastTiltScalar<microkf::q16_16>;
using FastF = tilt::FastTiltScalar<float>;
microkf::q16_16 fq(std::uint32_t raw) { return microkf::q16_16::from_raw(static_cast<std::int32_t>(raw)); }
// The q16_16 phase of an angle of the recording: its unit is 2^-11 rad (TiltUnits<q16_16>).
constexpr std::uint64_t fast_phase_per_raw = FastQ::phase_per_raw(1.0 / 2048.0);
}  // namespace
CM0_OP cm0_op_fast_q16_add(std::uint32_t a, std::uint32_t b) { return r(FastQ::add(fq(a), fq(b))); }
CM0_OP cm0_op_fast_q16_mul_unit(std::uint32_t a, std::uint32_t b) {
  return r(FastQ::mul_unit(fq(a), fq(b)));
}
CM0_OP cm0_op_fast_q16_mul_unit_by_fine(std::uint32_t a, std::uint32_t b) {
  return r(FastQ::mul_unit_by_fine(fq(a), static_cast<FastQ::Variance>(static_cast<std::int32_t>(b)) << 8));
}
CM0_OP cm0_op_fast_q16_mul_gain(std::uint32_t a, std::uint32_t b) { return r(FastQ::mul_gain(fq(a), fq(b))); }
CM0_OP cm0_op_fast_q16_mul_gain_unit(std::uint32_t a, std::uint32_t b) {
  return r(FastQ::mul_gain_unit(fq(a), fq(b)));
}
CM0_OP cm0_op_fast_q16_mul_gain_fine(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::uint32_t>(FastQ::mul_gain_fine(fq(a), fq(b)));
}
CM0_OP cm0_op_fast_q16_release(std::uint32_t a, std::uint32_t b) {
  FastQ::Variance pending = static_cast<FastQ::Variance>(a) << 4;
  const auto q = FastQ::release(pending, static_cast<FastQ::Variance>(b));
  return r(q) ^ static_cast<std::uint32_t>(pending);
}
CM0_OP cm0_op_fast_q16_sin_cos(std::uint32_t a, std::uint32_t) {
  microkf::q16_16 s, c;
  FastQ::sin_cos(fq(a), fast_phase_per_raw, s, c);
  return r(s) ^ r(c);
}
CM0_OP cm0_op_fast_q16_gains(std::uint32_t a, std::uint32_t b) {
  microkf::q16_16 k0, k1;
  FastQ::gains(fq(a), fq(b), fq(a + (a >> 2) + 1), k0, k1);
  return r(k0) ^ r(k1);
}
CM0_OP cm0_op_fast_float_sin_cos(std::uint32_t a, std::uint32_t) {
  float s, c;
  FastF::sin_cos(as_float(a), 0, s, c);
  return as_bits(s) ^ as_bits(c);
}
CM0_OP cm0_op_isfinite(std::uint32_t a, std::uint32_t) { return std::isfinite(as_float(a)) ? 1u : 0u; }
#endif

#if MICROKF_CM0_HAVE_FIXED && __has_include(<microkf/scalar/eigen.hpp>)
// The cost of arithmetic on matrix elements in memory, as the library's kernels do it: one
// 2 x 2 product C = A B of Eigen matrices in RAM (8 multiplies, 4 additions, their loads and
// stores and Eigen's unrolled loop), against the same operations called one by one above. The
// matrices are filled from (a, b) first; cm0_op_*_mat2_fill does only that, and the harness's
// difference of the two is the product's own cost.
#include <microkf/scalar/eigen.hpp>
namespace {
template <class T>
struct Mat2 {
  Eigen::Matrix<T, 2, 2> a, b, c;
};
Mat2<microkf::q16_16> mat_q16;
Mat2<float> mat_float;
template <class T, class Make>
[[gnu::noinline]] void mat2_fill(Mat2<T>& m, std::uint32_t a, std::uint32_t b, Make make) {
  m.a(0, 0) = make(a);
  m.a(0, 1) = make(b);
  m.a(1, 0) = make(a ^ (b >> 3));
  m.a(1, 1) = make(b ^ (a >> 3));
  m.b(0, 0) = make(b ^ (a >> 5));
  m.b(0, 1) = make(a ^ (b >> 5));
  m.b(1, 0) = make(a ^ (b >> 7));
  m.b(1, 1) = make(b ^ (a >> 7));
}
template <class T>
[[gnu::noinline]] void mat2_product(Mat2<T>& m) {
  m.c.noalias() = m.a * m.b;
}
// Raw q16_16 words within +-8 (products stay in range); float values +-[0.5, 8).
microkf::q16_16 small_q16(std::uint32_t v) {
  return microkf::q16_16::from_raw(static_cast<std::int32_t>(v & 0x7FFFFu) - 0x40000);
}
float small_float(std::uint32_t v) {
  return as_float(0x3F000000u | (v & 0x017FFFFFu) | ((v & 1u) << 31));
}
}  // namespace
CM0_OP cm0_op_q16_mat2_fill(std::uint32_t a, std::uint32_t b) {
  mat2_fill(mat_q16, a, b, small_q16);
  return r(mat_q16.a(0, 0));
}
CM0_OP cm0_op_q16_mat2_product(std::uint32_t a, std::uint32_t b) {
  mat2_fill(mat_q16, a, b, small_q16);
  mat2_product(mat_q16);
  return r(mat_q16.c(0, 0));
}
CM0_OP cm0_op_float_mat2_fill(std::uint32_t a, std::uint32_t b) {
  mat2_fill(mat_float, a, b, small_float);
  return as_bits(mat_float.a(0, 0));
}
CM0_OP cm0_op_float_mat2_product(std::uint32_t a, std::uint32_t b) {
  mat2_fill(mat_float, a, b, small_float);
  mat2_product(mat_float);
  return as_bits(mat_float.c(0, 0));
}
#define MICROKF_CM0_HAVE_MAT2 1
#else
#define MICROKF_CM0_HAVE_MAT2 0
#endif

// The linker's --gc-sections would drop functions nothing calls: main() references this table.
using OpFunction = std::uint32_t (*)(std::uint32_t, std::uint32_t);
const OpFunction cm0_ops_keep[] = {
    cm0_op_nop,
    cm0_op_fadd,
    cm0_op_fsub,
    cm0_op_fmul,
    cm0_op_fdiv,
    cm0_op_fcmp,
    cm0_op_i2f,
    cm0_op_f2i,
    cm0_op_sqrtf,
    cm0_op_sinf,
    cm0_op_cosf,
    cm0_op_atan2f,
    cm0_op_dsquare_to_float,
    cm0_op_pi_over_to_float,
    cm0_op_d2f,
    cm0_op_f2l,
#if MICROKF_CM0_HAVE_FIXED
    cm0_op_q16_from_float,
    cm0_op_q16_from_double,
    cm0_op_q16_pi_over,
    cm0_op_q31_from_float,
    cm0_op_q31_inverse_power,
    cm0_op_q16_add,
    cm0_op_q16_mul,
    cm0_op_q16_div,
    cm0_op_q16_sqrt,
    cm0_op_q16_sin,
    cm0_op_q16_atan2,
    cm0_op_q16_reciprocal,
    cm0_op_q31_add,
    cm0_op_q31_mul,
    cm0_op_q31_div,
    cm0_op_q31_sqrt,
    cm0_op_q31_sin,
    cm0_op_q31_atan2,
#endif
#if MICROKF_CM0_HAVE_MAT2
    cm0_op_q16_mat2_fill,
    cm0_op_q16_mat2_product,
    cm0_op_float_mat2_fill,
    cm0_op_float_mat2_product,
#endif
#if MICROKF_CM0_HAVE_FAST
    cm0_op_fast_q16_add,
    cm0_op_fast_q16_mul_unit,
    cm0_op_fast_q16_mul_unit_by_fine,
    cm0_op_fast_q16_mul_gain,
    cm0_op_fast_q16_mul_gain_unit,
    cm0_op_fast_q16_mul_gain_fine,
    cm0_op_fast_q16_release,
    cm0_op_fast_q16_sin_cos,
    cm0_op_fast_q16_gains,
    cm0_op_fast_float_sin_cos,
    cm0_op_isfinite,
#endif
};

// Reached after the reset handler; the harness stops here and calls the operations itself.
int main() {
  __asm__ volatile("" : : "r"(cm0_ops_keep) : "memory");
  for (;;) {
    __asm__ volatile("wfi");
  }
}
