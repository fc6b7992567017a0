// check_representability<T>(model, x0, P0): what a fixed-point format keeps of a linear model,
// before anything runs (docs/fixed_point.md, "Before a run: the representability check").
//
//   const auto report = microkf::check_representability<microkf::q16_16>(model, x0, P0);
//   for (int i = 0; i < report.count; ++i) { const auto& e = report.entries[i]; ... }
//   if (!report.ok(/*scaled=*/true)) { /* even the scaled filter cannot hold the model */ }
//
// Every non-zero entry of F, B, Q, H, R, P0 and x0 is judged twice:
//   - as the plain filter would store it (unit 1: KalmanFilter<T, ...> on the physical
//     matrices), and
//   - in the units Scaled<KalmanFilter<T, ...>> chooses for this model and prior at set-up.
// A verdict says whether the stored word keeps the value (exact, or rounded with at least
// min_bits significant bits), keeps fewer bits than that, rounds to zero, or does not fit. In
// the scaled filter, process noise below the resolution is accumulated exactly (its verdict is
// `accumulated`, not a loss). Set-up code: it converts from double.
#pragma once

#include "microkf/linear_model.hpp"
#include "microkf/scaled_kalman_filter.hpp"
#include "microkf/scaling/detail/power_of_two.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace microkf {

enum class Representation : std::uint8_t {
  exact,           ///< the word is the value
  rounded,         ///< rounded, with at least min_bits significant bits
  few_bits,        ///< rounded, with fewer than min_bits significant bits left
  rounds_to_zero,  ///< below half an ulp: stored as 0
  accumulated,     ///< process noise below the resolution, accumulated exactly (scaled only)
  does_not_fit,    ///< beyond the range (saturates)
};

constexpr const char* to_string(Representation r) noexcept {
  switch (r) {
    case Representation::exact: return "exact";
    case Representation::rounded: return "rounded";
    case Representation::few_bits: return "few_bits";
    case Representation::rounds_to_zero: return "rounds_to_zero";
    case Representation::accumulated: return "accumulated";
    case Representation::does_not_fit: return "does_not_fit";
  }
  return "?";
}

/// One entry of the model and how the format stores it.
struct RepresentabilityEntry {
  char matrix = '?';     ///< 'F', 'B', 'Q', 'H', 'R', 'P' (P0) or 'x' (x0)
  std::uint8_t row = 0, col = 0;
  double value = 0.0;    ///< the physical value
  Representation plain = Representation::exact;   ///< unit 1
  int plain_bits = 0;    ///< significant bits of the plain word
  Representation scaled = Representation::exact;  ///< the scaled filter's units at set-up
  int scaled_bits = 0;
  int unit_exponent = 0;  ///< the scaled word is value 2^-unit_exponent
};

template <int N, int M, int Nu>
struct RepresentabilityReport {
  static constexpr int capacity = 3 * N * N + N * Nu + M * N + M * M + N;
  RepresentabilityEntry entries[capacity] = {};
  int count = 0;   ///< entries in use (the non-zero ones)
  int min_bits = 0;
  Status scaled_status = Status::ok;  ///< what constructing the scaled filter reported

  /// No entry lost (few_bits, rounds_to_zero or does_not_fit) in the plain, or the scaled,
  /// representation.
  bool ok(bool scaled) const noexcept {
    if (scaled && scaled_status != Status::ok) return false;
    for (int i = 0; i < count; ++i) {
      const Representation r = scaled ? entries[i].scaled : entries[i].plain;
      if (r == Representation::few_bits || r == Representation::rounds_to_zero ||
          r == Representation::does_not_fit) {
        return false;
      }
    }
    return true;
  }
  /// Entries whose verdict in the chosen representation is `r`.
  int count_of(Representation r, bool scaled) const noexcept {
    int n = 0;
    for (int i = 0; i < count; ++i) n += (scaled ? entries[i].scaled : entries[i].plain) == r;
    return n;
  }
};

