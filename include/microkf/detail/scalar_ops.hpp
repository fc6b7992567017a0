// Small scalar helpers the filter kernels share: division by a pivot, finiteness checks.
#pragma once

#include "microkf/scalar/eigen.hpp"  // NumTraits of the fixed-point and counting scalars
#include "microkf/scalar/math.hpp"
#include "microkf/scalar/overflow_flag.hpp"
#include "microkf/scalar/traits.hpp"

#include <Eigen/Core>

#include <type_traits>
#include <utility>

namespace microkf {
namespace detail {

/// Divides many values by one pivot d.
///
/// Floating point: one reciprocal, then multiplies (one division per pivot, as FilterPy's
/// K = P H^T inv(S) does for a scalar S). Fixed point: a true division per value, because the
/// reciprocal of a pivot below 1 does not fit Q1.31 and the reciprocal of a large pivot keeps
/// too few significant bits in Q16.16.
template <class T>
class PivotDivider {
public:
  /// A placeholder, to be assigned a pivot's divider before use.
  PivotDivider() noexcept : value_(T(0)) {}
  explicit PivotDivider(const T& d) noexcept : value_(is_fixed_point_v<T> ? d : T(1) / d) {}
  T operator()(const T& x) const noexcept {
    if constexpr (is_fixed_point_v<T>) {
      return x / value_;
    } else {
      return x * value_;
    }
  }

private:
  T value_;
};

/// One term y^2 / d of a normalised innovation squared, for a pivot d > 0.
///
/// Floating point: y * (y / d) with the pivot's reciprocal (FilterPy's y^T inv(S) y order).
/// Fixed point: the order that cannot saturate while the result fits: y * (y / d) when the
/// quotient is below 1 or the format holds values >= 1, else (y * y) / d (Q1.31, where y / d
/// >= 1 is not representable but y * y < 1 is).
template <class T>
T nis_term(const T& y, const T& d, const PivotDivider<T>& div) noexcept {
  if constexpr (is_fixed_point_v<T>) {
    // Fixed<I, F> over 32 bits holds 1 iff I >= 2, i.e. resolution 2^-F >= 2^-30.
    constexpr bool holds_one = ScalarTraits<T>::resolution() >= 1.0 / 1073741824.0;
    const T ay = y < T(0) ? -y : y;
    if (holds_one || ay < d) return y * div(y);
    return (y * y) / d;
  } else {
    (void)d;
    return y * div(y);
  }
}

/// True when every coefficient is finite (NaN and infinity are invalid input). Always true on
/// fixed point, which has neither.
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& a) noexcept {
  using T = typename Derived::Scalar;
  if constexpr (is_fixed_point_v<T>) {
    (void)a;
    return true;
  } else if constexpr (std::is_floating_point_v<T>) {
    // v * 0 is +-0 for finite v and NaN for NaN and infinity, so the sum is NaN iff some
    // coefficient is not finite: one branch-free (vectorised) reduction instead of a test
    // and branch per coefficient.
    if (a.size() == 0) return true;
    const T s = (a.derived().array() * T(0)).sum();
    return s == s;
  } else {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      for (Eigen::Index i = 0; i < a.rows(); ++i) {
        if (!ScalarTraits<T>::is_finite(a.coeff(i, j))) return false;
      }
    }
    return true;
  }
}

/// all_finite(a) && all_finite(b), as one reduction on IEEE types.
template <class DA, class DB>
bool all_finite(const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b) noexcept {
  using T = typename DA::Scalar;
  if constexpr (std::is_floating_point_v<T>) {
    const T s = (a.derived().array() * T(0)).sum() + (b.derived().array() * T(0)).sum();
    return s == s;
  } else {
    return all_finite(a) && all_finite(b);
  }
}

template <class T>
bool is_finite(const T& v) noexcept {
  return ScalarTraits<T>::is_finite(v);
}

