#include "plant/core/gmr_ds.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

using Eigen::Index;

// Below this reciprocal condition number the unregularised S_x of a component is treated as singular.
constexpr double kMinRawReciprocalCondition = 1e-10;
// Same threshold as fit_gmm: a component with less mass (in samples) explains nothing.
constexpr double kMinComponentMass = 1e-6;

[[noreturn]] void reject(const std::string& what) { throw std::invalid_argument("GmrDs: " + what); }

/// The last M-step of GmrDs::fit: moments of the responsibilities of `fitted`, lambda only where it does not bias
/// the regression (see GmrDs::fit).
GaussianMixture regression_moments(const GaussianMixture& fitted, const Eigen::MatrixXd& data, Index d, double lambda) {
  const Eigen::MatrixXd r = gmm_responsibilities(fitted, data);
  GaussianMixture out;
  double total_mass = 0.0;
  for (Index k = 0; k < r.rows(); ++k) {
    const double mass = r.row(k).sum();
    if (!(mass >= kMinComponentMass)) continue;
    Eigen::VectorXd mean = data * r.row(k).transpose() / mass;
    const Eigen::MatrixXd centred = data.colwise() - mean;
    Eigen::MatrixXd cov = (centred.array().rowwise() * r.row(k).array()).matrix() * centred.transpose() / mass;
    cov = 0.5 * (cov + cov.transpose());
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov.topLeftCorner(d, d), Eigen::EigenvaluesOnly);
    const double lo = eig.eigenvalues().minCoeff();
    const double hi = eig.eigenvalues().maxCoeff();
    if (!(hi > 0.0 && lo >= kMinRawReciprocalCondition * hi)) cov.topLeftCorner(d, d).diagonal().array() += lambda;
    cov.bottomRightCorner(d, d).diagonal().array() += lambda;
    out.weights.push_back(mass);
    out.means.push_back(std::move(mean));
    out.covariances.push_back(std::move(cov));
    total_mass += mass;
  }
  for (double& w : out.weights) w /= total_mass;
  return out;
}

}  // namespace

GmrDs::GmrDs(const GaussianMixture& joint, std::size_t d) : joint_(joint), d_(d) {
  if (d_ == 0) reject("d must be >= 1");
  const std::size_t k_count = joint_.weights.size();
  if (k_count == 0 || k_count > kMaxComponents) {
    reject("expected 1.." + std::to_string(kMaxComponents) + " components, got " + std::to_string(k_count));
  }
  if (joint_.means.size() != k_count || joint_.covariances.size() != k_count) {
    reject("expected as many means and covariances as weights (" + std::to_string(k_count) + "), got " +
           std::to_string(joint_.means.size()) + " means and " + std::to_string(joint_.covariances.size()) +
           " covariances");
  }
  const auto di = static_cast<Index>(d_);
  double weight_sum = 0.0;
  for (std::size_t k = 0; k < k_count; ++k) {
    const std::string which = "component " + std::to_string(k) + ": ";
    const double w = joint_.weights[k];
    if (!(std::isfinite(w) && w > 0.0)) reject(which + "weight must be finite and > 0, got " + std::to_string(w));
    weight_sum += w;
    const Eigen::VectorXd& mu = joint_.means[k];
    const Eigen::MatrixXd& s = joint_.covariances[k];
    if (mu.size() != 2 * di) {
      reject(which + "mean has size " + std::to_string(mu.size()) + ", expected 2d = " + std::to_string(2 * di));
    }
    if (s.rows() != 2 * di || s.cols() != 2 * di) {
      reject(which + "covariance is " + std::to_string(s.rows()) + "x" + std::to_string(s.cols()) +
             ", expected 2d x 2d = " + std::to_string(2 * di) + "x" + std::to_string(2 * di));
    }
    if (!mu.allFinite() || !s.allFinite()) reject(which + "mean and covariance must be finite");
    if ((s - s.transpose()).cwiseAbs().maxCoeff() > 1e-9 * s.cwiseAbs().maxCoeff()) {
      reject(which + "covariance must be symmetric");
    }
  }
  if (std::abs(weight_sum - 1.0) > 1e-6) reject("weights must sum to 1, got " + std::to_string(weight_sum));

  mu_x_.resize(k_count * d_);
  chol_inv_.resize(k_count * d_ * d_);
  log_norm_.resize(k_count);
  a_.resize(k_count * d_ * d_);
  b_.resize(k_count * d_);
  for (std::size_t k = 0; k < k_count; ++k) {
    const Eigen::VectorXd mu_x = joint_.means[k].head(di);
    const Eigen::VectorXd mu_dot = joint_.means[k].tail(di);
    const Eigen::MatrixXd s_x = joint_.covariances[k].topLeftCorner(di, di);
    const Eigen::MatrixXd s_dx = joint_.covariances[k].bottomLeftCorner(di, di);
    const Eigen::LLT<Eigen::MatrixXd> llt(s_x);
    const Eigen::MatrixXd l = llt.matrixL();
    if (llt.info() != Eigen::Success || !(l.diagonal().minCoeff() > 0.0)) {
      reject("component " + std::to_string(k) + ": S_x (the xi-block of the covariance) must be positive definite");
    }
    const Eigen::MatrixXd l_inv = l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(di, di));
    const Eigen::MatrixXd a = llt.solve(s_dx.transpose()).transpose();  // S_dx S_x^-1, S_x symmetric
    const Eigen::VectorXd b = mu_dot - a * mu_x;
    if (!l_inv.allFinite() || !a.allFinite() || !b.allFinite()) {
      reject("component " + std::to_string(k) + ": S_x is too ill-conditioned to invert");
    }
    log_norm_[k] = std::log(joint_.weights[k]) - l.diagonal().array().log().sum();
    for (Index i = 0; i < di; ++i) {
      mu_x_[k * d_ + static_cast<std::size_t>(i)] = mu_x[i];
      b_[k * d_ + static_cast<std::size_t>(i)] = b[i];
      for (Index j = 0; j < di; ++j) {
        const std::size_t at = (k * d_ + static_cast<std::size_t>(i)) * d_ + static_cast<std::size_t>(j);
        chol_inv_[at] = j <= i ? l_inv(i, j) : 0.0;
        a_[at] = a(i, j);
      }
    }
  }
}

