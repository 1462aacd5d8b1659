#include "controller/core/pma.hpp"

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
  config_.h = params_.h;
  config_.clock_scale = params_.decay_clock == PmaDecayClock::step ? 1.0 : params_.h;
  config_.inv_scale = 1.0 / params_.output_scale;
  config_.integral = params_.integral;
  axes_.assign(dim, PmaAxisState{});
  y_prev_.assign(dim, 0.0);
  ref_prev_.assign(dim, 0.0);
}

void PmaController::set_gains(std::vector<PmaGains> gains) {
  std::vector<PmaGains> expanded = expand_gains(gains, dim());
  params_.gains = std::move(gains);
  axis_gains_ = std::move(expanded);
}

void PmaController::restore_axis_states(std::span<const PmaAxisState> states) {
  if (states.size() != axes_.size()) {
    throw std::invalid_argument("PMA: expected " + std::to_string(axes_.size()) + " axis states, got " +
                                std::to_string(states.size()));
  }
  std::copy(states.begin(), states.end(), axes_.begin());
}

void PmaController::reset_state() {
  std::fill(axes_.begin(), axes_.end(), PmaAxisState{});
  std::fill(y_prev_.begin(), y_prev_.end(), 0.0);
  std::fill(ref_prev_.begin(), ref_prev_.end(), 0.0);
  have_prev_ = false;
}

void PmaController::compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                            std::span<double> u) {
  const std::size_t n = u.size();
  std::span<const double> y = measurement;
  std::span<const double> y_ref = reference;
  if (params_.measurement_delay == 1) {
    // The literal reading: u_k is computed from eps_{k-1} = xi*_{k-1} - xi_{k-1} and y_{k-1} = xi_{k-1}, with the
    // exponent of step k; with no earlier sample u_0 = 0.
    if (!have_prev_) {
      std::copy(measurement.begin(), measurement.end(), y_prev_.begin());
      std::copy(reference.begin(), reference.end(), ref_prev_.begin());
      have_prev_ = true;
      std::fill(u.begin(), u.end(), 0.0);
      return;
    }
    y = y_prev_;
    y_ref = ref_prev_;
  }
  const double s = pma_decay_clock(config_, k);
  for (std::size_t i = 0; i < n; ++i) {
    const PmaGains& g = axis_gains_[i];
    u[i] = pma_axis_step(g, config_, axes_[i], y_ref[i], y[i], pma_decay(g, s));
  }
  if (params_.measurement_delay == 1) {
    std::copy(measurement.begin(), measurement.end(), y_prev_.begin());
    std::copy(reference.begin(), reference.end(), ref_prev_.begin());
  }
}

}  // namespace pma
