#pragma once

#include <Eigen/Core>

#include "plant/dynamical_system.hpp"

namespace pma {

/// Linear DS f(xi) = A (xi - xi_a) (SPEC section 1). A must be Hurwitz, so the open loop converges to xi_a.
class LinearDs final : public DynamicalSystem {
 public:
  /// Throws std::invalid_argument unless A is square, non-empty, finite and Hurwitz (every eigenvalue has a
  /// negative real part) and xi_a has matching size and finite entries.
  LinearDs(Eigen::MatrixXd a, Eigen::VectorXd attractor);

  [[nodiscard]] std::size_t dim() const override { return static_cast<std::size_t>(attractor_.size()); }
  void evaluate(std::span<const double> xi, std::span<double> xi_dot) const override;

  [[nodiscard]] const Eigen::MatrixXd& a() const { return a_; }
  [[nodiscard]] const Eigen::VectorXd& attractor() const { return attractor_; }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd attractor_;
};

}  // namespace pma
