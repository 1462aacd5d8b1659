#pragma once

#include <cstddef>
#include <vector>

namespace pma {

/// Mean, median, 99th percentile and maximum of a series of durations (microseconds), ros2_control-style loop
/// statistics. Percentiles are nearest-rank: the smallest sample with at least that share of the samples at or
/// below it.
struct SeriesSummary {
  double mean = 0.0;
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};

class DurationSeries {
 public:
  void reserve(std::size_t n) { samples_.reserve(n); }
  void add(double value_us) { samples_.push_back(value_us); }
  [[nodiscard]] SeriesSummary summary() const;
  [[nodiscard]] const std::vector<double>& samples() const { return samples_; }

 private:
  std::vector<double> samples_;
};

}  // namespace pma
