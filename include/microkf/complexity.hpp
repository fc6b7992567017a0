// Exact operation counts of every filter step, as closed-form polynomials in n, m and p.
//
// n = states, m = measurement rows, p = inputs (p = 0: no input). Each function returns what the
// filter code in this library executes, counted by microkf::Counted<T> and checked equal in
// tests/test_complexity_*.cpp over a sweep of (n, m, p). The derivation of every formula from the
// code is in docs/complexity.md.
//
// Convention (Valade et al., Sensors 2017, sec. 4): an (a x b)(b x c) product costs abc
// multiplications and a(b-1)c additions; subtractions count as additions. The user's model
// functions (f, h and their Jacobians) are not counted as arithmetic: they are reported as call
// counts, since only the user knows what they cost.
//
// constexpr, no heap, no iostream: usable in firmware (e.g. static_assert a budget).
#pragma once

#include <cstdint>

namespace microkf {
namespace complexity {

/// Signed, so that formulas read as written (a(b-1)c) and differences of counts are meaningful.
using count_t = std::int64_t;

/// Arithmetic operations of one step, by class.
struct Ops {
  count_t adds = 0;   ///< additions and subtractions
  count_t muls = 0;   ///< multiplications
  count_t divs = 0;   ///< divisions
  count_t sqrts = 0;  ///< square roots

  /// The paper's FLOP total: every class at weight one.
  constexpr count_t total() const noexcept { return adds + muls + divs + sqrts; }

  constexpr Ops& operator+=(const Ops& o) noexcept {
    adds += o.adds;
    muls += o.muls;
    divs += o.divs;
    sqrts += o.sqrts;
    return *this;
  }
  friend constexpr Ops operator+(Ops a, const Ops& b) noexcept { return a += b; }
  friend constexpr Ops operator*(count_t k, const Ops& a) noexcept {
    return Ops{k * a.adds, k * a.muls, k * a.divs, k * a.sqrts};
  }
  friend constexpr bool operator==(const Ops& a, const Ops& b) noexcept {
    return a.adds == b.adds && a.muls == b.muls && a.divs == b.divs && a.sqrts == b.sqrts;
  }
  friend constexpr bool operator!=(const Ops& a, const Ops& b) noexcept { return !(a == b); }
};

/// Calls of the user's model functions in one step.
struct Calls {
  count_t f = 0;           ///< process model x' = f(x, u, dt)
  count_t f_jacobian = 0;  ///< its Jacobian df/dx (EKF)
  count_t q = 0;           ///< process noise Q(dt)
  count_t h = 0;           ///< measurement model h(x)
  count_t h_jacobian = 0;  ///< its Jacobian dh/dx (EKF)
  count_t r = 0;           ///< measurement noise R

