#pragma once
/// @file
/// The disturbance u_dist applied by the plant at step k (docs/math.md §5): a sum of events, each a profile
/// over a step window on a set of axes, and 0 outside every window. Every value is computed and validated
/// when an event is added, so that value(k), called once per simulation step, is a lookup.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "disturb/core/profile.hpp"
#include "disturb/core/step_window.hpp"

namespace pma {

/// One disturbance: `profile` applied on the steps of `window` to the listed axes (empty = all axes).
struct DisturbanceEvent {
  StepWindow window;
  DisturbanceProfile profile;
  std::vector<std::size_t> axes;
};

/// An event refused by DisturbanceSchedule::add. step() is the step whose value is refused (ln of a negative
/// number in strict mode, ln(0), a non-finite value), or the window's first step when the event as a whole is
/// (a bad axis, pulse width, stddev, values row count or width, an empty window).
class DisturbanceError : public std::invalid_argument {
 public:
  DisturbanceError(const std::string& message, std::int64_t step) : std::invalid_argument(message), step_(step) {}
  [[nodiscard]] std::int64_t step() const noexcept { return step_; }

 private:
  std::int64_t step_;
};

/// The disturbance schedule of one run: d(k) = sum over events e with k in e.window of d_e(k) on e's axes.
class DisturbanceSchedule {
 public:
  /// Throws std::invalid_argument unless dim >= 1 and h is finite and > 0.
  DisturbanceSchedule(std::size_t dim, double h);

  /// Validates the event and precomputes its window.size() x dim values. Throws DisturbanceError (leaving the
  /// schedule unchanged) when the window is empty or starts before step 0, an axis is >= dim() or listed
  /// twice, a parameter is out of range or not finite, or a value would not be a finite real number.
  void add(DisturbanceEvent event);

  /// Writes d(k) into d (d.size() == dim(), else std::invalid_argument): the sum over the events in insertion
  /// order, exactly 0 outside every window. Never allocates.
  void value(std::int64_t k, std::span<double> d) const;

  [[nodiscard]] bool empty() const { return events_.empty(); }
  [[nodiscard]] std::size_t dim() const { return dim_; }
  [[nodiscard]] double h() const { return h_; }
  /// The events as added (axes as given: empty still means all).
  [[nodiscard]] const std::vector<DisturbanceEvent>& events() const { return events_; }
  /// The last disturbed step over all events, or nothing when there is no event.
  [[nodiscard]] std::optional<std::int64_t> last_step() const;

 private:
  struct Block {
    std::int64_t first;
    std::int64_t last;
    std::size_t offset;  // of the row of step `first` in values_
  };

  std::size_t dim_;
  double h_;
  std::vector<DisturbanceEvent> events_;
  std::vector<Block> blocks_;   // parallel to events_
  std::vector<double> values_;  // every block's rows, row-major, dim_ values a row
  // Union of the windows, for a one-compare exit on the undisturbed steps; empty (first > last) initially.
  std::int64_t first_ = 0;
  std::int64_t last_ = -1;
};

}  // namespace pma
