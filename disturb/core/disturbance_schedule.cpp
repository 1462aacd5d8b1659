#include "disturb/core/disturbance_schedule.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string_view>
#include <utility>

#include "disturb/core/number_text.hpp"
#include "disturb/core/white_noise.hpp"

namespace pma {

namespace {

using detail::number_text;

std::string window_text(const StepWindow& w) {
  return "k = " + std::to_string(w.first) + ".." + std::to_string(w.last);
}

// Reserves room for `extra` more elements, growing geometrically so that many add() calls stay linear.
template <typename T>
void reserve_more(std::vector<T>& v, std::size_t extra) {
  const std::size_t needed = v.size() + extra;
  if (needed > v.capacity()) v.reserve(std::max(needed, 2 * v.capacity()));
}

// Computes one event's values into its window.size() x dim block (zero on the unmasked axes), one overload per
// profile. j is the index inside the window, step(j) = first + j the absolute step.
struct BlockFiller {
  std::span<double> block;
  std::size_t steps;
  std::int64_t first;
  double h;
  std::size_t dim;
  std::span<const std::size_t> axes;
  std::string_view name;

  [[nodiscard]] std::int64_t step(std::size_t j) const { return first + static_cast<std::int64_t>(j); }

  [[noreturn]] void refuse(const std::string& what, std::int64_t at) const {
    throw DisturbanceError(std::string(name) + " profile: " + what, at);
  }

  void require_finite(std::initializer_list<double> values, std::string_view what) const {
    for (const double v : values) {
      if (!std::isfinite(v)) refuse(std::string(what) + " must be finite, got " + number_text(v), first);
    }
  }

  // The plant rejects non-finite disturbances (docs/math.md §5); refusing them here names the step instead.
  void put(std::size_t j, std::size_t axis, double v) const {
    if (!std::isfinite(v)) {
      refuse("value " + number_text(v) + " at step " + std::to_string(step(j)) + " is not finite", step(j));
    }
    block[j * dim + axis] = v;
  }

  void broadcast(std::size_t j, double v) const {
    for (const std::size_t axis : axes) put(j, axis, v);
  }

  void operator()(const LinearProfile& p) const {
    require_finite({p.initial, p.increment}, "initial and increment");
    double d = p.initial;
    for (std::size_t j = 0; j < steps; ++j) {
      if (j > 0) d = p.increment + d;  // d_j = 0.1 + d_{j-1}, paper case 1
      broadcast(j, d);
    }
  }

  void operator()(const LogProfile& p) const {
    require_finite({p.initial}, "initial");
    const bool strict = p.semantics == LogSemantics::strict;
    double d = p.initial;
    for (std::size_t j = 0; j < steps; ++j) {
      if (j > 0) {  // d_j = ln(d_{j-1}), paper case 2
        if (d == 0.0) refuse("ln(0) at step " + std::to_string(step(j)) + " is not finite", step(j));
        if (d < 0.0 && strict) {
          throw DisturbanceError(std::string(name) + " profile (strict): ln(" + number_text(d, 5) + ") at step " +
                                     std::to_string(step(j)) + " is not real",
                                 step(j));
        }
        d = std::log(std::abs(d));
      }
      broadcast(j, d);
    }
  }

  void operator()(const StepProfile& p) const {
    require_finite({p.amplitude}, "amplitude");
    for (std::size_t j = 0; j < steps; ++j) broadcast(j, p.amplitude);
  }

  void operator()(const PulseProfile& p) const {
    require_finite({p.amplitude}, "amplitude");
    if (p.width_steps < 1 || p.period_steps < 1 || p.width_steps > p.period_steps) {
      refuse("expected 1 <= width_steps <= period_steps, got width_steps = " + std::to_string(p.width_steps) +
                 ", period_steps = " + std::to_string(p.period_steps),
             first);
    }
    for (std::size_t j = 0; j < steps; ++j) {
      const bool on = static_cast<std::int64_t>(j) % p.period_steps < p.width_steps;
      broadcast(j, on ? p.amplitude : 0.0);
    }
  }

  void operator()(const RampProfile& p) const {
    require_finite({p.slope, p.offset}, "slope and offset");
    // t_k - t_first = j h exactly as an integer times h, without the cancellation of k h - first h.
    for (std::size_t j = 0; j < steps; ++j) broadcast(j, p.offset + p.slope * (static_cast<double>(j) * h));
  }

  void operator()(const SinusoidProfile& p) const {
    require_finite({p.amplitude, p.frequency_hz, p.phase}, "amplitude, frequency_hz and phase");
    for (std::size_t j = 0; j < steps; ++j) {
      const double t = static_cast<double>(step(j)) * h;
      broadcast(j, p.amplitude * std::sin(2.0 * std::numbers::pi * p.frequency_hz * t + p.phase));
    }
  }

