#pragma once
/// @file
/// The monitor's record of one run, rebuilt from what it observes: plain samples in, complete trajectory rows (in
/// step order), rejections and the run's end out, through injected callbacks; the summary grace is measured on an
/// injected clock. No DDS, no files, no logging: monitor/node/ wires it to the topics and to the run's files.
///
/// Row k is (k, t_k = k h, xi_k, xi*_k, u_k, d_k). The state sample of step k+1 carries the u_k, d_k applied to
/// reach it, so row k is complete once state k, state k+1 and reference k are there; the last row has u = d = 0,
/// as in `pma simulate`, since u_N and d_N are never applied. Samples arrive in any order (the topics are not
/// ordered with respect to each other, and the summary may overtake the last state): they are buffered by step and
/// rows are emitted strictly in step order, each once. The metrics are accumulated row by row with the plant's own
/// MetricsAccumulator, so when nothing was lost they equal the plant's bit for bit.

#include <Eigen/Core>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "metrics/metrics.hpp"

namespace pma {

/// What a run's START says about its trajectory.
struct RunRecorderSetup {
  std::size_t dim = 0;     ///< d
  double h = 0.0;          ///< time step, t_k = k h
  std::int64_t steps = 0;  ///< N: rows 0..N
  Eigen::VectorXd target;  ///< xi_f (d entries), for the final error
  /// xi*_0..xi*_N, the columns of a d x (N + 1) matrix, when the reference comes from the resolved scenario
  /// (lockstep: the plant publishes none; docs/dds.md); empty when it arrives as reference samples.
  Eigen::MatrixXd reference;
  /// How long after the summary the missing samples are waited for before the run is closed without them.
  std::chrono::steady_clock::duration summary_grace = std::chrono::seconds(2);
};

/// A plant state sample of step k: xi_k, and the u_{k-1}, d_{k-1} applied over [t_{k-1}, t_k) to reach it (not
/// looked at for k = 0).
struct ObservedState {
  std::int64_t k = 0;
  std::vector<double> xi, u, d;
};

/// A reference sample: xi*_k.
struct ObservedReference {
  std::int64_t k = 0;
  std::vector<double> xi_ref;
};

/// One complete row; the spans are valid during the callback only.
struct RecordedRow {
  std::int64_t k = 0;
  double t = 0.0;  ///< k h, computed as write_trajectory_row and the in-process episode do
  std::span<const double> xi, reference, u, d;
};

enum class SampleKind { state, reference };
[[nodiscard]] const char* to_string(SampleKind kind);

/// A sample that failed validation: never stored, never emitted.
struct RejectedSample {
  SampleKind kind = SampleKind::state;
  std::int64_t k = 0;
  std::string reason;  ///< e.g. "state xi has dimension 3, expected 2"
};

enum class RunEnd {
  complete,       ///< the summary arrived and so did every sample up to its last step
  grace_expired,  ///< summary_grace passed after the summary with samples still missing
  closed_early,   ///< close_now() (shutdown) before either
  plant_lost,     ///< close_plant_lost(): the plant died before its summary
};
[[nodiscard]] const char* to_string(RunEnd end);

/// How a run ended and what it recorded.
struct RunClosed {
  RunEnd end = RunEnd::complete;
  std::int64_t rows = 0;                       ///< how many rows were emitted (all of 0..last_step when complete)
  std::int64_t last_row = -1;                  ///< the step of the last row emitted; -1 when none was
  std::optional<std::int64_t> reported_steps;  ///< the summary's step count, if a summary arrived
  std::int64_t last_step = 0;                  ///< the row the run should end with: min(reported_steps, N), else N
  /// Steps 0..last_step without a row, ascending: the record has gaps there (rows after a gap are kept).
  std::vector<std::int64_t> missing_rows;
  /// Steps 0..last_step whose state (resp. reference) never arrived, ascending: why those rows are missing.
  std::vector<std::int64_t> missing_states, missing_references;
  Metrics metrics;  ///< over the emitted rows
  std::uint64_t rejected_samples = 0;

  /// Every row 0..last_step was emitted.
  [[nodiscard]] bool complete() const { return missing_rows.empty(); }
};

/// Callbacks of a recorder, called synchronously from its methods; they must not call back into the recorder.
struct RunRecorderEvents {
  std::function<void(const RecordedRow&)> on_row;
  std::function<void(const RejectedSample&)> on_rejected;  ///< may be empty
  std::function<void(const RunClosed&)> on_closed;         ///< called once
};

/// What a recorder did with a sample.
enum class SampleOutcome {
  accepted,   ///< stored (and its row emitted if now complete)
  duplicate,  ///< a sample of that step was already received, or its row already emitted: the first one counts
  rejected,   ///< wrong dimension, non-finite value, or a step outside 0..N: counted and reported
  ignored,    ///< the run is closed, or (for a reference) the reference comes from the setup
};

/// The record of one run, from its START on. Not thread-safe: the caller serializes every call.
class RunRecorder {
 public:
  using Clock = std::chrono::steady_clock;

