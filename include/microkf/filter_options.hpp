// Run-time options shared by the KF, EKF, UKF and steady-state filter.
//
// Options are a plain struct (no templates, no virtuals) so one options value can be handed to
// any filter; each filter documents which fields it honours.
#pragma once

#include <cstdint>

namespace microkf {

/// How the posterior covariance is formed from the prior P, the gain K and R.
enum class CovarianceForm : std::uint8_t {
  /// P+ = (I - K H) P (I - K H)^T + K R K^T (Bucy & Joseph; Simon, "Optimal State Estimation",
  /// eq. 5.19). Positive semi-definite for any K in exact arithmetic, so an error in K does not
  /// make P indefinite. The filters evaluate its algebraic expansion P + W K^T - K U^T, whose
  /// subtraction can still cancel when R << H P H^T: a step that would store a negative
  /// variance returns Status::not_positive_definite instead. Default.
  joseph,
  /// P+ = (I - K H) P (Simon eq. 5.19, the "short" form). Cheaper; exact only for the optimal
  /// gain, and round-off can make P lose symmetry and definiteness.
  short_form,
};

struct FilterOptions {
  CovarianceForm covariance_form = CovarianceForm::joseph;

  /// Exploit and enforce the symmetry of P: every covariance result (predict and update) is
  /// computed on its lower triangle and mirrored, so P stays exactly symmetric and the
  /// covariance products cost about half. Only the lower triangles of P, Q and R are read.
  /// On by default for every scalar type (it is both faster and, on fixed point, the guard
  /// against asymmetric truncation slowly making P indefinite). Off evaluates the textbook
  /// products in full in FilterPy's association ((F P) F^T, ((I-KH) P) (I-KH)^T) for
  /// reproducing a reference to the last bits; P then drifts from symmetry by round-off.
  bool symmetrize = true;

  /// Process the rows of a measurement one at a time (Simon, sec. 6.1) when R is diagonal:
  /// one division per row and no matrix factorisation. An R with a non-zero off-diagonal
  /// falls back to the batch update. M = 1 always takes the scalar path.
  bool sequential_update = false;

  /// Chi-square innovation gate: an update whose NIS = y^T S^-1 y exceeds this threshold is
  /// not applied (Status::rejected_by_gate). 0 (default) disables the gate. The threshold is
  /// the chi-square quantile for M degrees of freedom, e.g. chi_square_999[M] from
  /// microkf/detail/chi_square_gate.hpp. On q1_31 the NIS saturates at 1 (the format's range),
  /// so only thresholds below 1 are meaningful there.
  double gate_threshold = 0.0;

  /// Compute UpdateResult::log_likelihood (one logarithm per update, floating types only).
  /// Off by default: on a 2-state filter the logarithm costs as much as the rest of the step.
  bool compute_log_likelihood = false;
};

} // namespace microkf
