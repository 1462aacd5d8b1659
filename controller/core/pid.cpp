#include "controller/core/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pma {

PidController::PidController(std::size_t dim, PidParams params) : Controller(dim), params_(params) {
  if (dim == 0) throw std::invalid_argument("PID: dimension must be >= 1");
  if (!(std::isfinite(params_.kp) && std::isfinite(params_.ki) && std::isfinite(params_.kd))) {
    throw std::invalid_argument("PID: kp, ki and kd must be finite");
  }
  if (std::isnan(params_.u_min) || std::isnan(params_.u_max) || !(params_.u_min < params_.u_max)) {
    throw std::invalid_argument("PID: output limits must satisfy u_min < u_max");
  }
  if (!(std::isfinite(params_.h) && params_.h > 0.0)) throw std::invalid_argument("PID: h must be > 0");
  reset_state();
}

void PidController::reset_state() {
  integral_.assign(dim(), 0.0);
  e_prev_.assign(dim(), 0.0);
  started_ = false;
}

void PidController::compute(std::int64_t, std::span<const double> reference, std::span<const double> measurement,
                            std::span<double> u) {
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double e = reference[i] - measurement[i];
    if (!started_) e_prev_[i] = e;
    const double candidate_integral = integral_[i] + params_.ki * params_.h * e;
    const double unsaturated = params_.kp * e + candidate_integral + params_.kd * (e - e_prev_[i]) / params_.h;
    const double out = std::clamp(unsaturated, params_.u_min, params_.u_max);
    // Anti-windup: keep integrating only if that does not drive the output further into saturation.
    const bool winding_up = (unsaturated > params_.u_max && e > 0.0) || (unsaturated < params_.u_min && e < 0.0);
    if (!winding_up) integral_[i] = candidate_integral;
    e_prev_[i] = e;
    u[i] = out;
  }
  started_ = true;
}

}  // namespace pma
