#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <span>

#include "plant/core/dynamical_system.hpp"

namespace pma {

/// One axis of the modified forward Euler step (docs/math.md §1):
///     xi_{k+1} = mu xi_k + h (f_hat(xi_k) + u_k + d_k).
/// The one implementation: DsPlant::step and the episode runner's fast path both call it, so they produce the same
/// bits.
inline double euler_mu_step(double mu, double h, double xi, double f_hat, double u, double d) {
  return mu * xi + h * (f_hat + u + d);
}

/// docs/math.md §6 divergence test: true when every |xi_j| <= bound (false for NaN). The episode runner and the
/// plant participant both end a run when it fails.
inline bool within_bound(std::span<const double> xi, double bound) {
  for (const double x : xi) {
    if (!(std::abs(x) <= bound)) return false;
  }
  return true;
}

/// The simulated robot: xi_dot = f_hat(xi) + u + u_dist, integrated by the modified forward Euler scheme
///     xi_{k+1} = mu * xi_k + h * xi_dot_k,   mu in [0, 1] (mu = 1: plain Euler)     (docs/math.md §1).
class DsPlant {
 public:
  /// Throws std::invalid_argument unless f_hat is set, h > 0 and finite, mu in [0, 1] and xi0 finite of size
  /// f_hat->dim().
  DsPlant(std::shared_ptr<const DynamicalSystem> f_hat, double h, double mu, Eigen::VectorXd xi0);

  [[nodiscard]] std::size_t dim() const { return f_hat_->dim(); }
  [[nodiscard]] double h() const { return h_; }
  [[nodiscard]] double mu() const { return mu_; }
  [[nodiscard]] std::span<const double> state() const { return {state_.data(), dim()}; }
  [[nodiscard]] const DynamicalSystem& model() const { return *f_hat_; }

  /// Back to xi_0.
  void reset();

  /// Replaces the state (size dim(), else std::invalid_argument; not checked for finiteness, since a diverged state
  /// is a valid state to hold), e.g. after an episode runner stepped euler_mu_step in its own locals.
  void set_state(std::span<const double> xi);

  /// One step with the control input u and the disturbance d (both of size dim()). Returns false when the new
  /// state is not finite (the episode runner marks the run diverged).
  bool step(std::span<const double> u, std::span<const double> d);

 private:
  std::shared_ptr<const DynamicalSystem> f_hat_;
  double h_;
  double mu_;
  Eigen::VectorXd xi0_;
  Eigen::VectorXd state_;
  Eigen::VectorXd xi_dot_;  // scratch, so a step never allocates
};

}  // namespace pma
