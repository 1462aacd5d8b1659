#pragma once
/// @file
/// The plant's side of one run (docs/dds.md, "The run protocol"), without DDS: it steps the plant on the commands it
/// is given and publishes through the calls it is given, against the clock it is given.
///
/// Inputs   on_command   u_k with the law's execution time and its non-finite-hold flag
///          inject       runtime disturbance values for a window of future steps, validated
///          request_stop
///          poll         what is due at the clock's now: a real-time tick, a waiting lockstep command, a timeout
/// Outputs  publish_reference  xi*_k (real time only), before the state of step k
///          publish_state      xi_k with the u_{k-1}, d_{k-1} applied to reach it (none at k = 0)
///          publish_ack        every injection, accepted or refused with the reason
///          publish_summary    once, from poll: metrics, loop statistics, fault counts, status
///          command_rejected   a command of the wrong dimension or not finite, with the reason (the last valid u
///                             is held)
///
/// Lockstep: publish xi_k, wait for u_k (at most command_timeout since the last step), apply d_k, step. The
/// arithmetic is the in-process episode's (DsPlant::step, within_bound, MetricsAccumulator::add, the schedule's
/// d_k), so a lockstep run is bit-identical to run_episode. Unpaced, on_command takes the step itself when the
/// caller allows it; paced, the step waits in poll until t0 + k / pace. Real time: a tick every h * time_scale,
/// the last command zero-order held; a command that arrives later than deadline_fraction of the tick after its
/// state is late, one absent at the tick is missing.
///
/// Not thread-safe: the caller serialises every call (a participant: under the run's lock).

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "disturb/core/disturbance_schedule.hpp"
#include "metrics/loop_statistics.hpp"
#include "metrics/metrics.hpp"
#include "plant/core/ds_plant.hpp"
#include "runtime/run_status.hpp"

namespace pma {

enum class LoopMode { lockstep, realtime };

using runtime::RunStatus;

/// The end of a run as the plant saw it.
struct RunSummary {
  RunStatus status = RunStatus::ok;
  std::string message;     ///< why it ended, when it is not ok
  std::int64_t steps = 0;  ///< the last step whose state was published
  Metrics metrics;         ///< over the published states 0..steps
  SeriesSummary period;    ///< us: one step (lockstep: with the round trip), one tick (real time)
  SeriesSummary jitter;    ///< us: real time, |tick - its schedule|
  SeriesSummary exec;      ///< us: the law's execution time, as the controller reported it
  std::uint64_t late_commands = 0;
  std::uint64_t missing_commands = 0;
  std::uint64_t rejected_samples = 0;
  std::uint64_t rejected_injections = 0;
  std::uint64_t controller_faults = 0;  ///< commands whose non-finite value the controller held
  double wall_time_s = 0.0;             ///< from begin() to the summary

  /// A run that failed before its loop began (its START refused, no controller).
  static RunSummary failure(std::string message);
};

struct PlantLoopConfig {
  std::string run_id;  ///< names the run in the reasons given to injections
  LoopMode mode = LoopMode::lockstep;
  double h = 0.01;                 ///< must be the plant's
  std::int64_t steps = 0;          ///< N >= 1: states 0..N
  double divergence_bound = 1e6;   ///< a state with some |xi_j| above it ends the run diverged (docs/math.md §6)
  double time_scale = 1.0;         ///< real time: a tick every h * time_scale seconds
  double deadline_fraction = 1.0;  ///< real time: a command later than this share of the tick is late
  double pace_steps_per_s = 0.0;   ///< lockstep: at most this many steps a second; 0: as fast as the commands come
  std::chrono::milliseconds command_timeout{5000};  ///< lockstep: the longest wait for one command
};

/// What the plant of one run is made of, built by the caller (from a scenario).
struct PlantLoopParts {
  DsPlant plant;
  Eigen::MatrixXd reference;  ///< d x (N + 1): xi*_0..xi*_N
  std::shared_ptr<const DisturbanceSchedule> disturbances;
  Eigen::VectorXd target;  ///< xi_f, for the final error
};

/// A state as published; the spans are valid during the call only.
struct PlantStateView {
  std::int64_t step;
  double time;  ///< k h
  std::span<const double> xi;
  std::span<const double> u_applied;  ///< u_{k-1}; empty at k = 0
  std::span<const double> d_applied;  ///< d_{k-1}; empty at k = 0
};

struct InjectionAck {
  std::uint32_t injection_id = 0;
  bool accepted = false;
  std::string reason;  ///< why it was refused; empty when accepted
};

/// Where a run publishes. Every call comes from within a call into PlantLoop, on the caller's thread: the state from
/// begin, on_command and poll; the reference from begin and poll; the ack from inject; a rejected command from
/// on_command and poll; the summary from poll only.
class PlantLoopOutput {
 public:
  virtual ~PlantLoopOutput() = default;
  /// False when the state could not be published: the run ends, failed.
  virtual bool publish_state(const PlantStateView& state) = 0;
  virtual void publish_reference(std::int64_t step, std::span<const double> xi_ref) = 0;
  virtual void publish_ack(const InjectionAck& ack) = 0;
  virtual void publish_summary(const RunSummary& summary) = 0;
  virtual void command_rejected(std::int64_t step, const std::string& reason) = 0;
};

/// u_k as received; the span is read during the call only.
struct PlantCommand {
  std::int64_t step = 0;
  std::span<const double> u;
  double exec_time_us = 0.0;
  bool held_non_finite = false;
};

/// Runtime disturbance values d for the steps first_step..last_step, row-major, dim values a step.
struct PlantInjection {
  std::uint32_t injection_id = 0;
  std::int64_t first_step = 0;
  std::int64_t last_step = 0;
  std::size_t dim = 0;
  std::span<const double> values;
};

/// What on_command did with a command.
enum class CommandUse {
  stepped,  ///< u_k of the current step, taken at once (unpaced lockstep)
  queued,   ///< kept for poll
  late,     ///< for a step already passed: counted late, dropped
  ignored,  ///< the run is over or stopping
};

class PlantLoop {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;
  using Now = std::function<TimePoint()>;

