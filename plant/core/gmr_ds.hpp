#pragma once
/// @file
/// The "gmr" model of docs/math.md §1: f_hat learned from demonstrations by Gaussian Mixture Regression.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "plant/core/demonstration.hpp"
#include "plant/core/dynamical_system.hpp"
#include "plant/core/gmm.hpp"

namespace pma {

/// The per-component tables of a GmrDs (see the class) as raw pointers, for gmr_kernel. d x d matrices row-major.
struct GmrTables {
  const double* mu_x;      ///< K d:    mu_x^k
  const double* chol_inv;  ///< K d d:  L_k^-1, lower triangular, S_x^k = L_k L_k^T
  const double* log_norm;  ///< K:      log pi_k - 0.5 log det S_x^k
  const double* a;         ///< K d d:  A_k
  const double* b;         ///< K d:    b_k
  std::size_t components;  ///< K
  std::size_t d;
};

/// Gaussian Mixture Regression over a joint mixture of z = (xi, xi_dot) in R^{2d}. With component k split as
///     mu^k = [mu_x^k; mu_dot^k],   S^k = [S_x^k  S_xd^k; S_dx^k  S_dd^k]   (d x d blocks),
/// f_hat is the conditional mean E[xi_dot | xi]:
///     f_hat(xi) = sum_k h_k(xi) (A_k xi + b_k),   A_k = S_dx^k (S_x^k)^-1,   b_k = mu_dot^k - A_k mu_x^k,
///     h_k(xi) = pi_k N(xi; mu_x^k, S_x^k) / sum_i pi_i N(xi; mu_x^i, S_x^i).
/// Everything that does not depend on xi is computed once at construction, so evaluate() costs, per component, one
/// triangular d x d product (the Mahalanobis distance |L_k^-1 (xi - mu_x^k)|^2 with S_x^k = L_k L_k^T), one exp and
/// one d x d product, with no allocation (loops unrolled at compile time for d = 1, 2, 3).
class GmrDs final : public DynamicalSystem {
 public:
  /// Cap on the number of components: evaluate() keeps the log-weights in a stack array of this size.
  static constexpr std::size_t kMaxComponents = 256;

  /// Throws std::invalid_argument unless d >= 1, the mixture has 1..kMaxComponents components, every mean has 2d
  /// finite entries, every covariance is 2d x 2d, finite and symmetric, with a positive definite S_x block, and the
  /// weights are positive and sum to 1 within 1e-6.
  GmrDs(const GaussianMixture& joint, std::size_t d);

  /// Learns the model from demonstrations: every sample (pos_j, vel_j) of every demonstration becomes a column
  /// z = (pos_j, vel_j) of the joint data, fitted by fit_gmm(data, options).
  /// The regression then uses one last M-step WITHOUT the regulariser lambda on the S_x block (the moments of the
  /// fitted responsibilities): with lambda, data from xi_dot = A xi + b would give A_k = A S_x (S_x + lambda I)^-1,
  /// biased by -A lambda (S_x + lambda I)^-1, which is large for thin components; without it A_k = A exactly. A
  /// component whose raw S_x is numerically singular (reciprocal condition number below 1e-10, e.g. straight-line
  /// demonstrations) keeps S_x + lambda I. lambda stays on the S_dd diagonal, which keeps the joint covariance
  /// positive definite and does not enter f_hat. Components whose mass falls below 1e-6 sample are dropped.
  /// Throws std::invalid_argument if demos is empty, a demonstration is invalid (see validate_demonstration), the
  /// demonstrations differ in dimension, or fit_gmm rejects the data or options.
  [[nodiscard]] static GmrDs fit(const std::vector<Demonstration>& demos, const GmmFitOptions& options);

  [[nodiscard]] std::size_t dim() const override { return d_; }
  [[nodiscard]] std::size_t components() const { return log_norm_.size(); }
  /// The joint mixture over (xi, xi_dot) that the regression was built from.
  [[nodiscard]] const GaussianMixture& mixture() const { return joint_; }

