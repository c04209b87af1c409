#pragma once
/// @file
/// Status: the answer of every core entry point that can refuse its input.
///
/// Core never passes a NaN on. A function that cannot execute returns a
/// Status naming the offending field and why; the shells count these
/// rejections by reason. Field and reason are string literals, so building
/// and returning a Status allocates nothing (the control step must not).

#include <cmath>
#include <cstddef>

namespace sblimp::core {

class [[nodiscard]] Status {
 public:
  /// The input was accepted and the outputs are valid.
  static constexpr Status Ok() { return Status(nullptr, nullptr); }
  /// The input was refused. Both arguments must be string literals.
  static constexpr Status Reject(const char* field, const char* reason) {
    return Status(field, reason);
  }

  constexpr bool ok() const { return field_ == nullptr; }
  constexpr explicit operator bool() const { return ok(); }
  /// Dotted name of the bad input, e.g. "state.v_W[1]"; "" when ok().
  constexpr const char* field() const { return field_ ? field_ : ""; }
  /// Short reason, e.g. "not finite"; "" when ok().
  constexpr const char* reason() const { return reason_ ? reason_ : ""; }

 private:
  constexpr Status(const char* field, const char* reason) : field_(field), reason_(reason) {}
  const char* field_;
  const char* reason_;
};

/// True when every coefficient of an Eigen expression (or a scalar) is finite.
template <typename Derived>
bool AllFinite(const Derived& x) {
  return x.allFinite();
}
inline bool AllFinite(double x) { return std::isfinite(x); }

/// 0 when every coefficient of an Eigen expression (or a scalar) is finite,
/// NaN otherwise: x * 0 is NaN exactly for an infinite or NaN x. A sum of
/// probes tests many inputs in a few packet operations, so a hot entry point
/// can run its per-field SBLIMP_REQUIRE_FINITE checks (which name the bad
/// field, one compare and branch per coefficient) only when the sum is not 0.
template <typename Derived>
double NonFiniteProbe(const Derived& x) {
  return (x.array() * 0.0).sum();
}
inline double NonFiniteProbe(double x) { return x * 0.0; }

/// Returns early from the enclosing function with a rejection when `expr`
/// is not finite. Usage: SBLIMP_REQUIRE_FINITE(state.v_W, "state.v_W");
#define SBLIMP_REQUIRE_FINITE(expr, name)                        \
  do {                                                           \
    if (!::sblimp::core::AllFinite(expr))                        \
      return ::sblimp::core::Status::Reject(name, "not finite"); \
  } while (0)

}  // namespace sblimp::core
