#pragma once

#include <Eigen/Core>
#include <memory>

#include "controller/core/controller.hpp"
#include "plant/core/dynamical_system.hpp"

namespace pma {

struct ClfParams {
  Eigen::VectorXd target;  ///< xi_f
  Eigen::MatrixXd p;       ///< V = e^T P e; empty means the identity
  double rho0 = 1.0;
  double kappa0 = 0.1;
  /// CLF-DM option: rescale xi_dot (up to 10 halvings) until V(xi + h xi_dot) < V(xi).
  bool rescale = false;
  double h = 0.01;  ///< the step used by the rescale test
};

/// Control-Lyapunov-function stabilisation of a learned DS (Khansari-Zadeh & Billard; docs/math.md §4):
///     e = xi - xi_f, V = e^T P e, grad V = 2 P e, Vdot = grad V . f_hat(xi),
///     rho = rho0 (1 - exp(-kappa0 |e|^2)) |grad V|,
///     u = -((Vdot + rho) / |grad V|^2) grad V   if Vdot + rho >= 0, else 0.
/// Point-to-point: it drives xi to xi_f and ignores the time-indexed reference.
class ClfController final : public Controller {
 public:
  /// Throws std::invalid_argument unless the model is set, target has the model's dimension, P is symmetric
  /// positive definite, rho0 >= 0, kappa0 >= 0 and h > 0 (all finite).
  ClfController(std::shared_ptr<const DynamicalSystem> model, ClfParams params);

  [[nodiscard]] std::string_view name() const override { return "clf"; }
  [[nodiscard]] const ClfParams& params() const { return params_; }

  /// V(xi) = (xi - xi_f)^T P (xi - xi_f).
  [[nodiscard]] double lyapunov(std::span<const double> xi) const;

 protected:
  void compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
               std::span<double> u) override;
  void reset_state() override {}

 private:
  std::shared_ptr<const DynamicalSystem> model_;
  ClfParams params_;
  Eigen::VectorXd e_, grad_, f_, xdot_, probe_;  // scratch: no allocation per update
};

}  // namespace pma
