// Correctly rounded integer square root of a 64-bit word, without multiply or divide.
//
// Digit-by-digit (restoring) method, two bits of the operand per step: it needs only 64-bit
// shifts by constants, compares and subtracts, which ARMv6-M does inline, so one algorithm
// serves every target and gives the same bits everywhere.
#pragma once

#include <cstdint>

namespace microkf {
namespace detail {

/// round(sqrt(n)) for n < 2^63. Ties cannot occur: (r + 1/2)^2 = r^2 + r + 1/4 is never an integer.
constexpr std::uint64_t isqrt64_rounded(std::uint64_t n) noexcept {
  std::uint64_t remainder = n;
  std::uint64_t root = 0;
  std::uint64_t bit = std::uint64_t{1} << 62;
  while (bit > remainder) bit >>= 2;
  while (bit != 0) {
    if (remainder >= root + bit) {
      remainder -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  // Now root = floor(sqrt(n)) and remainder = n - root^2. Round up when n > root^2 + root,
  // i.e. when n lies above (root + 1/2)^2.
  return remainder > root ? root + 1 : root;
}

} // namespace detail
} // namespace microkf