  /// Throws std::invalid_argument unless dim >= 1, h > 0 and finite, steps >= 0, target has dim finite entries,
  /// reference is empty or dim x (steps + 1) and finite, summary_grace >= 0, and on_row and on_closed are set.
  RunRecorder(RunRecorderSetup setup, RunRecorderEvents events, std::function<Clock::time_point()> clock = Clock::now);

  /// Validates (dimension d, finite, 0 <= k <= N; u and d only for k > 0) and buffers xi_k, emitting what became
  /// complete; may close the run.
  SampleOutcome add_state(ObservedState state);
  /// The same for xi*_k; ignored when the setup holds the reference.
  SampleOutcome add_reference(ObservedReference reference);
  /// The plant's summary: its run ended after `reported_steps` steps. The run closes as soon as every sample up to
  /// min(reported_steps, N) arrived, or at the first check_grace() summary_grace after now. Only the first counts.
  void add_summary(std::int64_t reported_steps);
  /// Closes the run if its summary arrived at least summary_grace ago: every row still complete after the first
  /// gap, in step order (a row k < last_step needs state k, state k+1 and reference k; the last row, state and
  /// reference, with u = d = 0), then on_closed with what is missing. A row whose u_k never arrived is left out,
  /// never filled in.
  void check_grace();
  /// Closes the run now: as check_grace() once the grace expired when a summary arrived, else with the rows
  /// emitted so far.
  void close_now();
  /// Closes the run of a plant that is gone without its summary (docs/dds.md, "Lost peers"): the plant stays at
  /// its last published state, so the latest state received ends the record as a last row (u = d = 0). Does
  /// nothing once the summary arrived (the plant said how the run ended) or the run is closed.
  void close_plant_lost();

  [[nodiscard]] bool closed() const { return closed_; }
  /// The step of the last row emitted so far (-1: none); the rows are in step order, with gaps only once closed.
  [[nodiscard]] bool summary_arrived() const { return reported_steps_.has_value(); }
  [[nodiscard]] std::size_t dim() const { return dim_; }
  [[nodiscard]] std::int64_t steps() const { return steps_; }
  [[nodiscard]] std::int64_t last_row() const { return last_row_; }
  /// How many rows were emitted so far: rows 0..rows()-1 while the run is open.
  [[nodiscard]] std::int64_t rows() const { return rows_; }
  /// The metrics of the rows emitted so far.
  [[nodiscard]] Metrics metrics() const { return metrics_.result(); }
  [[nodiscard]] std::uint64_t rejected_samples() const { return rejected_; }

 private:
  struct StateValues {
    std::vector<double> xi, u, d;
  };

  void reject(SampleKind kind, std::int64_t k, std::string reason);
  [[nodiscard]] std::optional<std::span<const double>> reference_at(std::int64_t k) const;
  [[nodiscard]] std::int64_t last_step() const;
  void emit(std::int64_t k, std::span<const double> xi, std::span<const double> reference, std::span<const double> u,
            std::span<const double> d);
  void advance();
  void finish(RunEnd end);

  std::size_t dim_;
  double h_;
  std::int64_t steps_;
  Eigen::MatrixXd setup_reference_;
  Clock::duration grace_;
  RunRecorderEvents events_;
  std::function<Clock::time_point()> clock_;

  MetricsAccumulator metrics_;
  std::map<std::int64_t, StateValues> states_;              // by step, until their row is emitted
  std::map<std::int64_t, std::vector<double>> references_;  // the same, when not from the setup
  std::int64_t next_row_ = 0;                               // the first row not emitted in order
  std::int64_t rows_ = 0;                                   // rows emitted, in order and (at the close) after gaps
  std::int64_t last_row_ = -1;                              // the step of the last one
  std::optional<std::int64_t> reported_steps_;
  Clock::time_point summary_arrival_{};
  std::uint64_t rejected_ = 0;
  bool closed_ = false;
  std::vector<double> zeros_;  // u_N = d_N = 0
};

/// The monitor's samples of a run that arrived before its START (a state may overtake it): kept unvalidated, since
/// the dimension and N come with START, the first one of each step, at most kMaxPerTopic per topic. To be replayed
/// into the run's recorder once START arrived.
class EarlySamples {
 public:
  /// A stream's history depth is 4096; this bounds what a START that never comes can hold.
  static constexpr std::size_t kMaxPerTopic = 16384;

  /// False when that topic's buffer is full and the sample was dropped.
  bool add_state(ObservedState state);
  bool add_reference(ObservedReference reference);
  /// Hands every sample to the recorder, states then references, each in step order, and empties the buffer. The
  /// recorder validates them as if they had just arrived.
  void replay_into(RunRecorder& recorder);
  [[nodiscard]] std::size_t size() const { return states_.size() + references_.size(); }

 private:
  std::map<std::int64_t, ObservedState> states_;
  std::map<std::int64_t, ObservedReference> references_;
};

}  // namespace pma