  /// f_hat(xi). xi and xi_dot have size dim() and must not overlap. Const, thread-safe, allocation-free.
  void evaluate(std::span<const double> xi, std::span<double> xi_dot) const override;

  /// Views of the tables for gmr_kernel; valid as long as this model.
  [[nodiscard]] GmrTables tables() const;

  /// The mixing weights h_k(xi), k = 0..components()-1, written into h (size components()); they sum to 1.
  void mixing_weights(std::span<const double> xi, std::span<double> h) const;

 private:
  GaussianMixture joint_;
  std::size_t d_;
  // Per component k, flat and contiguous; d x d matrices row-major.
  std::vector<double> mu_x_;      // K d:    mu_x^k
  std::vector<double> chol_inv_;  // K d d:  L_k^-1, lower triangular (S_x^-1 = L^-T L^-1 in factored form)
  std::vector<double> log_norm_;  // K:      log pi_k - 0.5 log det S_x^k (the common -d/2 log 2pi cancels in h_k)
  std::vector<double> a_;         // K d d:  A_k = S_dx^k (S_x^k)^-1
  std::vector<double> b_;         // K d:    b_k = mu_dot^k - A_k mu_x^k
};

/// log h_k + const = log_norm_k - |L_k^-1 (xi - mu_x^k)|^2 / 2 into log_h (g.components entries); returns the
/// maximum. kD > 0 fixes the dimension at compile time (must equal g.d; fully unrolled loops for the common
/// d = 1..3), kD = 0 takes g.d at run time.
template <std::size_t kD>
inline double gmr_log_gates(const GmrTables& g, const double* xi, double* log_h) {
  const std::size_t d = kD == 0 ? g.d : kD;
  double max_log = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < g.components; ++k) {
    const double* mu = g.mu_x + k * d;
    const double* l_inv = g.chol_inv + k * d * d;
    double maha = 0.0;
    for (std::size_t i = 0; i < d; ++i) {
      double y = 0.0;
      for (std::size_t j = 0; j <= i; ++j) y += l_inv[i * d + j] * (xi[j] - mu[j]);
      maha += y * y;
    }
    log_h[k] = g.log_norm[k] - 0.5 * maha;
    max_log = std::max(max_log, log_h[k]);
  }
  return max_log;
}

/// f_hat(xi) = sum_k h_k(xi) (A_k xi + b_k) (docs/math.md §1), with the weights exp(log h_k - max) normalised at the
/// end. GmrDs::evaluate dispatches to it, and a caller that knows the concrete type (the episode runner's fast path)
/// calls it directly: same arithmetic, same bits. kD as for gmr_log_gates; xi and xi_dot must not overlap.
template <std::size_t kD>
inline void gmr_kernel(const GmrTables& g, const double* xi, double* xi_dot) {
  const std::size_t d = kD == 0 ? g.d : kD;
  std::array<double, GmrDs::kMaxComponents> log_h;  // filled before use; no zeroing on the hot path
  // Subtracting the largest log-weight keeps the largest exp at 1, so the sum never underflows to 0.
  const double max_log = gmr_log_gates<kD>(g, xi, log_h.data());
  for (std::size_t i = 0; i < d; ++i) xi_dot[i] = 0.0;
  double total = 0.0;
  for (std::size_t k = 0; k < g.components; ++k) {
    const double w = std::exp(log_h[k] - max_log);
    total += w;
    const double* a = g.a + k * d * d;
    const double* b = g.b + k * d;
    for (std::size_t i = 0; i < d; ++i) {
      double acc = b[i];
      for (std::size_t j = 0; j < d; ++j) acc += a[i * d + j] * xi[j];
      xi_dot[i] += w * acc;
    }
  }
  const double inv_total = 1.0 / total;
  for (std::size_t i = 0; i < d; ++i) xi_dot[i] *= inv_total;
}

}  // namespace pma