  constexpr Calls& operator+=(const Calls& o) noexcept {
    f += o.f;
    f_jacobian += o.f_jacobian;
    q += o.q;
    h += o.h;
    h_jacobian += o.h_jacobian;
    r += o.r;
    return *this;
  }
  friend constexpr Calls operator+(Calls a, const Calls& b) noexcept { return a += b; }
  friend constexpr bool operator==(const Calls& a, const Calls& b) noexcept {
    return a.f == b.f && a.f_jacobian == b.f_jacobian && a.q == b.q && a.h == b.h &&
           a.h_jacobian == b.h_jacobian && a.r == b.r;
  }
};

// ---------------------------------------------------------------------------------------------
// Building blocks (paper's convention).

/// (a x b)(b x c): abc multiplications, a(b-1)c additions; nothing when b = 0.
constexpr Ops product(count_t a, count_t b, count_t c) noexcept {
  return b == 0 ? Ops{} : Ops{a * (b - 1) * c, a * b * c, 0, 0};
}

/// Only the lower triangle (diagonal included) of an (a x b)(b x a) product whose result is
/// known to be symmetric: a(a+1)/2 dot products of length b.
constexpr Ops lower_product(count_t a, count_t b) noexcept {
  return b == 0 ? Ops{} : Ops{a * (a + 1) / 2 * (b - 1), a * (a + 1) / 2 * b, 0, 0};
}

/// Element-wise sum or difference of two a x b matrices.
constexpr Ops sum(count_t a, count_t b) noexcept { return Ops{a * b, 0, 0, 0}; }

/// Lower triangle (diagonal included) of the sum of two symmetric a x a matrices.
constexpr Ops lower_sum(count_t a) noexcept { return Ops{a * (a + 1) / 2, 0, 0, 0}; }

// ---------------------------------------------------------------------------------------------
// What an Eigen 3.4 product expression `lhs * rhs` (fixed sizes, a non-vectorisable scalar such
// as Counted<T> or a scalar on a core without SIMD) actually executes. Eigen picks the
// evaluation from the size categories of rows a, depth b and columns c (1; "small" below
// EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD = 8; "large" from 8 on; GeneralProduct.h):
//  - coefficient-based (lazy) products: exactly the paper's abc mul and a(b-1)c add;
//  - matrix-vector (GEMV, a >= 8 and b >= 8, c = 1): each of the a results accumulates b
//    multiply-adds from zero and is then scaled by alpha = 1 and added to the destination,
//    a(b+1) add and a(b+1) mul, plus 2 mul to combine alpha with the operands' scalar factors;
//  - matrix-matrix (GEMM, two "large" categories or a large depth): unless a + b + c < 20
//    (then lazy, plus 1 mul for the scalar factors), the blocked kernel does the same
//    accumulate-from-zero and alpha scaling per result (abc + ac of each, + 2 mul), and its
//    one-row remainder kernel (odd a) adds 4 floor(c/4) additions more.
// Measured with Counted<double>; the tests check every product the filters use.
enum class Assign : std::uint8_t { construct, add, subtract };  ///< dst = / += / -= (noalias)

namespace eigen_detail {
enum class Category : std::uint8_t { one, small, large };
constexpr Category category(count_t s) noexcept {
  return s == 1 ? Category::one : (s >= 8 ? Category::large : Category::small);
}
enum class Kind : std::uint8_t { lazy, gemv, gemm };
constexpr Kind kind(count_t a, count_t b, count_t c) noexcept {
  const Category r = category(a), k = category(c), d = category(b);
  using G = Category;
  if (d == G::one || (r == G::one && k == G::one)) return Kind::lazy;  // outer / inner products
  if (k == G::one) return (r == G::large && d == G::large) ? Kind::gemv : Kind::lazy;
  if (r == G::one) return (k == G::large && d == G::large) ? Kind::gemv : Kind::lazy;
  if (d == G::large) return Kind::gemm;
  if (r == G::large && k == G::large) return Kind::gemm;
  return Kind::lazy;
}
} // namespace eigen_detail

constexpr Ops eigen_product(count_t a, count_t b, count_t c,
                            Assign assign = Assign::construct) noexcept {
  using eigen_detail::Kind;
  const Ops update = assign == Assign::construct ? Ops{} : Ops{a * c, 0, 0, 0};
  switch (eigen_detail::kind(a, b, c)) {
    case Kind::lazy: return product(a, b, c) + update;
    case Kind::gemv: {
      const count_t outputs = c == 1 ? a : c;
      return Ops{outputs * (b + 1), outputs * (b + 1) + 2, 0, 0};
    }
    case Kind::gemm:
      if (a + b + c < 20) return product(a, b, c) + update + Ops{0, 1, 0, 0};
      return Ops{a * b * c + a * c + (a % 2 == 1 ? 4 * (c / 4) : 0), a * b * c + a * c + 2, 0, 0};
  }
  return Ops{};
}


// ---------------------------------------------------------------------------------------------
// Step costs, split into the sub-steps a reader wants to see.

/// Which code paths a scalar takes; the counts differ.
///  - floating: a floating-point type the library does not treat as IEEE-vectorisable, i.e.
///    Counted<double> (what the tests count): covariance kernels as triangle loops, finiteness
///    tests free (a classification per value).
///  - ieee: float and double themselves (detail::vectorised_products_v): the covariance kernels
///    (and S) are full Eigen products whose lower triangle is stored mirrored, and every
///    finiteness test is a reduction sum(v * 0) (one multiplication per value, one addition per
///    value but one); a step's result is tested on x and P's lower triangle.
///    On a core without SIMD (the Cortex-M0+, EIGEN_DONT_VECTORIZE) this is what a float filter
///    executes. Derived from the code; Counted cannot take this path, so it is not counted.
///  - fixed: q16_16, q1_31: triangle loops, and a division by a pivot is a division per value
///    instead of one reciprocal and a multiplication per value (detail::PivotDivider).
enum class Arithmetic : std::uint8_t { floating, ieee, fixed };

/// A product as the filter kernels form it (detail::kernel_product): on IEEE types Eigen's
/// coefficient-based product at every size, i.e. the paper's count (plus a c for += / -=);
/// elsewhere operator*, as eigen_product models it.
constexpr Ops kernel_product(count_t a, count_t b, count_t c, Assign assign,
                             Arithmetic arithmetic) noexcept {
  if (arithmetic != Arithmetic::ieee) return eigen_product(a, b, c, assign);
  return product(a, b, c) + (assign == Assign::construct ? Ops{} : Ops{a * c, 0, 0, 0});
}

/// Measurement update of the KF and EKF: FilterOptions::covariance_form and
/// FilterOptions::sequential_update (with a diagonal R). With symmetrisation on (the default), an
/// m = 1 update always takes the sequential path.
enum class UpdateForm : std::uint8_t {
  joseph,             ///< batch, (I-KH) P (I-KH)^T + K R K^T (the default)
  short_form,         ///< batch, (I-KH) P
  sequential_joseph,  ///< one scalar row at a time, Joseph form per row
  sequential_short,   ///< one scalar row at a time, short form per row
};

struct PredictCost {
  Ops sigma_points;  ///< UKF: Cholesky of (n+lambda) P and the 2n+1 points
  Ops state;         ///< x = F x (+ B u), or the unscented mean
  Ops covariance;    ///< P = F P F^T + Q, or the unscented covariance
  Ops checks;        ///< finiteness reductions (Arithmetic::ieee only)
  Calls calls;
  constexpr Ops total() const noexcept { return sigma_points + state + covariance + checks; }
};

struct UpdateCost {
  Ops sigma_points;           ///< UKF/hybrid: points drawn from (x, P) for the update
  Ops innovation;             ///< y = z - H x (or z - h(x), z - unscented mean)
  Ops innovation_covariance;  ///< S = H P H^T + R (or its unscented analogue) and its factor
  Ops gain;                   ///< K
  Ops state_correction;       ///< x = x + K y
  Ops covariance_correction;  ///< P correction
  Ops statistics;             ///< NIS y^T S^-1 y (and what the gate needs)
  Ops checks;                 ///< finiteness reductions (Arithmetic::ieee only)
  Calls calls;
  constexpr Ops total() const noexcept {
    return sigma_points + innovation + innovation_covariance + gain + state_correction +
           covariance_correction + statistics + checks;
  }
};

struct StepCost {
  PredictCost predict;
  UpdateCost update;
  constexpr Ops total() const noexcept { return predict.total() + update.total(); }
  constexpr Calls calls() const noexcept { return predict.calls + update.calls; }
};

/// The filters the benchmark compares.
enum class Filter : std::uint8_t {
  kf,             ///< KalmanFilter, Joseph update (default options)
  kf_short,       ///< KalmanFilter, short-form update
  kf_sequential,  ///< KalmanFilter, sequential scalar rows
  steady_state,   ///< constant-gain filter
  ekf,            ///< ExtendedKalmanFilter with model f, h (Joseph update)
  ukf,            ///< UnscentedKalmanFilter, unscented predict and update
  hybrid,         ///< linear predict, unscented update
};

inline constexpr Filter all_filters[] = {Filter::kf,           Filter::kf_short, Filter::kf_sequential,
                                         Filter::steady_state, Filter::ekf,      Filter::ukf,
                                         Filter::hybrid};

constexpr const char* to_string(Filter f) noexcept {
  switch (f) {
    case Filter::kf: return "kf";
    case Filter::kf_short: return "kf_short";
    case Filter::kf_sequential: return "kf_sequential";
    case Filter::steady_state: return "steady_state";
    case Filter::ekf: return "ekf";
    case Filter::ukf: return "ukf";
    case Filter::hybrid: return "hybrid";
  }
  return "?";
}


// ---------------------------------------------------------------------------------------------
// Kernels, one function per routine in microkf/detail (same names), counted as the code runs.
namespace kernel {

constexpr count_t tri(count_t a) noexcept { return a * (a + 1) / 2; }      // entries of a triangle
constexpr count_t tri_strict(count_t a) noexcept { return a * (a - 1) / 2; }
constexpr count_t tetra(count_t a) noexcept { return a * (a - 1) * (a - 2) / 6; }

/// PivotDivider over `values` values sharing one pivot: floating, one reciprocal 1/d then a
/// multiply per value; fixed, a division per value.
constexpr Ops divide_by_pivot(count_t values, Arithmetic a) noexcept {
  return a == Arithmetic::fixed ? Ops{0, 0, values, 0} : Ops{0, values, 1, 0};
}

/// Ldlt::compute on m x m (detail/ldlt.hpp). Column j: j products L_jk D_k, the pivot
/// D_j = A_jj - sum_k L_jk (L_jk D_k) (j mul + j sub), then m-1-j entries of j mul + j sub each,
/// divided by the pivot.
constexpr Ops ldlt_compute(count_t m, Arithmetic a) noexcept {
  Ops o{tri_strict(m) + tetra(m), 2 * tri_strict(m) + tetra(m), 0, 0};
  // m pivots, each divides the m-1-j entries below it: tri_strict(m) values in all.
  if (a == Arithmetic::fixed) return o + Ops{0, 0, tri_strict(m), 0};
  return o + Ops{0, tri_strict(m), m, 0};
}

/// Ldlt::forward_in_place on `cols` columns: unit lower triangular, m(m-1)/2 mul + sub each.
constexpr Ops ldlt_forward(count_t m, count_t cols) noexcept {
  return Ops{cols * tri_strict(m), cols * tri_strict(m), 0, 0};
}

/// Ldlt::solve_in_place on `cols` columns: forward, divide by the pivots, backward. Floating:
/// the factor's reciprocals, a multiply per value; fixed: a division per value.
constexpr Ops ldlt_solve(count_t m, count_t cols, Arithmetic a) noexcept {
  const Ops pivots = a == Arithmetic::fixed ? Ops{0, 0, m * cols, 0} : Ops{0, m * cols, 0, 0};
  return ldlt_forward(m, cols) + pivots + ldlt_forward(m, cols);
}

/// Ldlt::quadratic_form: w = L^-1 y, then sum_i w_i (w_i / D_i) from T(0) with the factor's
/// pivot dividers (detail::nis_term): floating, two multiplies per term (the reciprocals were
/// computed by Ldlt::compute); fixed, a division and a multiply (in either of its two orders).
constexpr Ops ldlt_quadratic_form(count_t m, Arithmetic a) noexcept {
  return ldlt_forward(m, 1) + (a == Arithmetic::fixed ? Ops{m, m, m, 0} : Ops{m, 2 * m, 0, 0});
}

/// propagate_covariance (detail/covariance_kernels.hpp): FP = F P (an Eigen product), then the
/// lower triangle of (FP) F^T + Q as Q_ij + sum_k FP_ik F_jk (n mul + n add per entry).
/// IEEE types: the full product (FP) F^T, then + Q, then the mirror.
constexpr Ops propagate_covariance(count_t n, Arithmetic a = Arithmetic::floating) noexcept {
  if (a == Arithmetic::ieee) return product(n, n, n) + product(n, n, n) + sum(n, n);
  return eigen_product(n, n, n) + Ops{tri(n) * n, tri(n) * n, 0, 0};
}

/// detail::all_finite on `values` coefficients (or on two matrices together, `values` in all):
/// free on wrappers and fixed point; on IEEE types the reduction sum(v * 0).
constexpr Ops finiteness(count_t values, Arithmetic a, count_t matrices = 1) noexcept {
  if (a != Arithmetic::ieee || values == 0) return Ops{};
  return Ops{values - matrices + (matrices - 1), values, 0, 0};
}

/// update_covariance, symmetric evaluation. Joseph: W = K S - U (n m entries of m mul + m add
/// from -U), then per lower entry P_ij + sum_c (W_ic K_jc - K_ic U_jc): 2m mul + 2m add.
/// Short: per lower entry P_ij - sum_c K_ic U_jc: m mul + m sub.
constexpr Ops update_covariance_symmetric(count_t n, count_t m, bool joseph,
                                          Arithmetic a = Arithmetic::floating) noexcept {
  if (a == Arithmetic::ieee) {
    // out = P; [W = -U; W += K S; out += W K^T;] out -= K U^T; mirror.
    const Ops correction = kernel_product(n, m, n, Assign::subtract, a);
    if (!joseph) return correction;
    return kernel_product(n, m, m, Assign::add, a) + kernel_product(n, m, n, Assign::add, a) +
           correction;
  }
  if (joseph) return Ops{n * m * m, n * m * m, 0, 0} + Ops{2 * m * tri(n), 2 * m * tri(n), 0, 0};
  return Ops{m * tri(n), m * tri(n), 0, 0};
}

/// update_covariance_row (one sequential row). Joseph: w = k s - u (n mul + n sub), then per
/// lower entry P_ij + w_i k_j - k_i u_j (2 mul + 2 add). Short: P_ij - k_i u_j.
constexpr Ops update_covariance_row(count_t n, bool joseph,
                                    Arithmetic a = Arithmetic::floating) noexcept {
  if (a == Arithmetic::ieee) {
    // [w = -u; w += k * s; P += w k^T;] P -= k u^T (outer products); mirror.
    const Ops correction = eigen_product(n, 1, n, Assign::subtract);
    if (!joseph) return correction;
    return Ops{n, n, 0, 0} + eigen_product(n, 1, n, Assign::add) + correction;
  }
  if (joseph) return Ops{n, n, 0, 0} + Ops{2 * tri(n), 2 * tri(n), 0, 0};
  return Ops{tri(n), tri(n), 0, 0};
}

} // namespace kernel


// ---------------------------------------------------------------------------------------------
// Linear update (detail/linear_update.hpp), shared by the KF and the EKF. The innovation y is
// formed by the caller; `innovation` here holds only what the update itself adds to it.

/// batch_update, symmetric evaluation (m >= 2, or sequential not chosen).
constexpr UpdateCost batch_update(count_t n, count_t m, bool joseph, Arithmetic a) noexcept {
  UpdateCost c;
  // U = P H^T (Eigen product), lower triangle of S = R + H U (IEEE: the full product H U,
  // then + R), S = L D L^T.
  const Ops s = a == Arithmetic::ieee ? product(m, n, m) + sum(m, m)
                                      : Ops{kernel::tri(m) * n, kernel::tri(m) * n, 0, 0};
  c.innovation_covariance =
      kernel_product(n, n, m, Assign::construct, a) + s + kernel::ldlt_compute(m, a);
  c.statistics = kernel::ldlt_quadratic_form(m, a);            // NIS = y^T S^-1 y
  c.gain = kernel::ldlt_solve(m, n, a);                     // K S = U, on n rows
  c.state_correction = kernel_product(n, m, 1, Assign::add, a);  // x += K y
  c.covariance_correction = kernel::update_covariance_symmetric(n, m, joseph, a);
  // all_finite_lower(x+, P+) in linear_update.
  c.checks = kernel::finiteness(n + kernel::tri(n), a, 2);
  return c;
}

/// sequential_update: per row, u = P h_r^T (from 0), s = R_rr + h_r u, the cross terms
/// C_jr = h_j u (j > r) that rebuild S, y'_r = y_r - h_r dx, k = u / s, NIS += y'_r (y'_r / s),
/// dx += k y'_r, one rank-one covariance row update; then S from C and the pivots, x + dx.
constexpr UpdateCost sequential_update(count_t n, count_t m, bool joseph, Arithmetic a) noexcept {
  using kernel::tri_strict;
  const bool fixed = a == Arithmetic::fixed;
  UpdateCost c;
  c.innovation = Ops{m * n, m * n, 0, 0};  // y'_r = y_r - h_r dx
  // s_r = R_rr + h_r u (n mul + n add), C_jr = 0 + h_j u (n mul + n add), and the batch S:
  // S_jk = C_jk + sum_{i<k} C_ji (C_ki / s_i), (m^3 - m)/6 terms, divided by the rows' pivot
  // dividers (floating: a multiply by the row's reciprocal; fixed: a division).
  const count_t terms = (m * m * m - m) / 6;
  c.innovation_covariance = Ops{m * n, m * n, 0, 0} + Ops{tri_strict(m) * n, tri_strict(m) * n, 0, 0} +
                            (fixed ? Ops{terms, terms, terms, 0} : Ops{terms, 2 * terms, 0, 0});
  // u = P h^T from T(0) (n^2 mul + n^2 add per row) and k = u / s.
  c.gain = m * Ops{n * n, n * n, 0, 0} + m * kernel::divide_by_pivot(n, a);
  c.statistics = fixed ? Ops{m, m, m, 0} : Ops{m, 2 * m, 0, 0};  // NIS += y' * div(y')
  c.state_correction = Ops{m * n, m * n, 0, 0} + sum(n, 1);      // dx += k y', then x + dx
  c.covariance_correction = m * kernel::update_covariance_row(n, joseph, a);
  c.checks = kernel::finiteness(n + kernel::tri(n), a, 2);  // all_finite_lower(x+, P+)
  if (a == Arithmetic::ieee) {
    // Row products as Eigen expressions: u = P h^T (a product), C_jr = h_j . u and
    // y'_r -= h_r . dx as dot products (n-1 additions each), the latter skipped for row 0.
    c.innovation = Ops{(m - 1) * n, (m - 1) * n, 0, 0};
    c.gain = m * product(n, n, 1) + m * kernel::divide_by_pivot(n, a);
    c.innovation_covariance += Ops{-tri_strict(m), 0, 0, 0};
  }
  return c;
}

/// What FilterOptions selects: sequential for m = 1 (symmetric kernels) or when asked.
constexpr UpdateCost linear_update(count_t n, count_t m, UpdateForm form, Arithmetic a) noexcept {
  const bool joseph = form == UpdateForm::joseph || form == UpdateForm::sequential_joseph;
  const bool sequential =
      m == 1 || form == UpdateForm::sequential_joseph || form == UpdateForm::sequential_short;
  return sequential ? sequential_update(n, m, joseph, a) : batch_update(n, m, joseph, a);
}

// ---------------------------------------------------------------------------------------------
// KalmanFilter (kalman_filter.hpp), default options (symmetric kernels).

/// predict(F, Q) (p = 0) or predict(F, B, u, Q): x = F x (+ B u), P = F P F^T + Q, then
/// all_finite_lower(x, P).
constexpr PredictCost kf_predict(count_t n, count_t p,
                                 Arithmetic a = Arithmetic::floating) noexcept {
  PredictCost c;
  c.state = kernel_product(n, n, 1, Assign::construct, a);
  if (p > 0) c.state += kernel_product(n, p, 1, Assign::add, a);
  c.covariance = kernel::propagate_covariance(n, a);
  c.checks = kernel::finiteness(n + kernel::tri(n), a, 2);  // all_finite_lower(x, P)
  return c;
}

/// update(H, R, z): y = z - H x, then the linear update.
constexpr UpdateCost kf_update(count_t n, count_t m, UpdateForm form = UpdateForm::joseph,
                               Arithmetic a = Arithmetic::floating) noexcept {
  UpdateCost c = linear_update(n, m, form, a);
  c.innovation += kernel_product(m, n, 1, Assign::subtract, a);  // y = z; y -= H x
  return c;
}


// ---------------------------------------------------------------------------------------------
// UnscentedKalmanFilter (unscented_kalman_filter.hpp), default options: sigma points re-drawn
// before each update, symmetric kernels. s = 2n + 1 sigma points.

namespace kernel {

/// cholesky_upper_lapack_order on n x n (detail/unscented_square_root.hpp). The recursive
/// LAPACK order performs each product U_ki U_kj of the textbook algorithm exactly once, so it
/// costs what Cholesky-Crout costs: (n^3 - n)/6 mul and add, n(n-1)/2 div, n sqrt.
constexpr Ops cholesky(count_t n) noexcept {
  return Ops{(n * n * n - n) / 6, (n * n * n - n) / 6, tri_strict(n), n};
}

/// draw_sigma_points: x +- U(k, j) for j >= k only (U is upper triangular), n(n+1) adds.
constexpr Ops draw_sigma_points(count_t n) noexcept { return Ops{2 * tri(n), 0, 0, 0}; }

/// weighted_mean of r rows over s points: w_0 chi_0 + sum_i w_i chi_i.
constexpr Ops weighted_mean(count_t r, count_t s) noexcept { return Ops{r * (s - 1), r * s, 0, 0}; }

/// residuals of r rows over s points.
constexpr Ops residuals(count_t r, count_t s) noexcept { return Ops{r * s, 0, 0, 0}; }

/// weighted_covariance: per column k and point i the weight Wc_i Y_ki (r s mul), and every
/// element of the column (the full r x r, also when symmetrising, which only mirrors the lower
/// triangle afterwards) accumulates s products in sigma order, plus the noise entry.
constexpr Ops weighted_covariance(count_t r, count_t s) noexcept {
  return Ops{r * r * s, r * s + r * r * s, 0, 0};
}

/// weighted_cross_covariance n x r: per entry sum_i Wc_i (dx_ji dz_ki), 2s mul + (s-1) add.
constexpr Ops weighted_cross_covariance(count_t n, count_t r, count_t s) noexcept {
  return Ops{n * r * (s - 1), 2 * n * r * s, 0, 0};
}

/// positive_definite_ldlt on m x m (detail/unscented_inverse.hpp): per pivot k, a division
/// l = w_ik / d per row below, and a subtraction l w_jk per lower entry of the trailing block.
constexpr Ops positive_definite_ldlt(count_t m) noexcept {
  return Ops{(m * m * m - m) / 6, (m * m * m - m) / 6, tri_strict(m), 0};
}

/// inverse_lapack_order on m x m, for S with no row exchange and no exact zero produced in
/// the substitutions (a dense S; the code skips zero right-hand entries, as LAPACK's dtrsm
/// does, so the count is data dependent otherwise). LU: per pivot k < m-1 one reciprocal and
/// m-1-k multiplies (fixed: divisions), and (m-1-k)^2 mul + sub. Forward substitution on
/// column j of the identity starts at row j: (m-j)(m-j-1)/2 mul + sub; backward: a division
/// per row and m(m-1)/2 mul + sub.
constexpr Ops inverse_lapack_order(count_t m, Arithmetic a) noexcept {
  const count_t squares = (m - 1) * m * (2 * m - 1) / 6;  // sum_{t<m} t^2
  Ops lu{squares, squares, 0, 0};
  lu += a == Arithmetic::fixed ? Ops{0, 0, tri_strict(m), 0}
                               : Ops{0, tri_strict(m), m - 1, 0};
  const Ops forward{(m * m * m - m) / 6, (m * m * m - m) / 6, 0, 0};
  const Ops backward{m * tri_strict(m), m * tri_strict(m), m * m, 0};
  return lu + forward + backward;
}

} // namespace kernel

/// Sigma points from (x, P): floating, (n + lambda) P on the upper triangle (t(n) mul), its
/// Cholesky factor in place, x +- U.
/// Fixed point factors P and scales the upper triangle of U by the mantissa of
/// sqrt(n + lambda) and `doublings` doublings (its binary exponent; 0 when sqrt(n + lambda) < 1).
constexpr Ops ukf_sigma_points(count_t n, Arithmetic a = Arithmetic::floating,
                               count_t doublings = 0) noexcept {
  const Ops scale = a == Arithmetic::fixed ? Ops{kernel::tri(n) * doublings, kernel::tri(n), 0, 0}
                                           : Ops{0, kernel::tri(n), 0, 0};
  return scale + kernel::cholesky(n) + kernel::draw_sigma_points(n);
}

/// predict(process, u, dt): points, 2n+1 calls of f, unscented mean and covariance (+ Q).
constexpr PredictCost ukf_predict(count_t n, Arithmetic a = Arithmetic::floating) noexcept {
  const count_t s = 2 * n + 1;
  PredictCost c;
  c.sigma_points = ukf_sigma_points(n, a);
  c.state = kernel::weighted_mean(n, s);
  c.covariance = kernel::residuals(n, s) + kernel::weighted_covariance(n, s);
  c.calls.f = s;
  c.calls.q = 1;
  return c;
}

/// Linear predict of the UKF (the hybrid filter's): x = F x + B u, P = (F P) F^T + Q, lower
/// triangle. Written out in the filter, but the same count as the KalmanFilter's predict.
constexpr PredictCost ukf_linear_predict(count_t n, count_t p) noexcept {
  PredictCost c;
  c.state = Ops{n * (n - 1) + n * p, n * n + n * p, 0, 0};
  c.covariance = product(n, n, n) + Ops{kernel::tri(n) * n, kernel::tri(n) * n, 0, 0};
  return c;
}

/// update(measurement, z): points re-drawn from (x, P), 2n+1 calls of h, predicted measurement,
/// S (+ R), Pxz, y = z - z^, LDL^T test of S, LAPACK-order inverse, NIS, K = Pxz S^-1,
/// x + K y, P - K (S K^T) on the lower triangle.
/// The UKF formulas count the path Counted<T> and fixed point take. float and double with
/// symmetrisation on (the default) take host-speed variants that this count does not model:
/// weighted sums as Eigen products, a 2 x 2 S by its closed-form inverse, P+ = P - Pxz K^T
/// (one m x m x n product fewer) and the 2 x 2 Cholesky's second pivot off the root's chain
/// (docs/host_speed.md). On the Cortex-M0+ tilt case the float step measured within 3 % of
/// the prediction made from these counts (docs/complexity.md, closed loop).
constexpr UpdateCost ukf_update(count_t n, count_t m, Arithmetic a = Arithmetic::floating) noexcept {
  const count_t s = 2 * n + 1;
  UpdateCost c;
  c.sigma_points = ukf_sigma_points(n, a);
  c.innovation = kernel::weighted_mean(m, s) + sum(m, 1);
  c.innovation_covariance = kernel::residuals(m, s) + kernel::weighted_covariance(m, s);
  c.gain = kernel::residuals(n, s) + kernel::weighted_cross_covariance(n, m, s);
  if (a == Arithmetic::fixed) {
    // S^-1 overflows the Q formats: S = L D L^T, NIS from the factor, S K^T = Pxz^T solved.
    c.innovation_covariance += kernel::ldlt_compute(m, a);
    c.statistics = kernel::ldlt_quadratic_form(m, a);
    c.gain += kernel::ldlt_solve(m, n, a);
  } else {
    // detail::symmetric_gain (default, symmetric S): S = L D L^T with one reciprocal per pivot
    // (terms l l d: 2 mul + 1 sub each), w = L^-1 y, NIS = sum w_i w_i r_i, and S K^T = Pxz^T
    // by forward substitution, scaling and backward substitution on the n rows of K.
    using kernel::tri_strict;
    using kernel::tetra;
    c.innovation_covariance += Ops{tri_strict(m) + tetra(m), 3 * tri_strict(m) + 2 * tetra(m), m, 0};
    c.statistics = Ops{tri_strict(m) + m - 1, tri_strict(m) + 2 * m, 0, 0};
    c.gain += Ops{2 * n * tri_strict(m), 2 * n * tri_strict(m) + n * m, 0, 0};
  }
  c.state_correction = product(n, m, 1) + sum(n, 1);
  c.covariance_correction = product(m, m, n) + Ops{kernel::tri(n) * m, kernel::tri(n) * m, 0, 0};
  c.calls.h = s;
  c.calls.r = 1;
  return c;
}


// ---------------------------------------------------------------------------------------------
// ExtendedKalmanFilter (extended_kalman_filter.hpp).

/// predict(process, u, dt): all_finite(u), F = df/dx, x = f(x, u, dt), Q = noise(dt),
/// P = F P F^T + Q, all_finite_lower(x, P).
constexpr PredictCost ekf_predict(count_t n, count_t p = 0,
                                  Arithmetic a = Arithmetic::floating) noexcept {
  PredictCost c;
  c.covariance = kernel::propagate_covariance(n, a);
  c.checks = kernel::finiteness(p, a) + kernel::finiteness(n + kernel::tri(n), a, 2);
  c.calls.f = 1;
  c.calls.f_jacobian = 1;
  c.calls.q = 1;
  return c;
}

/// update(measurement, z): y = z - h(x), H = dh/dx, R = noise(), then the linear update.
constexpr UpdateCost ekf_update(count_t n, count_t m, UpdateForm form = UpdateForm::joseph,
                                Arithmetic a = Arithmetic::floating) noexcept {
  UpdateCost c = linear_update(n, m, form, a);
  c.innovation += sum(m, 1);
  c.calls.h = 1;
  c.calls.h_jacobian = 1;
  c.calls.r = 1;
  return c;
}

// ---------------------------------------------------------------------------------------------
// SteadyStateKalmanFilter (steady_state_kalman_filter.hpp): the gain K and the factor of S are
// fixed by design(); a step is predict(u) and update(z).

/// predict(u): x = F x (+ B u); update(z): y = z - H x, NIS = y^T S^-1 y from the stored
/// L D L^T of S, x += K y.
constexpr StepCost steady_state_step(count_t n, count_t m, count_t p,
                                     Arithmetic a = Arithmetic::floating) noexcept {
  StepCost c;
  c.predict.state = eigen_product(n, n, 1);
  if (p > 0) c.predict.state += eigen_product(n, p, 1, Assign::add);
  c.predict.checks = kernel::finiteness(n, a);  // all_finite(x)
  c.update.innovation = eigen_product(m, n, 1, Assign::subtract);
  c.update.statistics = kernel::ldlt_quadratic_form(m, a);
  c.update.state_correction = eigen_product(n, m, 1, Assign::add);
  c.update.checks = kernel::finiteness(n, a);  // all_finite(x)
  return c;
}

// ---------------------------------------------------------------------------------------------
// One predict + update of each filter, as the benchmark compares them.

constexpr StepCost step(Filter f, count_t n, count_t m, count_t p,
                        Arithmetic a = Arithmetic::floating) noexcept {
  switch (f) {
    case Filter::kf: return StepCost{kf_predict(n, p, a), kf_update(n, m, UpdateForm::joseph, a)};
    case Filter::kf_short:
      return StepCost{kf_predict(n, p, a), kf_update(n, m, UpdateForm::short_form, a)};
    case Filter::kf_sequential:
      return StepCost{kf_predict(n, p, a), kf_update(n, m, UpdateForm::sequential_joseph, a)};
    case Filter::steady_state: return steady_state_step(n, m, p, a);
    case Filter::ekf:
      return StepCost{ekf_predict(n, p, a), ekf_update(n, m, UpdateForm::joseph, a)};
    case Filter::ukf: return StepCost{ukf_predict(n, a), ukf_update(n, m, a)};
    case Filter::hybrid: return StepCost{ukf_linear_predict(n, p), ukf_update(n, m, a)};
  }
  return StepCost{};
}

} // namespace complexity
} // namespace microkf
