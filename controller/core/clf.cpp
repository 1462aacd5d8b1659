#include "controller/core/clf.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pma {

ClfController::ClfController(std::shared_ptr<const DynamicalSystem> model, ClfParams params)
    : Controller(model ? model->dim() : 0), model_(std::move(model)), params_(std::move(params)) {
  if (!model_) throw std::invalid_argument("CLF: no model f_hat given");
  const auto d = static_cast<Eigen::Index>(model_->dim());
  if (params_.target.size() != d) {
    throw std::invalid_argument("CLF: target has dimension " + std::to_string(params_.target.size()) + ", expected " +
                                std::to_string(d));
  }
  if (params_.p.size() == 0) params_.p = Eigen::MatrixXd::Identity(d, d);
  if (params_.p.rows() != d || params_.p.cols() != d) {
    throw std::invalid_argument("CLF: P must be " + std::to_string(d) + "x" + std::to_string(d));
  }
  if (!params_.p.allFinite() || !params_.target.allFinite() || !params_.p.isApprox(params_.p.transpose()) ||
      params_.p.llt().info() != Eigen::Success) {
    throw std::invalid_argument("CLF: P must be finite, symmetric and positive definite");
  }
  if (!(std::isfinite(params_.rho0) && params_.rho0 >= 0.0)) throw std::invalid_argument("CLF: rho0 must be >= 0");
  if (!(std::isfinite(params_.kappa0) && params_.kappa0 >= 0.0)) {
    throw std::invalid_argument("CLF: kappa0 must be >= 0");
  }
  if (!(std::isfinite(params_.h) && params_.h > 0.0)) throw std::invalid_argument("CLF: h must be > 0");
  e_.resize(d);
  grad_.resize(d);
  f_.resize(d);
  xdot_.resize(d);
  probe_.resize(d);
}

double ClfController::lyapunov(std::span<const double> xi) const {
  const Eigen::Map<const Eigen::VectorXd> x(xi.data(), static_cast<Eigen::Index>(xi.size()));
  const Eigen::VectorXd e = x - params_.target;
  return e.dot(params_.p * e);
}

void ClfController::compute(std::int64_t, std::span<const double>, std::span<const double> measurement,
                            std::span<double> u) {
  const auto d = static_cast<Eigen::Index>(u.size());
  const Eigen::Map<const Eigen::VectorXd> x(measurement.data(), d);
  Eigen::Map<Eigen::VectorXd> out(u.data(), d);
  e_ = x - params_.target;
  grad_.noalias() = 2.0 * params_.p * e_;
  model_->evaluate(measurement, {f_.data(), u.size()});
  const double grad_sq = grad_.squaredNorm();
  if (grad_sq == 0.0) {  // at xi_f: V is at its minimum, nothing to correct
    out.setZero();
    return;
  }
  const double vdot = grad_.dot(f_);
  const double rho = params_.rho0 * (1.0 - std::exp(-params_.kappa0 * e_.squaredNorm())) * std::sqrt(grad_sq);
  if (vdot + rho >= 0.0) {
    out = -((vdot + rho) / grad_sq) * grad_;
  } else {
    out.setZero();
  }
  if (!params_.rescale) return;
  // CLF-DM: shrink the commanded velocity until one Euler step of length h decreases V.
  const double v_now = e_.dot(params_.p * e_);
  xdot_ = f_ + out;
  for (int halving = 0; halving < 10; ++halving) {
    probe_ = e_ + params_.h * xdot_;
    if (probe_.dot(params_.p * probe_) < v_now) break;
    xdot_ *= 0.5;
  }
  out = xdot_ - f_;
}

}  // namespace pma
