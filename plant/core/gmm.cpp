#include "plant/core/gmm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

namespace pma {
namespace {

using Eigen::Index;

// An EM component whose mass N_k = sum_i r_ik is below this (in samples) explains nothing and is dropped.
constexpr double kMinComponentMass = 1e-6;

/// Uniform draws from the raw 64-bit output of mt19937_64, which the standard fixes bit for bit (unlike
/// std::uniform_*_distribution): u = (rng() >> 11) 2^-53 in [0, 1), on the 2^-53 grid.
class UniformSource {
 public:
  explicit UniformSource(std::uint64_t seed) : rng_(seed) {}

  double next() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

  /// floor(u n) in [0, n).
  Index index(Index n) {
    const auto i = static_cast<Index>(next() * static_cast<double>(n));
    return std::min(i, n - 1);
  }

 private:
  std::mt19937_64 rng_;
};

void validate_inputs(const Eigen::MatrixXd& data, const GmmFitOptions& options) {
  if (options.components < 1) {
    throw std::invalid_argument("fit_gmm: GmmFitOptions::components must be >= 1, got " +
                                std::to_string(options.components));
  }
  if (options.max_iterations < 1) {
    throw std::invalid_argument("fit_gmm: GmmFitOptions::max_iterations must be >= 1, got " +
                                std::to_string(options.max_iterations));
  }
  if (!(std::isfinite(options.tolerance) && options.tolerance > 0.0)) {
    throw std::invalid_argument("fit_gmm: GmmFitOptions::tolerance must be finite and > 0, got " +
                                std::to_string(options.tolerance));
  }
  if (!(std::isfinite(options.regularization) && options.regularization > 0.0)) {
    throw std::invalid_argument("fit_gmm: GmmFitOptions::regularization must be finite and > 0, got " +
                                std::to_string(options.regularization));
  }
  if (options.kmeans_iterations < 0) {
    throw std::invalid_argument("fit_gmm: GmmFitOptions::kmeans_iterations must be >= 0, got " +
                                std::to_string(options.kmeans_iterations));
  }
  if (data.rows() < 1) throw std::invalid_argument("fit_gmm: data must have at least one row (dimension D >= 1)");
  if (data.cols() < options.components) {
    throw std::invalid_argument(
        "fit_gmm: data has " + std::to_string(data.cols()) +
        " samples, expected at least GmmFitOptions::components = " + std::to_string(options.components));
  }
  if (!data.allFinite()) throw std::invalid_argument("fit_gmm: data must be finite (found NaN or infinity)");
}

/// k-means++ seeding: the first centre is a uniformly drawn sample, each next one a sample drawn with probability
/// proportional to its squared distance to the nearest centre chosen so far. If every sample coincides with a centre
/// (fewer distinct points than K) the next centre is drawn uniformly and duplicates one; Lloyd then leaves it empty.
Eigen::MatrixXd kmeans_plus_plus(const Eigen::MatrixXd& data, Index k, UniformSource& uniform) {
  const Index n = data.cols();
  Eigen::MatrixXd centres(data.rows(), k);
  centres.col(0) = data.col(uniform.index(n));
  Eigen::VectorXd dist2 = (data.colwise() - centres.col(0)).colwise().squaredNorm().transpose();
  for (Index c = 1; c < k; ++c) {
    const double total = dist2.sum();
    Index pick = -1;
    if (total > 0.0) {
      const double target = uniform.next() * total;
      double cumulative = 0.0;
      for (Index i = 0; i < n; ++i) {
        if (dist2[i] <= 0.0) continue;
        pick = i;  // the last sample with positive weight absorbs the rounding of the cumulative sum
        cumulative += dist2[i];
        if (cumulative > target) break;
      }
    } else {
      pick = uniform.index(n);
    }
    centres.col(c) = data.col(pick);
    dist2 = dist2.cwiseMin((data.colwise() - centres.col(c)).colwise().squaredNorm().transpose());
  }
  return centres;
}

/// Nearest centre of every sample (ties: the lowest index). Returns true if a label changed.
bool assign_to_nearest(const Eigen::MatrixXd& data, const Eigen::MatrixXd& centres, std::vector<Index>& labels,
                       Eigen::VectorXd& dist2) {
  bool changed = false;
  for (Index i = 0; i < data.cols(); ++i) {
    Index best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (Index c = 0; c < centres.cols(); ++c) {
      const double d2 = (data.col(i) - centres.col(c)).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = c;
      }
    }
    if (labels[i] != best) changed = true;
    labels[i] = best;
    dist2[i] = best_d2;
  }
  return changed;
}

/// Lloyd iterations from the given centres. Returns the final labels, consistent with the final centres.
std::vector<Index> lloyd(const Eigen::MatrixXd& data, Eigen::MatrixXd& centres, int iterations) {
  const Index n = data.cols();
  const Index k = centres.cols();
  std::vector<Index> labels(static_cast<std::size_t>(n), -1);
  Eigen::VectorXd dist2(n);
  assign_to_nearest(data, centres, labels, dist2);
  std::vector<Index> counts(static_cast<std::size_t>(k));
  std::vector<bool> taken(static_cast<std::size_t>(n));
  for (int it = 0; it < iterations; ++it) {
    centres.setZero();
    std::fill(counts.begin(), counts.end(), 0);
    for (Index i = 0; i < n; ++i) {
      centres.col(labels[i]) += data.col(i);
      ++counts[labels[i]];
    }
    bool reseeded = false;
    std::fill(taken.begin(), taken.end(), false);
    for (Index c = 0; c < k; ++c) {
      if (counts[c] > 0) {
        centres.col(c) /= static_cast<double>(counts[c]);
        continue;
      }
      // Empty cluster: re-seed it at the sample worst served by its centre (deterministic, no randomness).
      Index far = -1;
      for (Index i = 0; i < n; ++i) {
        if (!taken[i] && dist2[i] > 0.0 && (far < 0 || dist2[i] > dist2[far])) far = i;
      }
      if (far >= 0) {
        taken[far] = true;
        centres.col(c) = data.col(far);
        reseeded = true;
      } else {
        centres.col(c) = data.col(0);  // fewer distinct points than clusters: stays empty, dropped later
      }
    }
    const bool changed = assign_to_nearest(data, centres, labels, dist2);
    if (!changed && !reseeded) break;
  }
  return labels;
}

/// Weighted moments of the samples with weights w (sum_w > 0): the mean and the covariance plus lambda I.
void weighted_moments(const Eigen::MatrixXd& data, const Eigen::RowVectorXd& w, double sum_w, double lambda,
                      Eigen::VectorXd& mean, Eigen::MatrixXd& cov) {
  mean = data * w.transpose() / sum_w;
  const Eigen::MatrixXd centred = data.colwise() - mean;
  cov = (centred.array().rowwise() * w.array()).matrix() * centred.transpose() / sum_w;
  cov = 0.5 * (cov + cov.transpose());  // exact symmetry for the Cholesky factorisation
  cov.diagonal().array() += lambda;
}

GaussianMixture mixture_from_labels(const Eigen::MatrixXd& data, const std::vector<Index>& labels, Index k,
                                    double lambda) {
  const Index n = data.cols();
  GaussianMixture mixture;
  for (Index c = 0; c < k; ++c) {
    Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(n);
    for (Index i = 0; i < n; ++i) {
      if (labels[i] == c) w[i] = 1.0;
    }
    const double count = w.sum();
    if (count == 0.0) continue;  // fewer distinct points than clusters (documented: dropped)
    Eigen::VectorXd mean;
    Eigen::MatrixXd cov;
    weighted_moments(data, w, count, lambda, mean, cov);
    mixture.weights.push_back(count / static_cast<double>(n));
    mixture.means.push_back(std::move(mean));
    mixture.covariances.push_back(std::move(cov));
  }
  return mixture;
}

/// log_p(k, i) = log pi_k + log N(z_i; mu_k, S_k). Returns the index of the first component whose covariance has no
/// Cholesky factor, or nullopt on success.
std::optional<std::size_t> log_weighted_densities(const GaussianMixture& mixture, const Eigen::MatrixXd& data,
                                                  Eigen::MatrixXd& log_p) {
  const Index d = data.rows();
  const double log_2pi_d = static_cast<double>(d) * std::log(2.0 * std::numbers::pi);
  log_p.resize(static_cast<Index>(mixture.weights.size()), data.cols());
  for (std::size_t k = 0; k < mixture.weights.size(); ++k) {
    const Eigen::LLT<Eigen::MatrixXd> llt(mixture.covariances[k]);
    if (llt.info() != Eigen::Success) return k;
    Eigen::MatrixXd y = data.colwise() - mixture.means[k];
    llt.matrixL().solveInPlace(y);
    const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
    if (!std::isfinite(log_det)) return k;
    log_p.row(static_cast<Index>(k)) =
        (std::log(mixture.weights[k]) - 0.5 * (log_2pi_d + log_det)) - 0.5 * y.colwise().squaredNorm().array();
  }
  return std::nullopt;
}

/// Turns log_p into responsibilities in place (log-sum-exp per column, max-subtracted); returns the mean
/// log-likelihood per sample.
double normalise_responsibilities(Eigen::MatrixXd& log_p) {
  double total = 0.0;
  for (Index i = 0; i < log_p.cols(); ++i) {
    const double m = log_p.col(i).maxCoeff();
    const double lse = m + std::log((log_p.col(i).array() - m).exp().sum());
    log_p.col(i) = (log_p.col(i).array() - lse).exp();
    total += lse;
  }
  return total / static_cast<double>(log_p.cols());
}

[[noreturn]] void throw_not_spd(std::size_t component, int iteration) {
  throw std::runtime_error("fit_gmm: the covariance of component " + std::to_string(component) +
                           " is not positive definite at EM iteration " + std::to_string(iteration) +
                           "; increase GmmFitOptions::regularization");
}

}  // namespace