/// A strictly positive pivot. `!(d > 0)` also rejects NaN.
template <class T>
bool is_positive_pivot(const T& d) noexcept {
  if (!(d > T(0))) return false;
  return ScalarTraits<T>::is_finite(d);
}

/// True for the IEEE types, whose small fixed-size Eigen products are vectorised: there a full
/// product followed by mirroring its lower triangle beats computing one triangle with scalar
/// loops. Fixed point and wrappers (and an FPU-less microcontroller) take the triangle loops,
/// which save about half the multiplies.
template <class T>
inline constexpr bool vectorised_products_v = std::is_floating_point_v<T>;

/// The product a b as the filter kernels form it. On the IEEE types Eigen's coefficient-based
/// ("lazy") product at every size: a fixed-size product of 8 or more rows or depth otherwise
/// goes through Eigen's blocked GEMM/GEMV kernels, built for large dynamic matrices, whose
/// packing and blocking took a 9-state predict 1.8 times as long on a host (docs/host_speed.md).
/// Elsewhere (fixed point, wrappers) operator*, whose counts complexity::eigen_product models.
template <class A, class B>
auto kernel_product(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) noexcept {
  if constexpr (vectorised_products_v<typename A::Scalar>) {
    return a.lazyProduct(b);
  } else {
    return a * b;
  }
}

/// The saturation watch of one filter step: an OverflowScope on fixed point, nothing on
/// floating types (which never raise the flag), so a float step touches no thread-local state.
template <class T, bool Fixed = is_fixed_point_v<T>>
class StepOverflowScope {
public:
  bool saturated() const noexcept { return scope_.saturated(); }

private:
  OverflowScope scope_;
};
template <class T>
class StepOverflowScope<T, false> {
public:
  constexpr bool saturated() const noexcept { return false; }
};

/// f() with the caller's overflow flag as it was: for what may legitimately exceed the format
/// without failing the step (the NIS of a huge outlier, which the gate then rejects; a value
/// computed for the caller only, such as the square-root filter's reported S).
template <class T, class F>
T without_overflow_flag(F&& f) noexcept {
  if constexpr (is_fixed_point_v<T>) {
    const bool raised = overflow_flag();
    const T v = f();
    set_overflow_flag(raised);
    return v;
  } else {
    return f();
  }
}

/// Mirrors the lower triangle of a square matrix into the upper one.
template <class Derived>
void mirror_lower(Eigen::MatrixBase<Derived>& a) noexcept {
  for (Eigen::Index j = 1; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < j; ++i) a.coeffRef(i, j) = a.coeff(j, i);
  }
}

#if defined(__GNUC__) && (defined(__SSE2__) || defined(__ARM_NEON))
#define MICROKF_VECTOR_CHUNK_STORES 1
#else
#define MICROKF_VECTOR_CHUNK_STORES 0
#endif

/// True where store_lower_mirrored writes a Count-coefficient matrix of T in 16-byte vector
/// stores (store_in_vector_chunks): double on a GCC/Clang host with 16-byte SIMD (SSE2, NEON),
/// for whole multiples of 16 bytes. Measured on the 2-state KF (docs/host_speed.md): double
/// 34.6 to 28.5 ns a step; float was slower with it (SSE2 assembles four float lanes with
/// shuffles), so float keeps coefficient stores, as do fixed point, wrappers and cores without
/// SIMD such as the Cortex-M0+.
template <class T, int Count>
inline constexpr bool vector_chunk_stores_v =
    MICROKF_VECTOR_CHUNK_STORES && std::is_same_v<T, double> && (Count * sizeof(T)) % 16 == 0;

