#include "metrics/loop_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pma {

SeriesSummary DurationSeries::summary() const {
  SeriesSummary s;
  s.count = samples_.size();
  if (samples_.empty()) return s;
  std::vector<double> sorted = samples_;
  std::sort(sorted.begin(), sorted.end());
  s.mean = std::accumulate(sorted.begin(), sorted.end(), 0.0) / static_cast<double>(sorted.size());
  const auto percentile = [&](double q) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
    return sorted[std::max<std::size_t>(rank, 1) - 1];
  };
  s.p50 = percentile(0.50);
  s.p99 = percentile(0.99);
  s.max = sorted.back();
  return s;
}

}  // namespace pma
