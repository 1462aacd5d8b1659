#include "controller/pma.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {

std::vector<PmaGains> PmaController::expand_gains(std::vector<PmaGains> gains, std::size_t dim) {
  if (gains.size() != 1 && gains.size() != dim) {
    throw std::invalid_argument("PMA: expected 1 or " + std::to_string(dim) + " gain sets, got " +
                                std::to_string(gains.size()));
  }
  for (const PmaGains& g : gains) {
    if (!(std::isfinite(g.kp) && std::isfinite(g.ki) && std::isfinite(g.k_alpha) && std::isfinite(g.k_beta))) {
      throw std::invalid_argument("PMA: every gain (kp, ki, k_alpha, k_beta) must be finite");
    }
  }
  if (gains.size() == 1) gains.assign(dim, gains.front());
  return gains;
}

PmaController::PmaController(std::size_t dim, PmaParams params) : Controller(dim), params_(std::move(params)) {
  if (dim == 0) throw std::invalid_argument("PMA: dimension must be >= 1");
  if (!(std::isfinite(params_.h) && params_.h > 0.0)) throw std::invalid_argument("PMA: h must be finite and > 0");
  if (!(std::isfinite(params_.output_scale) && params_.output_scale > 0.0)) {
    throw std::invalid_argument("PMA: output_scale must be finite and > 0");
  }
  if (params_.measurement_delay != 0 && params_.measurement_delay != 1) {
    throw std::invalid_argument("PMA: measurement_delay must be 0 or 1");
  }
  axis_gains_ = expand_gains(params_.gains, dim);
  s_.assign(dim, 0.0);
  u_internal_.assign(dim, 0.0);
  eps_prev_.assign(dim, 0.0);
  y_prev_.assign(dim, 0.0);
}

void PmaController::set_gains(std::vector<PmaGains> gains) {
  std::vector<PmaGains> expanded = expand_gains(gains, dim());
  params_.gains = std::move(gains);
  axis_gains_ = std::move(expanded);
}

void PmaController::reset_state() {
  std::fill(s_.begin(), s_.end(), 0.0);
  std::fill(u_internal_.begin(), u_internal_.end(), 0.0);
  std::fill(eps_prev_.begin(), eps_prev_.end(), 0.0);
  std::fill(y_prev_.begin(), y_prev_.end(), 0.0);
  have_prev_ = false;
}

void PmaController::compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                            std::span<double> u) {
  const std::size_t n = u.size();
  std::span<const double> y = measurement;
  if (params_.measurement_delay == 1) {
    // The literal reading: u_k is computed from xi_{k-1}; with no earlier measurement u_0 = 0.
    if (!have_prev_) {
      std::copy(measurement.begin(), measurement.end(), y_prev_.begin());
      have_prev_ = true;
      std::fill(u.begin(), u.end(), 0.0);
      return;
    }
    y = y_prev_;
  }
  const double s = params_.decay_clock == PmaDecayClock::step ? static_cast<double>(k)
                                                               : static_cast<double>(k) * params_.h;
  const double h = params_.h;
  const bool trapezoid = params_.integral == IntegralRule::trapezoidal;
  const double inv_scale = 1.0 / params_.output_scale;
  for (std::size_t i = 0; i < n; ++i) {
    const PmaGains& g = axis_gains_[i];
    const double yi = y[i];
    const double eps = reference[i] - yi;
    s_[i] += trapezoid ? h * g.ki * 0.5 * (eps + eps_prev_[i]) : h * g.ki * eps;
    u_internal_[i] += g.kp * (g.k_alpha * std::exp(-g.k_beta * s) - yi);
    eps_prev_[i] = eps;
    u[i] = s_[i] * u_internal_[i] * inv_scale;
  }
  if (params_.measurement_delay == 1) std::copy(measurement.begin(), measurement.end(), y_prev_.begin());
}

}  // namespace pma
