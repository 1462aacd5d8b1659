#include "disturb/core/step_window.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "disturb/core/number_text.hpp"

namespace pma {

namespace {
constexpr double kTolerance = 1e-9;       // in units of h (docs/math.md §5)
constexpr double kMaxStepIndex = 0x1p53;  // beyond it not every integer is a double
}  // namespace

StepWindow step_window(double t_alpha, double t_beta, double h, WindowMode mode) {
  using detail::number_text;
  if (!std::isfinite(t_alpha) || !std::isfinite(t_beta) || !std::isfinite(h)) {
    throw std::invalid_argument("step_window: t_alpha, t_beta and h must be finite, got t_alpha = " +
                                number_text(t_alpha) + ", t_beta = " + number_text(t_beta) + ", h = " + number_text(h));
  }
  if (!(h > 0.0)) throw std::invalid_argument("step_window: h must be > 0, got " + number_text(h));
  if (!(t_alpha >= 0.0)) throw std::invalid_argument("step_window: t_alpha must be >= 0, got " + number_text(t_alpha));
  if (!(t_alpha < t_beta)) {
    throw std::invalid_argument("step_window: expected t_alpha < t_beta, got t_alpha = " + number_text(t_alpha) +
                                ", t_beta = " + number_text(t_beta));
  }
  const double a = t_alpha / h;
  const double b = t_beta / h;
  if (!(b <= kMaxStepIndex)) {
    throw std::invalid_argument("step_window: t_beta / h = " + number_text(b) + " exceeds 2^53 steps");
  }
  const bool strict = mode == WindowMode::strict;
  const double first = strict ? std::floor(a + kTolerance) + 1.0 : std::ceil(a - kTolerance);
  const double last = strict ? std::ceil(b - kTolerance) - 1.0 : std::floor(b + kTolerance);
  return {static_cast<std::int64_t>(first), static_cast<std::int64_t>(last)};
}

}  // namespace pma
