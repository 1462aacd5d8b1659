#include "metrics/metrics.hpp"

#include <stdexcept>
#include <string>

namespace pma {

MetricsAccumulator::MetricsAccumulator(double h, Eigen::VectorXd target) : h_(h), target_(std::move(target)) {
  if (!(std::isfinite(h_) && h_ > 0.0)) throw std::invalid_argument("metrics: h must be finite and > 0");
  if (target_.size() == 0 || !target_.allFinite()) {
    throw std::invalid_argument("metrics: the target must be non-empty and finite");
  }
  sum_sq_axis_.assign(dim(), 0.0);
}

void MetricsAccumulator::restore(const MetricsSums& sums, std::span<const double> sum_sq_axis) {
  if (sum_sq_axis.size() != dim()) {
    throw std::invalid_argument("metrics: expected " + std::to_string(dim()) + " per-axis sums, got " +
                                std::to_string(sum_sq_axis.size()));
  }
  sums_ = sums;
  std::copy(sum_sq_axis.begin(), sum_sq_axis.end(), sum_sq_axis_.begin());
}

Metrics MetricsAccumulator::result() const {
  Metrics m;
  m.ise = h_ * sums_.sum_sq;
  m.ise_axis.resize(sum_sq_axis_.size());
  std::transform(sum_sq_axis_.begin(), sum_sq_axis_.end(), m.ise_axis.begin(), [this](double s) { return h_ * s; });
  m.iae = h_ * sums_.sum_abs;
  m.itae = h_ * sums_.sum_t_abs;
  m.final_error = std::sqrt(sums_.last_final_sq);
  m.max_error = sums_.max_error;
  m.samples = sums_.samples;
  return m;
}

}  // namespace pma