GmrDs GmrDs::fit(const std::vector<Demonstration>& demos, const GmmFitOptions& options) {
  if (demos.empty()) throw std::invalid_argument("GmrDs::fit: expected at least one demonstration");
  const Index d = demos.front().pos.rows();
  Index samples = 0;
  for (std::size_t i = 0; i < demos.size(); ++i) {
    try {
      validate_demonstration(demos[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("GmrDs::fit: demonstration " + std::to_string(i) + ": " + e.what());
    }
    if (demos[i].pos.rows() != d) {
      throw std::invalid_argument("GmrDs::fit: demonstration " + std::to_string(i) + " has dimension " +
                                  std::to_string(demos[i].pos.rows()) + ", expected " + std::to_string(d) +
                                  " like demonstration 0");
    }
    samples += demos[i].pos.cols();
  }
  Eigen::MatrixXd data(2 * d, samples);
  Index col = 0;
  for (const Demonstration& demo : demos) {
    data.block(0, col, d, demo.pos.cols()) = demo.pos;
    data.block(d, col, d, demo.pos.cols()) = demo.vel;
    col += demo.pos.cols();
  }
  const GaussianMixture fitted = fit_gmm(data, options);
  const double lambda = gmm_regularization(data, options.regularization);
  return GmrDs(regression_moments(fitted, data, d, lambda), static_cast<std::size_t>(d));
}

GmrTables GmrDs::tables() const {
  return {mu_x_.data(), chol_inv_.data(), log_norm_.data(), a_.data(), b_.data(), log_norm_.size(), d_};
}

void GmrDs::evaluate(std::span<const double> xi, std::span<double> xi_dot) const {
  const GmrTables g = tables();
  switch (d_) {
    case 1: return gmr_kernel<1>(g, xi.data(), xi_dot.data());
    case 2: return gmr_kernel<2>(g, xi.data(), xi_dot.data());
    case 3: return gmr_kernel<3>(g, xi.data(), xi_dot.data());
    default: return gmr_kernel<0>(g, xi.data(), xi_dot.data());
  }
}

void GmrDs::mixing_weights(std::span<const double> xi, std::span<double> h) const {
  const GmrTables g = tables();
  std::array<double, kMaxComponents> log_h;  // filled by gmr_log_gates
  const double max_log = gmr_log_gates<0>(g, xi.data(), log_h.data());
  double total = 0.0;
  for (std::size_t k = 0; k < g.components; ++k) {
    h[k] = std::exp(log_h[k] - max_log);
    total += h[k];
  }
  for (std::size_t k = 0; k < g.components; ++k) h[k] /= total;
}

}  // namespace pma