/// dst(i, j) = value(i, j) for every coefficient, written as 16-byte vectors over dst's
/// column-major storage: each vector is assembled in a register and stored once, so a later
/// vector load of dst (aligned to the matrix, as Eigen's are) is forwarded from one store
/// instead of waiting for several narrower ones to retire. A chunk is read in full before it
/// is stored, so `value` may read dst itself where the stored values do not change (as
/// store_lower_mirrored's lower triangle does not).
/// Without 16-byte SIMD (vector_chunk_stores_v false) it is a coefficient loop.
template <class T, int N, class Value>
void store_in_vector_chunks(Eigen::Matrix<T, N, N>& dst, const Value& value) noexcept {
#if MICROKF_VECTOR_CHUNK_STORES
  constexpr int lanes = static_cast<int>(16 / sizeof(T));
  static_assert((N * N) % lanes == 0, "whole 16-byte chunks only (vector_chunk_stores_v)");
  typedef T Vector __attribute__((vector_size(16)));
  T* out = dst.data();
  for (int k = 0; k < N * N; k += lanes) {
    Vector v;
    for (int l = 0; l < lanes; ++l) v[l] = value((k + l) % N, (k + l) / N);
    __builtin_memcpy(out + k, &v, sizeof v);
  }
#else
  for (Eigen::Index j = 0; j < N; ++j) {
    for (Eigen::Index i = 0; i < N; ++i) dst.coeffRef(i, j) = value(i, j);
  }
#endif
}

/// dst = the lower triangle of src, mirrored (src's upper triangle is not read). dst may be src:
/// the lower triangle is copied onto itself and the upper one only reads it.
///
/// The symmetric kernels leave their result's upper triangle unmirrored and the filters store
/// the result with this, instead of mirroring the temporary in place and copying it: writing
/// the upper triangle element by element into a matrix that is then read back in full-width
/// vector loads stalls the load on every x86 and ARM core (a store-to-load forwarding
/// failure), which on a 2-state filter costs as much as the step's arithmetic. Here the
/// temporary is only read. On a host with 16-byte vectors the stored matrix itself is written
/// in 16-byte chunks (detail::store_in_vector_chunks), so the next step's vector loads of P
/// are served from the store buffer too.
template <class T, int N>
void store_lower_mirrored(Eigen::Matrix<T, N, N>& dst, const Eigen::Matrix<T, N, N>& src) noexcept {
  const auto mirrored = [&src](Eigen::Index i, Eigen::Index j) {
    return i >= j ? src.coeff(i, j) : src.coeff(j, i);
  };
  if constexpr (vector_chunk_stores_v<T, N * N>) {
    store_in_vector_chunks<T, N>(dst, mirrored);
  } else {
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = 0; i < N; ++i) dst.coeffRef(i, j) = mirrored(i, j);
    }
  }
}

/// Sum of v * 0 over the lower triangle of P, column by column: column j's entries on and
/// below the diagonal are contiguous (column-major), so each is one fixed-size segment that
/// Eigen reduces with vector instructions.
template <class T, int N, int... J>
T lower_times_zero_sum(const Eigen::Matrix<T, N, N>& P, std::integer_sequence<int, J...>) noexcept {
  return ((P.col(J).template tail<N - J>().array() * T(0)).sum() + ...);
}

/// all_finite(x) and every coefficient of P's lower triangle finite (P's upper triangle is not
/// read: with symmetrisation on it is the mirror of the lower one, or not yet written). On IEEE
/// types the reduction sum(v * 0) over the n + n(n+1)/2 values, as all_finite, vectorised by
/// columns of the triangle.
template <class T, int N>
bool all_finite_lower(const Eigen::Matrix<T, N, 1>& x, const Eigen::Matrix<T, N, N>& P) noexcept {
  if constexpr (is_fixed_point_v<T>) {
    (void)x;
    (void)P;
    return true;
  } else if constexpr (std::is_floating_point_v<T>) {
    const T s = (x.array() * T(0)).sum() + lower_times_zero_sum(P, std::make_integer_sequence<int, N>{});
    return s == s;
  } else {
    if (!all_finite(x)) return false;
    for (Eigen::Index j = 0; j < N; ++j) {
      for (Eigen::Index i = j; i < N; ++i) {
        if (!ScalarTraits<T>::is_finite(P.coeff(i, j))) return false;
      }
    }
    return true;
  }
}

} // namespace detail
} // namespace microkf