double gmm_regularization(const Eigen::MatrixXd& data, double relative) {
  if (data.size() == 0) throw std::invalid_argument("gmm_regularization: data must be non-empty");
  const Eigen::VectorXd mean = data.rowwise().mean();
  // trace(cov) = mean squared distance to the mean
  const double trace = (data.colwise() - mean).colwise().squaredNorm().mean();
  return relative * trace / static_cast<double>(data.rows());
}

Eigen::MatrixXd gmm_responsibilities(const GaussianMixture& mixture, const Eigen::MatrixXd& data) {
  const std::size_t k = mixture.weights.size();
  if (k == 0 || mixture.means.size() != k || mixture.covariances.size() != k) {
    throw std::invalid_argument(
        "gmm_responsibilities: expected a non-empty mixture with as many means and "
        "covariances as weights");
  }
  for (std::size_t c = 0; c < k; ++c) {
    if (mixture.means[c].size() != data.rows() || mixture.covariances[c].rows() != data.rows() ||
        mixture.covariances[c].cols() != data.rows()) {
      throw std::invalid_argument("gmm_responsibilities: component " + std::to_string(c) +
                                  " does not match the data dimension " + std::to_string(data.rows()));
    }
    if (!(mixture.weights[c] > 0.0)) {
      throw std::invalid_argument("gmm_responsibilities: weight " + std::to_string(c) + " must be > 0");
    }
  }
  Eigen::MatrixXd r;
  if (const auto bad = log_weighted_densities(mixture, data, r)) {
    throw std::invalid_argument("gmm_responsibilities: the covariance of component " + std::to_string(*bad) +
                                " is not positive definite");
  }
  normalise_responsibilities(r);
  return r;
}

