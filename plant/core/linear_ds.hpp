#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "plant/core/dynamical_system.hpp"

namespace pma {

/// The data of a LinearDs as raw pointers, for linear_ds_kernel.
struct LinearDsTables {
  const double* a;          ///< d x d, column-major (Eigen's layout): A_ij = a[i + j d]
  const double* attractor;  ///< d: xi_a
  std::size_t d;
};

/// f(xi) = A (xi - xi_a) (docs/math.md §1), row i summed from 0 over j = 0..d-1 in order:
///     xi_dot_i = 0 + A_i0 (xi_0 - xi_a0) + A_i1 (xi_1 - xi_a1) + ...
/// kD > 0 fixes d at compile time (fully unrolled for the common d = 1..3; must equal t.d), kD = 0 takes t.d.
/// LinearDs::evaluate dispatches to it, and a caller that knows the concrete type (the episode runner's fast path)
/// calls it directly: same arithmetic, same bits. xi and xi_dot must not overlap.
template <std::size_t kD>
inline void linear_ds_kernel(const LinearDsTables& t, const double* xi, double* xi_dot) {
  const std::size_t d = kD == 0 ? t.d : kD;
  for (std::size_t i = 0; i < d; ++i) {
    double acc = 0.0;
    for (std::size_t j = 0; j < d; ++j) acc += t.a[i + j * d] * (xi[j] - t.attractor[j]);
    xi_dot[i] = acc;
  }
}

/// Linear DS f(xi) = A (xi - xi_a) (docs/math.md §1). A must be Hurwitz, so the open loop converges to xi_a.
class LinearDs final : public DynamicalSystem {
 public:
  /// Throws std::invalid_argument unless A is square, non-empty, finite and Hurwitz (every eigenvalue has a
  /// negative real part) and xi_a has matching size and finite entries.
  LinearDs(Eigen::MatrixXd a, Eigen::VectorXd attractor);

  [[nodiscard]] std::size_t dim() const override { return static_cast<std::size_t>(attractor_.size()); }
  /// linear_ds_kernel, unrolled for d = 1..3.
  void evaluate(std::span<const double> xi, std::span<double> xi_dot) const override;

  [[nodiscard]] const Eigen::MatrixXd& a() const { return a_; }
  [[nodiscard]] const Eigen::VectorXd& attractor() const { return attractor_; }
  /// Views of A and xi_a for linear_ds_kernel; valid as long as this model.
  [[nodiscard]] LinearDsTables tables() const { return {a_.data(), attractor_.data(), dim()}; }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd attractor_;
};

}  // namespace pma
