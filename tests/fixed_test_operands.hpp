// Operands for the fixed-point tests: a deterministic random stream and the boundary words.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace microkf_test {

/// SplitMix64 (Steele, Lea, Flood 2014): fast, full-period, deterministic across platforms.
class SplitMix64 {
public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
  }
  /// A raw word: half the draws uniform over all of int32 (mostly large values), half with a
  /// random number of leading bits cleared and a random sign, so that every magnitude from 1
  /// to 2^31 is well represented (products and quotients that do not saturate, tiny divisors).
  std::int32_t raw() {
    const std::uint64_t r = next();
    const auto word = static_cast<std::uint32_t>(r);
    if (r & (std::uint64_t{1} << 32)) return static_cast<std::int32_t>(word);
    const unsigned shift = static_cast<unsigned>((r >> 33) % 32u);
    const std::uint32_t magnitude = (word & 0x7FFFFFFFu) >> shift;
    const bool negative = (r >> 40) & 1u;
    return negative ? -static_cast<std::int32_t>(magnitude) : static_cast<std::int32_t>(magnitude);
  }
  std::uint32_t word() { return static_cast<std::uint32_t>(next()); }

private:
  std::uint64_t state_;
};

/// Raw words at the edges of every kernel for a format with F fraction bits: the range ends,
/// zero and one ulp, +-1, +-1/2, the 16-bit halves where partial products carry, and the
/// square roots of the range (where products start to saturate).
inline std::vector<std::int32_t> boundary_raws(int frac_bits) {
  const std::int64_t one = std::int64_t{1} << frac_bits;
  std::vector<std::int64_t> v = {INT32_MIN, INT32_MIN + 1, INT32_MIN + 2, INT32_MAX - 1, INT32_MAX,
                                 0,         1,            2,            3,             0x7FFF,
                                 0x8000,    0xFFFF,       0x10000,      0x10001,       0x7FFF0000,
                                 0x7FFFFFFE, 0x40000000,  0x3FFFFFFF,   0x00FFFFFF,    0x01000000,
                                 one - 1,   one,          one + 1,      one / 2,       one / 2 + 1,
                                 one / 2 - 1, 2 * one,    3 * one};
  // sqrt(2^31 * 2^F): the largest operand whose square still fits.
  const std::int64_t limit = std::int64_t{1} << (31 + frac_bits);
  auto s = static_cast<std::int64_t>(std::sqrt(static_cast<double>(limit)));
  while (s * s > limit) --s;
  while ((s + 1) * (s + 1) <= limit) ++s;
  for (std::int64_t d = -1; d <= 2; ++d) v.push_back(s + d);
  std::vector<std::int32_t> out;
  for (std::int64_t x : v) {
    if (x > INT32_MAX || x < INT32_MIN) continue;
    out.push_back(static_cast<std::int32_t>(x));
    if (x != INT32_MIN && -x <= INT32_MAX) out.push_back(static_cast<std::int32_t>(-x));
  }
  return out;
}

} // namespace microkf_test
