#include "web/live_runs.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace pma::web {
namespace {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto n = static_cast<std::size_t>(std::floor(q * static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n), values.end());
  return values[n];
}

}  // namespace

LiveRuns::LiveRuns(LiveRunsLimits limits) : limits_(limits) {
  limits_.points = std::max<std::size_t>(limits_.points, 4);
  limits_.runs = std::max<std::size_t>(limits_.runs, 1);
}

void LiveRuns::start(const RunStart& start) {
  if (start.dim == 0 || !(start.h > 0.0) || start.target.size() != start.dim) return;
  std::lock_guard lock(mutex_);
  Run run;
  run.row.id = start.id;
  run.row.mode = start.mode;
  run.row.scenario = start.scenario;
  run.row.status = "recording";
  run.row.steps = start.steps;
  run.dim = start.dim;
  run.h = start.h;
  run.metrics.emplace(
      start.h, Eigen::Map<const Eigen::VectorXd>(start.target.data(), static_cast<Eigen::Index>(start.target.size())));
  std::erase(order_, start.id);
  order_.push_back(start.id);
  runs_.insert_or_assign(start.id, std::move(run));
  trim_locked();
  ++version_;
}

void LiveRuns::trim_locked() {
  // The oldest finished runs go first; live ones only when nothing else is left to drop.
  while (order_.size() > limits_.runs) {
    auto victim =
        std::find_if(order_.begin(), order_.end(), [&](const std::string& id) { return !runs_[id].row.live; });
    if (victim == order_.end()) victim = order_.begin();
    runs_.erase(*victim);
    order_.erase(victim);
  }
}

void LiveRuns::add_row(const std::string& id, std::int64_t k, std::span<const double> xi,
                       std::span<const double> reference, std::span<const double> d, Clock::time_point arrival) {
  std::lock_guard lock(mutex_);
  const auto it = runs_.find(id);
  if (it == runs_.end()) return;
  Run& run = it->second;
  if (!run.row.live || xi.size() != run.dim || reference.size() != run.dim || k <= run.row.step) return;
  run.metrics->add(k, xi, reference);
  run.row.step = k;
  run.row.ise = run.metrics->result().ise;
  if (run.last_arrival) {
    run.intervals_us.push_back(std::chrono::duration<double, std::micro>(arrival - *run.last_arrival).count());
    if (run.intervals_us.size() > limits_.intervals) run.intervals_us.pop_front();
  }
  run.last_arrival = arrival;

  const bool disturbed = std::any_of(d.begin(), d.end(), [](double v) { return v != 0.0; });
  if (disturbed && run.disturbance_open) {
    run.disturbances.back().last = k;
  } else if (disturbed && run.disturbances.size() < limits_.markers) {
    run.disturbances.push_back({k, k});
    run.disturbance_open = true;
  } else if (!disturbed) {
    run.disturbance_open = false;
  }

  SeriesPoint point{
      k, static_cast<double>(k) * run.h, {xi.begin(), xi.end()}, {reference.begin(), reference.end()}, run.row.ise};
  if (k % run.stride != 0) {
    run.last = std::move(point);
  } else {
    run.last.reset();
    run.points.push_back(std::move(point));
    if (run.points.size() >= limits_.points) {
      // Twice the stride: every other kept step goes, so a long run keeps a bounded, evenly spaced series.
      run.stride *= 2;
      std::erase_if(run.points, [&](const SeriesPoint& p) { return p.k % run.stride != 0; });
    }
  }
  ++version_;
}

void LiveRuns::gains_applied(const std::string& id, std::int64_t step) {
  std::lock_guard lock(mutex_);
  const auto it = runs_.find(id);
  if (it == runs_.end() || it->second.gains_steps.size() >= limits_.markers) return;
  it->second.gains_steps.push_back(step);
  ++version_;
}

void LiveRuns::set_faults(const std::string& id, std::uint64_t faults) {
  std::lock_guard lock(mutex_);
  const auto it = runs_.find(id);
  if (it == runs_.end() || it->second.row.faults == faults) return;
  it->second.row.faults = faults;
  ++version_;
}

void LiveRuns::finish(const std::string& id, const RunFinish& finish) {
  std::lock_guard lock(mutex_);
  const auto it = runs_.find(id);
  if (it == runs_.end()) return;
  RunRow& row = it->second.row;
  row.live = false;
  row.status = finish.status;
  row.ise = finish.ise;
  row.faults = finish.faults;
  row.late_commands = finish.late_commands;
  row.missing_commands = finish.missing_commands;
  row.period_p50_us = finish.period_p50_us;
  row.period_p99_us = finish.period_p99_us;
  row.period_observed = false;
  it->second.intervals_us.clear();
  ++version_;
}

RunRow LiveRuns::row_of_locked(const Run& run) const {
  RunRow row = run.row;
  if (row.live && !run.intervals_us.empty()) {
    const std::vector<double> intervals(run.intervals_us.begin(), run.intervals_us.end());
    row.period_p50_us = percentile(intervals, 0.5);
    row.period_p99_us = percentile(intervals, 0.99);
    row.period_observed = true;
  }
  return row;
}

std::vector<RunRow> LiveRuns::table() const {
  std::lock_guard lock(mutex_);
  std::vector<RunRow> rows;
  rows.reserve(order_.size());
  for (const std::string& id : order_) rows.push_back(row_of_locked(runs_.at(id)));
  return rows;
}

std::optional<RunView> LiveRuns::view(const std::string& id, std::int64_t after) const {
  std::lock_guard lock(mutex_);
  const auto it = runs_.find(id);
  if (it == runs_.end()) return std::nullopt;
  const Run& run = it->second;
  RunView v;
  v.row = row_of_locked(run);
  v.dim = run.dim;
  v.h = run.h;
  v.stride = run.stride;
  const auto first = std::upper_bound(run.points.begin(), run.points.end(), after,
                                      [](std::int64_t k, const SeriesPoint& p) { return k < p.k; });
  v.points.assign(first, run.points.end());
  if (run.last && run.last->k > after) v.points.push_back(*run.last);
  v.disturbances = run.disturbances;
  v.gains_steps = run.gains_steps;
  return v;
}

std::uint64_t LiveRuns::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

}  // namespace pma::web
