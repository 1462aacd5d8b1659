#pragma once
/// @file
/// Gaussian mixture models fitted by expectation-maximisation (docs/math.md §1, the "gmr" model). Pure: no I/O.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace pma {

/// p(z) = sum_k weights[k] N(z; means[k], covariances[k]) on R^D. The weights are positive and sum to 1; every
/// covariance is D x D symmetric positive definite.
struct GaussianMixture {
  std::vector<double> weights;
  std::vector<Eigen::VectorXd> means;
  std::vector<Eigen::MatrixXd> covariances;
};

/// Options of fit_gmm. Every field is validated by fit_gmm.
struct GmmFitOptions {
  /// K >= 1: the number of components requested (the result can hold fewer, see fit_gmm).
  int components = 7;
  /// Seed of the std::mt19937_64 that drives the k-means++ initialisation. Same seed, same data: bit-identical fit.
  std::uint64_t seed = 1;
  /// >= 1: EM iterations at most.
  int max_iterations = 300;
  /// > 0: EM stops when |L_i - L_{i-1}| <= tolerance * |L_{i-1}|, L the mean log-likelihood per sample.
  double tolerance = 1e-9;
  /// > 0: lambda = regularization * trace(cov(data)) / D is added to every covariance diagonal at every M-step, so
  /// that covariances stay positive definite on degenerate data (relative, so the fit is invariant to units).
  double regularization = 1e-8;
  /// >= 0: Lloyd iterations after the k-means++ seeding (0: the k-means++ seeds are used as they are).
  int kmeans_iterations = 100;
};

/// Fits a K-component Gaussian mixture to the columns of data (D x n, one sample per column) by EM:
///   E-step  r_ik = pi_k N(z_i; mu_k, S_k) / sum_j pi_j N(z_i; mu_j, S_j), in log space with log-sum-exp; the
///           log-densities use the Cholesky factor S_k = L L^T:
///           log N(z; mu, S) = -(D log 2pi + 2 sum_j log L_jj + |L^-1 (z - mu)|^2) / 2
///   M-step  N_k = sum_i r_ik, pi_k = N_k / n, mu_k = sum_i r_ik z_i / N_k,
///           S_k = sum_i r_ik (z_i - mu_k)(z_i - mu_k)^T / N_k + lambda I.
/// Initialisation: k-means++ seeding (first centre uniform, each next one drawn with probability proportional to the
/// squared distance to the nearest chosen centre) then Lloyd iterations; the clusters give the initial pi, mu, S.
/// Randomness uses the raw output of std::mt19937_64 only (uniform u = (rng() >> 11) 2^-53), never the
/// implementation-defined std distributions, so a seed gives the same fit with every standard library.
/// Empty components: during Lloyd iterations an empty cluster is re-seeded at the sample farthest from its assigned
/// centre; a cluster still empty after the last iteration (only possible when the data has fewer than K distinct
/// points), or an EM component whose mass N_k falls below 1e-6 of one sample, is dropped and the weights are
/// renormalised. So the result has between 1 and K components.
/// Throws std::invalid_argument on bad options (naming the option), on data that is empty, non-finite, has fewer
/// than K samples or zero variance; std::runtime_error if a covariance stops being positive definite (raise
/// regularization).
[[nodiscard]] GaussianMixture fit_gmm(const Eigen::MatrixXd& data, const GmmFitOptions& options);

/// lambda = relative * trace(cov(data)) / D: the absolute regularisation fit_gmm adds to covariance diagonals, with
/// cov(data) the biased (1/n) sample covariance. data must be non-empty.
[[nodiscard]] double gmm_regularization(const Eigen::MatrixXd& data, double relative);

/// The E-step on its own: the K x n matrix r(k, i) of responsibilities of the components for the columns of data,
/// each column summing to 1. Throws std::invalid_argument if the mixture is empty, malformed or a covariance is not
/// positive definite, or if data has the wrong number of rows.
[[nodiscard]] Eigen::MatrixXd gmm_responsibilities(const GaussianMixture& mixture, const Eigen::MatrixXd& data);

}  // namespace pma
