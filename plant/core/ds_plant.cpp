#include "plant/core/ds_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {

DsPlant::DsPlant(std::shared_ptr<const DynamicalSystem> f_hat, double h, double mu, Eigen::VectorXd xi0)
    : f_hat_(std::move(f_hat)), h_(h), mu_(mu), xi0_(std::move(xi0)) {
  if (!f_hat_) throw std::invalid_argument("DsPlant: no model f_hat given");
  if (!(std::isfinite(h_) && h_ > 0.0)) throw std::invalid_argument("DsPlant: h must be finite and > 0");
  if (!(mu_ >= 0.0 && mu_ <= 1.0)) throw std::invalid_argument("DsPlant: mu must be in [0, 1]");
  if (static_cast<std::size_t>(xi0_.size()) != f_hat_->dim()) {
    throw std::invalid_argument("DsPlant: xi0 has dimension " + std::to_string(xi0_.size()) + ", the model has " +
                                std::to_string(f_hat_->dim()));
  }
  if (!xi0_.allFinite()) throw std::invalid_argument("DsPlant: xi0 must be finite");
  state_ = xi0_;
  xi_dot_.resize(xi0_.size());
}

void DsPlant::reset() { state_ = xi0_; }

void DsPlant::set_state(std::span<const double> xi) {
  if (xi.size() != dim()) {
    throw std::invalid_argument("DsPlant::set_state: expected " + std::to_string(dim()) + " values, got " +
                                std::to_string(xi.size()));
  }
  std::copy(xi.begin(), xi.end(), state_.data());
}

bool DsPlant::step(std::span<const double> u, std::span<const double> d) {
  const std::size_t n = dim();
  f_hat_->evaluate(state(), {xi_dot_.data(), n});
  bool finite = true;
  for (std::size_t i = 0; i < n; ++i) {
    state_[i] = euler_mu_step(mu_, h_, state_[i], xi_dot_[i], u[i], d[i]);
    finite = finite && std::isfinite(state_[i]);
  }
  return finite;
}

}  // namespace pma
