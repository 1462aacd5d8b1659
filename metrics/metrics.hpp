#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pma {

/// Tracking performance of one run (docs/math.md §6), e_k = xi_k - xi*_k over the samples k = 0..N:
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

/// The running sums behind Metrics, except the per-axis sums of e_j^2 (a caller-owned array of d entries).
struct MetricsSums {
  double sum_sq = 0.0;         ///< sum |e_k|^2
  double sum_abs = 0.0;        ///< sum |e_k|
  double sum_t_abs = 0.0;      ///< sum t_k |e_k|
  double max_error = 0.0;      ///< max |e_k|
  double last_final_sq = 0.0;  ///< |xi_k - xi_f|^2 of the latest sample
  std::int64_t samples = 0;
  friend bool operator==(const MetricsSums&, const MetricsSums&) = default;
};

/// Adds sample k (xi_k, xi*_k) of dimension d to the sums (docs/math.md §6), t_k = k h:
///     e = xi_k - xi*_k;  sum_sq_axis_j += e_j^2;  sum_sq += |e|^2;  sum_abs += |e|;  sum_t_abs += t_k |e|;
///     max_error = max(max_error, |e|);  last_final_sq = |xi_k - xi_f|^2.
/// The one implementation: MetricsAccumulator::add and the episode runner's fast path both call it, so they produce
/// the same bits (with d a compile-time constant the loop unrolls).
inline void metrics_add(MetricsSums& m, double* sum_sq_axis, const double* target, double h, std::int64_t k,
                        const double* xi, const double* reference, std::size_t d) {
  double sq = 0.0;
  double final_sq = 0.0;
  for (std::size_t i = 0; i < d; ++i) {
    const double e = xi[i] - reference[i];
    sum_sq_axis[i] += e * e;
    sq += e * e;
    const double ef = xi[i] - target[i];
    final_sq += ef * ef;
  }
  const double norm = std::sqrt(sq);
  m.sum_sq += sq;
  m.sum_abs += norm;
  m.sum_t_abs += static_cast<double>(k) * h * norm;
  m.max_error = std::max(m.max_error, norm);
  m.last_final_sq = final_sq;
  ++m.samples;
}

/// Accumulates Metrics one sample at a time, so an in-process episode, a plant node and a monitor that only sees
/// the topics all compute them with the same arithmetic in the same order.
class MetricsAccumulator {
 public:
  /// Throws std::invalid_argument unless h > 0 and target is non-empty and finite.
  MetricsAccumulator(double h, Eigen::VectorXd target);

  /// Adds sample k (xi_k, xi*_k), both of size dim(). Samples must come in order k = 0, 1, ...
  void add(std::int64_t k, std::span<const double> xi, std::span<const double> reference) {
    metrics_add(sums_, sum_sq_axis_.data(), target_.data(), h_, k, xi.data(), reference.data(), xi.size());
  }

  [[nodiscard]] std::size_t dim() const { return static_cast<std::size_t>(target_.size()); }
  [[nodiscard]] double h() const { return h_; }
  [[nodiscard]] const Eigen::VectorXd& target() const { return target_; }
  [[nodiscard]] Metrics result() const;

  /// The running sums and the per-axis sums of e_j^2 (dim() entries).
  [[nodiscard]] const MetricsSums& sums() const { return sums_; }
  [[nodiscard]] std::span<const double> sum_sq_axis() const { return sum_sq_axis_; }
  /// Replaces them (sum_sq_axis of size dim(), else std::invalid_argument), e.g. after an episode runner called
  /// metrics_add on its own locals; result() then reports them.
  void restore(const MetricsSums& sums, std::span<const double> sum_sq_axis);

 private:
  double h_;
  Eigen::VectorXd target_;
  std::vector<double> sum_sq_axis_;
  MetricsSums sums_;
};

}  // namespace pma
