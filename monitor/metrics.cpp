#include "monitor/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pma {

MetricsAccumulator::MetricsAccumulator(double h, Eigen::VectorXd target) : h_(h), target_(std::move(target)) {
  if (!(std::isfinite(h_) && h_ > 0.0)) throw std::invalid_argument("metrics: h must be finite and > 0");
  if (target_.size() == 0 || !target_.allFinite()) {
    throw std::invalid_argument("metrics: the target must be non-empty and finite");
  }
  sum_sq_axis_.assign(dim(), 0.0);
}

void MetricsAccumulator::add(std::int64_t k, std::span<const double> xi, std::span<const double> reference) {
  double sq = 0.0;
  double final_sq = 0.0;
  for (std::size_t i = 0; i < xi.size(); ++i) {
    const double e = xi[i] - reference[i];
    sum_sq_axis_[i] += e * e;
    sq += e * e;
    const double ef = xi[i] - target_[static_cast<Eigen::Index>(i)];
    final_sq += ef * ef;
  }
  const double norm = std::sqrt(sq);
  sum_sq_ += sq;
  sum_abs_ += norm;
  sum_t_abs_ += static_cast<double>(k) * h_ * norm;
  max_error_ = std::max(max_error_, norm);
  last_final_sq_ = final_sq;
  ++samples_;
}

Metrics MetricsAccumulator::result() const {
  Metrics m;
  m.ise = h_ * sum_sq_;
  m.ise_axis.resize(sum_sq_axis_.size());
  std::transform(sum_sq_axis_.begin(), sum_sq_axis_.end(), m.ise_axis.begin(), [this](double s) { return h_ * s; });
  m.iae = h_ * sum_abs_;
  m.itae = h_ * sum_t_abs_;
  m.final_error = std::sqrt(last_final_sq_);
  m.max_error = max_error_;
  m.samples = samples_;
  return m;
}

}  // namespace pma
