// Eigen glue for the microkf scalars: NumTraits for Fixed<I, F> and Counted<T>.
//
// Include this (or microkf/microkf.hpp) before instantiating Eigen matrices of these scalars.
// Eigen reaches the scalar's math through numext::abs/sqrt/real/conj/abs2/isfinite, which call
// the functions unqualified after `using std::...`, so the ADL overloads in scalar/fixed.hpp,
// scalar/fixed_trig.hpp and scalar/counted.hpp are what it uses; real(x), conj(x) and abs2(x)
// need nothing extra because IsComplex is 0 (Eigen then returns x, x and x * x).
//
// Counting exactness (Counted<T>): the scalars are not vectorisable, so Eigen evaluates
// coefficient by coefficient. A product of fixed-size matrices whose dimensions are all below
// EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD (8) is the lazy coefficient-based product: an (r x d) by
// (d x c) product costs exactly r*c*d multiplications and r*c*(d-1) additions, with no hidden
// alpha scaling or zero fill (tests/test_scalar_eigen.cpp proves it up to 7 x 7). Larger or
// dynamic products go through Eigen's GEMM kernel, which scales by alpha = 1 and accumulates into
// a zeroed destination: use lhs.lazyProduct(rhs) there when exact counts matter.
#pragma once

#include <Eigen/Core>

#include "microkf/scalar/counted.hpp"
#include "microkf/scalar/fixed.hpp"
#include "microkf/scalar/fixed_trig.hpp"

namespace Eigen {

template <int I, int F>
struct NumTraits<microkf::Fixed<I, F>> : GenericNumTraits<microkf::Fixed<I, F>> {
  using T = microkf::Fixed<I, F>;
  using Real = T;
  using NonInteger = T;  // fixed point stands for real numbers: Eigen must treat it as such
  using Literal = T;
  using Nested = T;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,  // the default constructor zeroes the word
    ReadCost = 1,
    AddCost = 1,   // a 32-bit add and a saturation check
    MulCost = 4    // four partial products on ARMv6-M, one widening multiply elsewhere
  };
  static constexpr T epsilon() noexcept { return T::epsilon(); }
  /// Tolerance of isApprox and friends: 2^-F * 2^(F/2), i.e. half the fraction bits agree
  /// (q16_16: 2^-8 = 3.9e-3; q1_31: 2^-15.5 ~ 2.2e-5 rounded down to 2^-16).
  static constexpr T dummy_precision() noexcept { return T::from_raw(std::int32_t{1} << (F / 2)); }
  static constexpr T highest() noexcept { return T::max(); }
  static constexpr T lowest() noexcept { return T::lowest(); }
  static constexpr T infinity() noexcept { return T::max(); }
  static constexpr T quiet_NaN() noexcept { return T(); }
  static constexpr int digits10() noexcept { return std::numeric_limits<T>::digits10; }
  static constexpr int digits() noexcept { return std::numeric_limits<T>::digits; }
};

template <class S>
struct NumTraits<microkf::Counted<S>> : GenericNumTraits<microkf::Counted<S>> {
  using Base = NumTraits<S>;
  using T = microkf::Counted<S>;
  using Real = microkf::Counted<typename Base::Real>;
  using NonInteger = microkf::Counted<typename Base::NonInteger>;
  using Literal = T;
  using Nested = T;
  enum {
    IsComplex = Base::IsComplex,
    IsInteger = Base::IsInteger,
    IsSigned = Base::IsSigned,
    RequireInitialization = 1,
    ReadCost = Base::ReadCost,
    AddCost = Base::AddCost,
    MulCost = Base::MulCost
  };
  static T epsilon() noexcept { return T(Base::epsilon()); }
  static T dummy_precision() noexcept { return T(Base::dummy_precision()); }
  static T highest() noexcept { return T(Base::highest()); }
  static T lowest() noexcept { return T(Base::lowest()); }
  static T infinity() noexcept { return T(Base::infinity()); }
  static T quiet_NaN() noexcept { return T(Base::quiet_NaN()); }
  static int digits10() noexcept { return Base::digits10(); }
  static int digits() noexcept { return Base::digits(); }
};

} // namespace Eigen