  /// Throws std::invalid_argument unless N >= 1, h is the plant's, the reference is d x (N + 1), the schedule and
  /// the target have dimension d, the bound is > 0, the command timeout is > 0, the pace is finite and >= 0, and (real
  /// time) the time scale and deadline fraction are finite and > 0.
  PlantLoop(PlantLoopParts parts, PlantLoopConfig config, PlantLoopOutput& output, Now now);

  /// Publishes xi_0 (and xi*_0 in real time): the run's clock starts. Once.
  void begin();

  /// A command for step c.step, at now(). Unpaced lockstep takes u_k of the current step at once (steps the
  /// plant and publishes xi_{k+1} within this call) when `may_step`; otherwise a command is kept for poll. Before
  /// begin() every command is kept.
  CommandUse on_command(const PlantCommand& c, bool may_step);

  /// Validates an injection (the run not over, the run's dimension, window steps x d values, every value finite, a
  /// window that starts after the last published step), keeps it when valid (its values are added to d_k from the
  /// next step on), counts it when not, and publishes the ack, which it returns.
  InjectionAck inject(const PlantInjection& injection);

  /// The run ends at the next poll (or on its own, if it ends first), with `as`: stopped, or interrupted when its
  /// orchestrator was interrupted; any other status counts as stopped.
  void request_stop(RunStatus as = RunStatus::stopped);

  /// Does what is due at now(): a stop, a real-time tick, a lockstep command whose pace came, the lockstep command
  /// timeout; once the run is over, publishes its summary (once). Nothing before begin().
  void poll();

  /// When poll() must run next (the caller may call it earlier: it then does nothing); TimePoint::min() for at once.
  /// A command given to on_command can only make it earlier.
  [[nodiscard]] TimePoint wake_at() const;

  [[nodiscard]] bool begun() const { return begun_; }
  /// The run's outcome is decided; its summary goes out at the next poll.
  [[nodiscard]] bool over() const { return over_; }
  /// The summary was published: nothing more happens.
  [[nodiscard]] bool finished() const { return finished_; }
  /// The last step whose state was published; -1 before begin().
  [[nodiscard]] std::int64_t step() const { return published_; }
  [[nodiscard]] std::size_t dim() const { return dim_; }
  [[nodiscard]] const PlantLoopConfig& config() const { return config_; }
  /// Complete once finished().
  [[nodiscard]] const RunSummary& summary() const { return summary_; }

 private:
  struct QueuedCommand {
    std::vector<double> u;
    double exec_time_us;
    bool held_non_finite;
    TimePoint arrival;
  };
  struct Injection {
    std::int64_t first;
    std::int64_t last;
    std::vector<double> values;  // (last - first + 1) x dim
  };

  [[nodiscard]] bool lockstep() const { return config_.mode == LoopMode::lockstep; }
  [[nodiscard]] bool paced() const { return lockstep() && config_.pace_steps_per_s > 0.0; }
  [[nodiscard]] TimePoint pace_at(std::int64_t k) const;
  void take_command(std::span<const double> u, double exec_time_us, bool held_non_finite);
  void disturbance();
  bool advance();
  bool publish_step();
  void step_lockstep(std::span<const double> u, double exec_time_us, bool held_non_finite);
  void tick(TimePoint now);
  void end(RunStatus status, std::string message);
  void publish_summary();

  DsPlant plant_;
  Eigen::MatrixXd reference_;
  std::shared_ptr<const DisturbanceSchedule> disturbances_;
  PlantLoopConfig config_;
  PlantLoopOutput& output_;
  Now now_;
  std::size_t dim_;
  MetricsAccumulator metrics_;
  Clock::duration tick_{};      // real time: h * time_scale
  Clock::duration deadline_{};  // real time: deadline_fraction * tick_

  std::int64_t k_ = -1;                        // the plant's state is xi_k
  std::int64_t published_ = -1;                // the last step whose state was published
  std::vector<double> u_, d_;                  // u_k (held), d_k
  std::vector<double> u_applied_, d_applied_;  // what reached xi_k; empty at k = 0
  std::map<std::int64_t, QueuedCommand> commands_;
  std::vector<Injection> injections_;

  bool begun_ = false;
  bool over_ = false;
  bool finished_ = false;
  bool stop_requested_ = false;
  RunStatus stop_as_ = RunStatus::stopped;
  TimePoint t0_{};             // begin(): xi_0 goes out; real-time ticks at t0 + k tick
  TimePoint last_tick_{};      // the previous step (for the period)
  TimePoint published_at_{};   // when xi_k went out (the deadline counts from it)
  TimePoint waiting_since_{};  // lockstep: when the wait for u_k began (the timeout counts from it)

  DurationSeries period_, jitter_, exec_;
  std::uint64_t late_ = 0, missing_ = 0, rejected_samples_ = 0, rejected_injections_ = 0, faults_ = 0;
  RunStatus status_ = RunStatus::ok;
  std::string message_;
  RunSummary summary_;
};

}  // namespace pma