  void operator()(const NoiseProfile& p) const {
    if (!(p.stddev >= 0.0) || !std::isfinite(p.stddev)) {
      refuse("stddev must be finite and >= 0, got " + number_text(p.stddev), first);
    }
    for (std::size_t j = 0; j < steps; ++j) {
      for (const std::size_t axis : axes) put(j, axis, p.stddev * white_noise(p.seed, step(j), axis));
    }
  }

  void operator()(const ValuesProfile& p) const {
    if (p.rows.size() < steps) {
      refuse(std::to_string(p.rows.size()) + " rows for a window of " + std::to_string(steps) +
                 " steps (k = " + std::to_string(first) + ".." + std::to_string(step(steps - 1)) +
                 "), expected at least " + std::to_string(steps),
             first);
    }
    for (std::size_t j = 0; j < p.rows.size(); ++j) {
      const std::size_t width = p.rows[j].size();
      if (width != 1 && width != dim) {
        refuse("row " + std::to_string(j) + " (step " + std::to_string(step(j)) + ") has " + std::to_string(width) +
                   " values, expected 1 (broadcast) or " + std::to_string(dim) + " (one per axis)",
               step(j));
      }
    }
    for (std::size_t j = 0; j < steps; ++j) {
      const std::vector<double>& row = p.rows[j];
      if (row.size() == 1) {
        broadcast(j, row[0]);
      } else {
        for (const std::size_t axis : axes) put(j, axis, row[axis]);
      }
    }
  }
};

}  // namespace

DisturbanceSchedule::DisturbanceSchedule(std::size_t dim, double h) : dim_(dim), h_(h) {
  if (dim_ == 0) throw std::invalid_argument("DisturbanceSchedule: dim must be >= 1, got 0");
  if (!std::isfinite(h_) || !(h_ > 0.0)) {
    throw std::invalid_argument("DisturbanceSchedule: h must be finite and > 0, got " + number_text(h_));
  }
}

void DisturbanceSchedule::add(DisturbanceEvent event) {
  const StepWindow& w = event.window;
  const std::string_view name = profile_name(event.profile);
  auto refuse = [&](const std::string& what) {
    throw DisturbanceError(std::string(name) + " profile: " + what, w.first);
  };
  // first >= 0 before anything subtracts, so that last - first cannot overflow.
  if (w.first < 0) refuse("window " + window_text(w) + " starts before step 0");
  if (w.last < w.first) refuse("window " + window_text(w) + " is empty: there is no step to disturb");

  std::vector<std::size_t> axes = event.axes;
  if (axes.empty()) {
    axes.resize(dim_);
    for (std::size_t i = 0; i < dim_; ++i) axes[i] = i;
  }
  std::vector<bool> listed(dim_, false);
  for (const std::size_t axis : axes) {
    if (axis >= dim_) refuse("axis " + std::to_string(axis) + " out of range, expected < " + std::to_string(dim_));
    if (listed[axis]) refuse("axis " + std::to_string(axis) + " listed twice");
    listed[axis] = true;
  }

  const std::size_t steps = static_cast<std::size_t>(w.last - w.first) + 1;
  if (steps > (values_.max_size() - values_.size()) / dim_) {
    refuse("window " + window_text(w) + " is too long to precompute " + std::to_string(dim_) + " values a step");
  }
  std::vector<double> block(steps * dim_, 0.0);
  std::visit(BlockFiller{block, steps, w.first, h_, dim_, axes, name}, event.profile);

  // Everything that can throw happens before the schedule changes.
  reserve_more(values_, block.size());
  reserve_more(blocks_, 1);
  reserve_more(events_, 1);
  blocks_.push_back({w.first, w.last, values_.size()});
  values_.insert(values_.end(), block.begin(), block.end());
  first_ = events_.empty() ? w.first : std::min(first_, w.first);
  last_ = events_.empty() ? w.last : std::max(last_, w.last);
  events_.push_back(std::move(event));
}

void DisturbanceSchedule::value(std::int64_t k, std::span<double> d) const {
  if (d.size() != dim_) {
    throw std::invalid_argument("DisturbanceSchedule::value: d has size " + std::to_string(d.size()) + ", expected " +
                                std::to_string(dim_));
  }
  std::fill(d.begin(), d.end(), 0.0);
  if (k < first_ || k > last_) return;
  for (const Block& b : blocks_) {
    if (k < b.first || k > b.last) continue;
    const double* row = values_.data() + b.offset + static_cast<std::size_t>(k - b.first) * dim_;
    for (std::size_t i = 0; i < dim_; ++i) d[i] += row[i];
  }
}

std::optional<std::int64_t> DisturbanceSchedule::last_step() const {
  if (events_.empty()) return std::nullopt;
  return last_;
}

}  // namespace pma
