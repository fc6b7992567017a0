// The sticky overflow (saturation) flag of the fixed-point scalars.
//
// Every fixed-point operation whose exact result does not fit its format saturates to the
// nearest representable bound and raises this flag; so does a division by zero. The flag stays
// raised until cleared. The filters read it around each step to report Status::saturated.
//
// Scope: one flag per thread on a hosted build (thread_local), one flag per program on bare
// metal (single-core firmware; an interrupt handler that does fixed-point arithmetic shares it
// with the main loop, so save and restore it there if both use it).
#pragma once

namespace microkf {
namespace detail {

// Bare metal: an M-profile core (Cortex-M), a freestanding build, or the user's explicit choice.
// thread_local there would need a TLS runtime (__aeabi_read_tp) that firmware does not have.
#if (defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M') || !__STDC_HOSTED__ || \
    defined(MICROKF_SINGLE_THREADED)
#define MICROKF_OVERFLOW_FLAG_THREAD_LOCAL 0
inline bool overflow_flag_storage = false;
#else
#define MICROKF_OVERFLOW_FLAG_THREAD_LOCAL 1
inline thread_local bool overflow_flag_storage = false;
#endif

} // namespace detail

/// True when a fixed-point result saturated (or divided by zero) since the last clear.
inline bool overflow_flag() noexcept { return detail::overflow_flag_storage; }

/// Lowers the flag.
inline void clear_overflow_flag() noexcept { detail::overflow_flag_storage = false; }

/// Raises the flag. Called by the fixed-point arithmetic; exposed for user scalar types.
inline void raise_overflow_flag() noexcept { detail::overflow_flag_storage = true; }

/// Restores a flag value saved earlier (e.g. around an interrupt handler).
inline void set_overflow_flag(bool raised) noexcept { detail::overflow_flag_storage = raised; }

/// RAII scope used by the filters: clears the flag for the duration of a step, tells whether
/// the step itself saturated, and on exit keeps the caller's earlier sticky state.
class OverflowScope {
public:
  OverflowScope() noexcept : outer_(overflow_flag()) { clear_overflow_flag(); }
  ~OverflowScope() { if (outer_) raise_overflow_flag(); }
  OverflowScope(const OverflowScope&) = delete;
  OverflowScope& operator=(const OverflowScope&) = delete;

  /// True if anything saturated since this scope began.
  bool saturated() const noexcept { return overflow_flag(); }

private:
  bool outer_;
};

} // namespace microkf
