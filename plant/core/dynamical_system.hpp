#pragma once
/// @file
/// A time-invariant dynamical system xi_dot = f(xi) on R^d (docs/math.md §1): the plant's estimate f_hat, the
/// exact behaviour f used by the reference generator, and the model a CLF controller reasons with.

#include <cstddef>
#include <span>

namespace pma {

class DynamicalSystem {
 public:
  virtual ~DynamicalSystem() = default;

  /// State dimension d >= 1.
  [[nodiscard]] virtual std::size_t dim() const = 0;

  /// Writes f(xi) into xi_dot. Both spans have size dim(). Pure and thread-safe: no allocation, no state.
  virtual void evaluate(std::span<const double> xi, std::span<double> xi_dot) const = 0;
};

}  // namespace pma
