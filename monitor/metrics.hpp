#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace pma {

/// Tracking performance of one run (SPEC section 6), e_k = xi_k - xi*_k over the samples k = 0..N:
///     ISE = h sum |e_k|^2 (and per axis), IAE = h sum |e_k|, ITAE = h sum t_k |e_k|,
///     final error = |xi_N - xi_f|, max error = max_k |e_k|.
struct Metrics {
  double ise = 0.0;
  std::vector<double> ise_axis;
  double iae = 0.0;
  double itae = 0.0;
  double final_error = 0.0;
  double max_error = 0.0;
  std::int64_t samples = 0;
};

/// Accumulates Metrics one sample at a time, so an in-process episode, a plant node and a monitor that only sees
/// the topics all compute them with the same arithmetic in the same order.
class MetricsAccumulator {
 public:
  /// Throws std::invalid_argument unless h > 0 and target is non-empty and finite.
  MetricsAccumulator(double h, Eigen::VectorXd target);

  /// Adds sample k (xi_k, xi*_k), both of size dim(). Samples must come in order k = 0, 1, ...
  void add(std::int64_t k, std::span<const double> xi, std::span<const double> reference);

  [[nodiscard]] std::size_t dim() const { return static_cast<std::size_t>(target_.size()); }
  [[nodiscard]] Metrics result() const;

 private:
  double h_;
  Eigen::VectorXd target_;
  std::vector<double> sum_sq_axis_;
  double sum_sq_ = 0.0;
  double sum_abs_ = 0.0;
  double sum_t_abs_ = 0.0;
  double max_error_ = 0.0;
  double last_final_sq_ = 0.0;
  std::int64_t samples_ = 0;
};

}  // namespace pma