GaussianMixture fit_gmm(const Eigen::MatrixXd& data, const GmmFitOptions& options) {
  validate_inputs(data, options);
  const double lambda = gmm_regularization(data, options.regularization);
  if (!(lambda > 0.0)) {
    throw std::invalid_argument("fit_gmm: the data has zero variance (all samples equal); expected spread data");
  }

  UniformSource uniform(options.seed);
  Eigen::MatrixXd centres = kmeans_plus_plus(data, options.components, uniform);
  const std::vector<Index> labels = lloyd(data, centres, options.kmeans_iterations);
  GaussianMixture mixture = mixture_from_labels(data, labels, centres.cols(), lambda);

  Eigen::MatrixXd r;
  double previous = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < options.max_iterations; ++it) {
    if (const auto bad = log_weighted_densities(mixture, data, r)) throw_not_spd(*bad, it);
    const double mean_log_likelihood = normalise_responsibilities(r);
    if (std::isfinite(previous) && std::abs(mean_log_likelihood - previous) <= options.tolerance * std::abs(previous)) {
      break;
    }
    previous = mean_log_likelihood;

    GaussianMixture next;
    for (std::size_t k = 0; k < mixture.weights.size(); ++k) {
      const Eigen::RowVectorXd w = r.row(static_cast<Index>(k));
      const double mass = w.sum();
      if (!(mass >= kMinComponentMass)) continue;  // lost all its points (documented: dropped)
      Eigen::VectorXd mean;
      Eigen::MatrixXd cov;
      weighted_moments(data, w, mass, lambda, mean, cov);
      next.weights.push_back(mass);
      next.means.push_back(std::move(mean));
      next.covariances.push_back(std::move(cov));
    }
    double total_mass = 0.0;
    for (const double m : next.weights) total_mass += m;
    for (double& w : next.weights) w /= total_mass;  // = N_k / n, renormalised over the kept components
    mixture = std::move(next);
  }
  return mixture;
}

}  // namespace pma
