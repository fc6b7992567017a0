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
CM0_OP cm0_op_q31_add(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) + q<q1_31>(b)); }
CM0_OP cm0_op_q31_mul(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) * q<q1_31>(b)); }
CM0_OP cm0_op_q31_div(std::uint32_t a, std::uint32_t b) { return r(q<q1_31>(a) / q<q1_31>(b)); }
CM0_OP cm0_op_q31_sqrt(std::uint32_t a, std::uint32_t) { return r(sqrt(q<q1_31>(a))); }
CM0_OP cm0_op_q31_sin(std::uint32_t a, std::uint32_t) { return r(sin(q<q1_31>(a))); }
CM0_OP cm0_op_q31_atan2(std::uint32_t a, std::uint32_t b) {
  return r(atan2(q<q1_31>(a), q<q1_31>(b)));
}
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
#if MICROKF_CM0_HAVE_FIXED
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
};

// Reached after the reset handler; the harness stops here and calls the operations itself.
int main() {
  __asm__ volatile("" : : "r"(cm0_ops_keep) : "memory");
  for (;;) {
    __asm__ volatile("wfi");
  }
}