namespace detail {

/// How value 2^-unit is stored in a format with FracBits fraction bits.
/// plain: as Fixed(double) stores it, where a value one ulp beyond the positive bound (1 in
/// Q1.31) saturates; the scaled filter stores that value as the bound instead (31 bits).
template <int FracBits>
inline Representation judge_word(double value, int unit, int min_bits, bool noise, bool plain,
                                 int& bits) {
  const Normalised n = Normalised::from_double(value);
  const RawResult w = n.to_raw<FracBits>(unit);
  bits = bit_length(magnitude32(w.raw));
  if (w.saturated) return Representation::does_not_fit;
  if (plain && std::ldexp(value, FracBits - unit) >= 2147483647.5) return Representation::does_not_fit;
  if (w.raw == 0) return noise ? Representation::accumulated : Representation::rounds_to_zero;
  const double back = std::ldexp(static_cast<double>(w.raw), unit - FracBits);
  // The value one ulp beyond the positive bound (1 in Q1.31) is stored as the bound: 31 bits.
  if (back == value) return Representation::exact;
  if (bits < min_bits) return noise ? Representation::accumulated : Representation::few_bits;
  return Representation::rounded;
}

} // namespace detail

/// The check of the header comment. min_bits: fewer significant bits than this is a loss
/// (default 12: a relative rounding of at most 2^-12).
template <class T, int N, int M, int Nu>
RepresentabilityReport<N, M, Nu> check_representability(const LinearModel<N, M, Nu>& model,
                                                        const Eigen::Matrix<double, N, 1>& x0,
                                                        const Eigen::Matrix<double, N, N>& P0,
                                                        int min_bits = 12) noexcept {
  static_assert(detail::is_fixed_word_v<T>, "the check is about a fixed-point format (q16_16, q1_31)");
  constexpr int FB = T::frac_bits;
  RepresentabilityReport<N, M, Nu> report;
  report.min_bits = min_bits;
  const Scaled<KalmanFilter<T, N, M, Nu>> scaled(model, x0, P0);
  report.scaled_status = scaled.status();
  const int c = scaled.covariance_exponent();
  auto e = [&](int i) { return scaled.state_exponent(i); };
  auto f = [&](int k) { return scaled.measurement_exponent(k); };
  auto g = [&](int l) { return scaled.input_exponent(l); };
  auto add = [&](char matrix, int row, int col, double value, int unit, bool noise) {
    if (value == 0.0 || !std::isfinite(value)) return;
    RepresentabilityEntry& en = report.entries[report.count++];
    en.matrix = matrix;
    en.row = static_cast<std::uint8_t>(row);
    en.col = static_cast<std::uint8_t>(col);
    en.value = value;
    en.plain = detail::judge_word<FB>(value, 0, min_bits, false, true, en.plain_bits);
    en.unit_exponent = unit;
    en.scaled = detail::judge_word<FB>(value, unit, min_bits, noise, false, en.scaled_bits);
  };
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) add('F', i, j, model.F(i, j), e(i) - e(j), false);
  }
  for (int i = 0; i < N; ++i) {
    for (int l = 0; l < Nu; ++l) add('B', i, l, model.B(i, l), e(i) - g(l), false);
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) add('Q', i, j, model.Q(i, j), e(i) + e(j) - c, true);
  }
  for (int k = 0; k < M; ++k) {
    for (int j = 0; j < N; ++j) add('H', k, j, model.H(k, j), f(k) - e(j), false);
  }
  for (int k = 0; k < M; ++k) {
    for (int l = 0; l < M; ++l) add('R', k, l, model.R(k, l), f(k) + f(l) - c, false);
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) add('P', i, j, P0(i, j), e(i) + e(j) - c, false);
  }
  for (int i = 0; i < N; ++i) add('x', i, 0, x0(i), e(i), false);
  return report;
}

} // namespace microkf
