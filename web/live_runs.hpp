#pragma once
/// @file
/// The web view's snapshot of the runs a monitor records: the runs table and, per run, a decimated series of
/// (xi_k, xi*_k, ISE so far), the disturbance windows seen in d_k and the steps gains changes apply from. The
/// monitor's threads push into it (a short lock, a few copies per row); the HTTP threads copy out of it and do their
/// JSON work outside the lock. Everything is bounded: runs, points per run, markers per run (docs/web.md).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"

namespace pma::web {

/// What a run's START says, for the view.
struct RunStart {
  std::string id;
  std::string mode;  ///< "lockstep" | "realtime"
  std::string scenario;
  std::size_t dim = 0;
  double h = 0.0;
  std::int64_t steps = 0;  ///< N
  std::vector<double> target;
};

/// What the monitor knows once a run is finished (the plant's summary, or the monitor's account of a lost plant).
struct RunFinish {
  std::string status;  ///< completed | aborted | stopped | ...
  std::int64_t steps = 0;
  double ise = 0.0;
  std::uint64_t faults = 0;  ///< rejected samples, lost peers and controller faults
  std::uint64_t late_commands = 0;
  std::uint64_t missing_commands = 0;
  double period_p50_us = 0.0;
  double period_p99_us = 0.0;
};

/// One line of the runs table.
struct RunRow {
  std::string id;
  std::string mode;
  std::string scenario;
  std::string status;      ///< "recording" while live, then RunFinish::status
  std::int64_t step = -1;  ///< the last row recorded
  std::int64_t steps = 0;
  double ise = 0.0;  ///< over the rows recorded so far (the recorder's metrics, bit for bit)
  std::uint64_t faults = 0;
  std::optional<std::uint64_t> late_commands, missing_commands;  ///< the plant's, once finished
  /// The plant's loop period once finished; while live, the period between rows as the monitor sees them
  /// (period_observed = true).
  std::optional<double> period_p50_us, period_p99_us;
  bool period_observed = false;
  bool live = true;
};

struct SeriesPoint {
  std::int64_t k = 0;
  double t = 0.0;
  std::vector<double> xi, reference;
  double ise = 0.0;  ///< over rows 0..k
};

/// Steps first..last where some d_k was not zero (last grows while the window is open).
struct DisturbanceWindow {
  std::int64_t first = 0, last = 0;
};

/// What a page asks of one run: its row, its points after step `after`, its markers.
struct RunView {
  RunRow row;
  std::size_t dim = 0;
  double h = 0.0;
  std::int64_t stride = 1;  ///< every stride-th step is kept (the decimation so far)
  std::vector<SeriesPoint> points;
  std::vector<DisturbanceWindow> disturbances;
  std::vector<std::int64_t> gains_steps;
};

struct LiveRunsLimits {
  std::size_t runs = 64;         ///< the oldest finished run is dropped beyond this
  std::size_t points = 2000;     ///< per run: the stride doubles when it is reached
  std::size_t markers = 256;     ///< per run and kind
  std::size_t intervals = 1024;  ///< row intervals kept for the observed period
};

/// Thread-safe. Unknown run ids are ignored by every writer (a run the monitor skipped, or one dropped).
class LiveRuns {
 public:
  using Clock = std::chrono::steady_clock;

  explicit LiveRuns(LiveRunsLimits limits = {});

  /// A new run (replaces a run of the same id). Ignored unless dim >= 1 and h > 0.
  void start(const RunStart& start);
  /// Row k of the run, in step order, as the recorder emits it; xi and reference have dim entries, d may be empty.
  void add_row(const std::string& id, std::int64_t k, std::span<const double> xi, std::span<const double> reference,
               std::span<const double> d, Clock::time_point arrival = Clock::now());
  /// A gains change accepted by the controller, applying from `step`.
  void gains_applied(const std::string& id, std::int64_t step);
  /// Faults seen so far while live (rejected samples, lost peers).
  void set_faults(const std::string& id, std::uint64_t faults);
  void finish(const std::string& id, const RunFinish& finish);

  /// The runs, oldest first.
  [[nodiscard]] std::vector<RunRow> table() const;
  /// Run `id` with the points of steps > after; nullopt for an unknown run.
  [[nodiscard]] std::optional<RunView> view(const std::string& id, std::int64_t after) const;
  /// Changes whenever anything does: a stream sends only when it moved.
  [[nodiscard]] std::uint64_t version() const;

 private:
  struct Run {
    RunRow row;
    std::size_t dim = 0;
    double h = 0.0;
    std::optional<MetricsAccumulator> metrics;
    std::int64_t stride = 1;
    std::vector<SeriesPoint> points;
    std::optional<SeriesPoint> last;  // the newest row, when the stride skipped it
    std::vector<DisturbanceWindow> disturbances;
    bool disturbance_open = false;
    std::vector<std::int64_t> gains_steps;
    std::optional<Clock::time_point> last_arrival;
    std::deque<double> intervals_us;
  };

  void trim_locked();
  [[nodiscard]] RunRow row_of_locked(const Run& run) const;

  LiveRunsLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, Run> runs_;
  std::vector<std::string> order_;  // ids, oldest first
  std::uint64_t version_ = 0;
};

}  // namespace pma::web
