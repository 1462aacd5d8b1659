#include "controller/core/ipi.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {

IpiController::IpiController(std::size_t dim, IpiParams params, Eigen::MatrixXd reference_ahead)
    : Controller(dim), params_(params) {
  if (dim == 0) throw std::invalid_argument("iPI: dimension must be >= 1");
  if (!(std::isfinite(params_.alpha) && params_.alpha != 0.0)) {
    throw std::invalid_argument("iPI: alpha must be finite and non-zero");
  }
  if (!(std::isfinite(params_.kp) && std::isfinite(params_.ki))) {
    throw std::invalid_argument("iPI: kp and ki must be finite");
  }
  if (!(std::isfinite(params_.h) && params_.h > 0.0)) throw std::invalid_argument("iPI: h must be > 0");
  if (params_.reference_derivative == ReferenceDerivative::forward) {
    if (reference_ahead.cols() == 0 || static_cast<std::size_t>(reference_ahead.rows()) != dim ||
        !reference_ahead.allFinite()) {
      throw std::invalid_argument("iPI: the forward reference derivative needs the whole reference, " +
                                  std::to_string(dim) + " x (N + 1) and finite, got " +
                                  std::to_string(reference_ahead.rows()) + " x " +
                                  std::to_string(reference_ahead.cols()));
    }
    ahead_ = std::move(reference_ahead);
  }
  reset_state();
}

void IpiController::reset_state() {
  const std::size_t n = dim();
  y_prev_.assign(n, 0.0);
  r_prev_.assign(n, 0.0);
  u_prev_.assign(n, 0.0);
  e_sum_.assign(n, 0.0);
  started_ = false;
}

void IpiController::compute(std::int64_t k, std::span<const double> reference, std::span<const double> measurement,
                            std::span<double> u) {
  if (!started_) {
    std::copy(measurement.begin(), measurement.end(), y_prev_.begin());
    std::copy(reference.begin(), reference.end(), r_prev_.begin());
    started_ = true;
  }
  const double h = params_.h;
  const double alpha = params_.alpha;
  const bool forward = params_.reference_derivative == ReferenceDerivative::forward && k >= 0 &&
                       k + 1 < static_cast<std::int64_t>(ahead_.cols());
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double f_hat = (measurement[i] - y_prev_[i]) / h - alpha * u_prev_[i];
    const double r_dot =
        forward ? (ahead_(static_cast<Eigen::Index>(i), k + 1) - reference[i]) / h : (reference[i] - r_prev_[i]) / h;
    const double e = measurement[i] - reference[i];
    e_sum_[i] += e * h;
    u[i] = -(f_hat - r_dot + params_.kp * e + params_.ki * e_sum_[i]) / alpha;
    y_prev_[i] = measurement[i];
    r_prev_[i] = reference[i];
    // The next F_hat must use the command the plant really received: a held value replaces a non-finite one.
    u_prev_[i] = std::isfinite(u[i]) ? u[i] : u_prev_[i];
  }
}

}  // namespace pma
