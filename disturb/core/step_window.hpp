#pragma once
/// @file
/// The disturbance window (t_alpha, t_beta) turned into integer step indices once (docs/math.md §5), so that a
/// run never compares an accumulated t += h, which drifts by one step over a few hundred steps.

#include <cstdint>

namespace pma {

/// Which steps t_k = k h of the window belong to it.
enum class WindowMode {
  strict,     ///< t_alpha < t_k < t_beta (the paper: h = 0.01, (1.74, 1.81) -> k = 175..180)
  inclusive,  ///< t_alpha <= t_k <= t_beta (same example -> k = 174..181)
};

/// The steps first..last, both included; empty when first > last.
struct StepWindow {
  std::int64_t first = 0;
  std::int64_t last = -1;

  [[nodiscard]] bool contains(std::int64_t k) const { return first <= k && k <= last; }
  /// Number of steps, last - first + 1, or 0 when empty.
  [[nodiscard]] std::int64_t size() const { return last < first ? 0 : last - first + 1; }
  [[nodiscard]] bool operator==(const StepWindow&) const = default;
};

/// The steps k of (t_alpha, t_beta), decided on a_k = t / h with a tolerance eps = 1e-9 (in units of h), so that
/// a t_k that equals a bound up to rounding (0.3 / 0.1 = 2.9999999999999996) counts as equal:
///     strict:    first = floor(t_alpha/h + eps) + 1,   last = ceil(t_beta/h - eps) - 1
///     inclusive: first = ceil(t_alpha/h - eps),        last = floor(t_beta/h + eps)
/// The result may be empty (a strict window narrower than one step). Throws std::invalid_argument unless all
/// three numbers are finite, h > 0, 0 <= t_alpha < t_beta and t_beta / h <= 2^53 (integers exact in a double).
[[nodiscard]] StepWindow step_window(double t_alpha, double t_beta, double h, WindowMode mode);

}  // namespace pma
