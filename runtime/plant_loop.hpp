#pragma once
/// @file
/// The plant's side of one run (docs/dds.md, "The run protocol"), without DDS: it waits until the run is served,
/// steps the plant on the commands of the one authorised source, keeps it safe when they stop, and publishes
/// through the calls it is given, against the clock it is given.
///
/// Inputs   on_claim     a controller's (or the monitor's) claim of the run, with the source it came from
///          on_source_lost  a participant that wrote to the run is gone (DDS liveliness)
///          on_command   u_k with its source and token, the law's execution time and its non-finite-hold flag
///          inject       runtime disturbance values for a window of future steps, validated
///          count_command_for_unknown_run, count_injection_for_unknown_run, request_stop
///          poll         what is due at the clock's now: step 0 once served, a real-time tick, a waiting lockstep
///                       command, a timeout
/// Outputs  publish_reference  xi*_k (real time only), before the state of step k
///          publish_state      xi_k with the u_{k-1}, d_{k-1} applied to reach it (none at k = 0)
///          publish_ack        every injection, accepted or refused with the reason
///          publish_claim_ack  every controller claim: taken (with the step it answers from), refused, or revoked
///                             by a take-over
///          publish_summary    once, from poll: metrics, loop statistics, safety and fault counts, status
///          note               what the run's record says: a claim, the first rejected command of each kind, the
///                             safe command engaged, commands resumed, a handover
///
/// Served: step 0 waits for the claim of a controller (and of a monitor when the run requires one); none within
/// claim_timeout fails the run before any command is due. Authorised: a command counts only when it comes from the
/// source whose claim was taken, with that claim's token, for the current step, once; anything else is rejected
/// with its reason and counted by kind (RejectedCommands), and never replaces the authorised command. A command
/// beyond u_max is clipped (counted) or rejected, as the safety rules say.
///
/// Lockstep: publish xi_k, wait for u_k (at most command_timeout since the last step; then the run ends aborted),
/// apply d_k, step. The arithmetic is the in-process episode's (DsPlant::step, within_bound,
/// MetricsAccumulator::add, the schedule's d_k), so a lockstep run is bit-identical to run_episode. Unpaced,
/// on_command takes the step itself when the caller allows it; paced, the step waits in poll until t0 + k / pace.
/// Real time: a tick every h * time_scale, due at the absolute time t0 + k tick (a late tick does not shift the
/// next one). A command that arrives later than deadline_fraction of the tick after its state is late, but still
/// applied at the tick; one absent at the tick is missing, and its step is covered by policy: the last command held
/// until command_timeout_periods missing ticks in a row (each at least half a tick after its state: the plant's own
/// catching up after a stall does not count), then the safe command from that tick on: the run ends aborted there
/// (abort), or goes on under it until a command returns (degrade). Before the controller's first command the safe
/// command holds. The summary counts the steps of each policy (commanded, held, safe). A take-over claim switches
/// the authorised source at the next tick. A metric that stops being finite ends the run diverged. A tick in a run
/// that goes as planned (its commands on time, late or missing, no policy switched) neither allocates, locks nor
/// notes: the series have their room from construction (tested with counting allocation and lock functions).
///
/// Not thread-safe: the caller serialises every call (a participant: under the run's lock).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "disturb/core/disturbance_schedule.hpp"
#include "metrics/loop_statistics.hpp"
#include "metrics/metrics.hpp"
#include "plant/core/ds_plant.hpp"
#include "runtime/plant_safety.hpp"
#include "runtime/run_status.hpp"
#include "runtime/run_summary.hpp"
#include "runtime/source_id.hpp"

namespace pma {

enum class LoopMode { lockstep, realtime };

using runtime::RejectedCommands;
using runtime::RunStatus;
using runtime::RunSummary;

struct PlantLoopConfig {
  std::string run_id;  ///< names the run in the reasons given to injections and claims
  LoopMode mode = LoopMode::lockstep;
  double h = 0.01;                 ///< must be the plant's
  std::int64_t steps = 0;          ///< N >= 1: states 0..N
  double divergence_bound = 1e6;   ///< a state with some |xi_j| above it ends the run diverged (docs/math.md §6)
  double time_scale = 1.0;         ///< real time: a tick every h * time_scale seconds
  double deadline_fraction = 1.0;  ///< real time: a command later than this share of the tick is late
  double pace_steps_per_s = 0.0;   ///< lockstep: at most this many steps a second; 0: as fast as the commands come
  std::chrono::milliseconds command_timeout{5000};  ///< lockstep: the longest wait for one command
  /// The liveliness lease of the participants' writers: a participant heard from within half of it is not taken for
  /// gone (on_source_lost).
  std::chrono::milliseconds peer_lease{2000};
  std::chrono::milliseconds claim_timeout{15000};  ///< from construction: the longest wait to be served
  bool require_monitor = false;                    ///< step 0 also waits for a monitor's claim
  runtime::PlantSafety safety;
  std::string scheduling;  ///< what the caller's loop threads run under, for the summary ("normal", "SCHED_FIFO 80")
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

enum class ClaimRole { controller, monitor };

/// A claim of the run: a controller that built the run's law (token: carried in each of its commands), or a monitor
/// that records it. take_over: a controller that asks to replace the one serving a live real-time run.
struct PlantClaim {
  ClaimRole role = ClaimRole::controller;
  SourceId source;
  std::string participant;  ///< names the source in the record
  std::uint64_t token = 0;
  bool take_over = false;
  std::string scheduling{};  ///< a controller: what its loop threads run under, for the summary; empty: not said
};

/// The answer to a controller's claim: taken (its commands count from from_step), refused, or revoked when a
/// take-over replaced it (accepted false, from_step the handover step).
struct ClaimAck {
  std::string participant;
  std::uint64_t token = 0;
  bool accepted = false;
  std::int64_t from_step = -1;
  std::string reason;  ///< refused or revoked: why
};

/// A line of the run's record (the participant logs it); warning for what went wrong.
struct LoopNote {
  std::int64_t step = -1;  ///< the step it concerns; -1 before step 0
  bool warning = false;
  std::string text;
};

/// Where a run publishes. Every call comes from within a call into PlantLoop, on the caller's thread: the state from
/// on_command and poll; the reference from poll; the ack from inject; the claim ack from on_claim and poll (a
/// handover); a note from any of them; the summary from poll only.
class PlantLoopOutput {
 public:
  virtual ~PlantLoopOutput() = default;
  /// False when the state could not be published: the run ends, failed.
  virtual bool publish_state(const PlantStateView& state) = 0;
  virtual void publish_reference(std::int64_t step, std::span<const double> xi_ref) = 0;
  virtual void publish_ack(const InjectionAck& ack) = 0;
  virtual void publish_claim_ack(const ClaimAck& ack) = 0;
  virtual void publish_summary(const RunSummary& summary) = 0;
  virtual void note(const LoopNote& note) = 0;
};

/// u_k as received; the span is read during the call only.
struct PlantCommand {
  std::int64_t step = 0;
  std::span<const double> u;
  double exec_time_us = 0.0;
  bool held_non_finite = false;
  SourceId source;
  std::uint64_t token = 0;
};

/// Runtime disturbance values d for the steps first_step..last_step, row-major, dim values a step.
struct PlantInjection {
  std::uint32_t injection_id = 0;
  std::int64_t first_step = 0;
  std::int64_t last_step = 0;
  std::size_t dim = 0;
  std::span<const double> values;
};

/// What on_claim did with a claim.
enum class ClaimUse {
  taken,     ///< the run's controller from now on (or the monitor's claim counted)
  pending,   ///< a take-over: the source switches at the next tick
  repeated,  ///< the same claim again: nothing changes
  refused,   ///< with the reason in the ack
};

/// What on_command did with a command.
enum class CommandUse {
  stepped,   ///< u_k of the current step, taken at once (unpaced lockstep)
  queued,    ///< kept for poll
  late,      ///< real time, from the authorised source, for a step already passed: counted late, dropped
  rejected,  ///< counted by kind (RejectedCommands); the authorised command stays
  ignored,   ///< the run is over or stopping
};

class PlantLoop {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;
  using Now = std::function<TimePoint()>;

  /// The longest a run may last (N / pace paced, N h time_scale in real time), and a command's deadline: a START's
  /// timing beyond it is refused, so that no instant of the run leaves the clock's range.
  static constexpr double kMaxRunSeconds = 1e6;

  /// Throws std::invalid_argument unless N >= 1, h is the plant's, the reference is d x (N + 1), the schedule and
  /// the target have dimension d, the bound is > 0, the command and claim timeouts are > 0, the pace is finite and
  /// >= 0, (real time) the time scale and deadline fraction are finite and > 0, the run lasts at most
  /// kMaxRunSeconds, and the safety rules hold
  /// (command_timeout_periods >= 1, u_max of 1 or d entries > 0, a safe value of d finite entries within u_max).
  /// The wait to be served starts now.
  PlantLoop(PlantLoopParts parts, PlantLoopConfig config, PlantLoopOutput& output, Now now);

  /// A claim of the run. A controller's first claim is taken (acked with from_step 0); another controller's is
  /// refused, unless it asks to take over a real-time run that has begun and is not over, which switches the
  /// authorised source at the next tick (both controllers are acked then). A monitor's claim counts towards being
  /// served. Claims of a run that is over are refused.
  ClaimUse on_claim(const PlantClaim& claim);

  /// A command for step c.step, at now(). From the authorised source with its token, for the current step, once,
  /// d finite entries (within u_max, or clipped to it): unpaced lockstep takes the step at once (publishes
  /// xi_{k+1} within this call) when `may_step`; otherwise it is kept for poll. Anything else is rejected and
  /// counted by kind (the first of each kind noted), except a real-time command of the authorised source for a step
  /// already passed, which is counted late.
  CommandUse on_command(const PlantCommand& c, bool may_step);

  /// A participant that wrote to this run is gone: DDS liveliness says that its writers are no longer alive (it
  /// left, or no sign of its life came within the lease; docs/dds.md, "Lost peers"). Its controller: a lockstep run
  /// ends aborted at once (it would only wait for the command timeout), a real-time run is left to the watchdog, which
  /// is faster and applies the safe command; a pending take-over by it is dropped; the monitor: noted, the run goes on
  /// without its record. Anyone else: nothing. Noted in every case that concerns the run.
  void on_source_lost(const SourceId& source);

  /// A command arrived for a run that the caller serves but does not know: counted in this run's summary, as a sign
  /// of a stray writer on the domain while it ran.
  void count_command_for_unknown_run();
  /// The same for an injection (refused by the caller, which knows no such run): counted in rejected_injections.
  void count_injection_for_unknown_run();

  /// Validates an injection (the run not over, the run's dimension, window steps x d values, a window that starts
  /// after the last published step and at most at step N, every value finite and within divergence_bound / h in
  /// magnitude), keeps it when valid (its values are added to d_k from the
  /// next step on), counts it when not, and publishes the ack, which it returns.
  InjectionAck inject(const PlantInjection& injection);

  /// The run ends at the next poll (or on its own, if it ends first), with `as`: stopped, interrupted when its
  /// orchestrator was interrupted, aborted when its orchestrator lost a participant of the run; any other status
  /// counts as stopped.
  void request_stop(RunStatus as = RunStatus::stopped);

  /// Does what is due at now(): step 0 once served (the run's clock starts), the claim timeout, a stop, a real-time
  /// tick, a lockstep command whose pace came, the lockstep command timeout; once the run is over, publishes its
  /// summary (once).
  void poll();

  /// When poll() must run next (the caller may call it earlier: it then does nothing); TimePoint::min() for at once.
  /// A claim or a command given to the loop can only make it earlier.
  [[nodiscard]] TimePoint wake_at() const;

  [[nodiscard]] bool begun() const { return begun_; }
  /// Step 0 may begin: a controller's claim was taken, and a monitor's when the run requires one.
  [[nodiscard]] bool served() const;
  /// The run's outcome is decided; its summary goes out at the next poll.
  [[nodiscard]] bool over() const { return over_; }
  /// The summary was published: nothing more happens.
  [[nodiscard]] bool finished() const { return finished_; }
  /// The last step whose state was published; -1 before step 0.
  [[nodiscard]] std::int64_t step() const { return published_; }
  [[nodiscard]] std::size_t dim() const { return dim_; }
  [[nodiscard]] const PlantLoopConfig& config() const { return config_; }
  /// Complete once finished().
  [[nodiscard]] const RunSummary& summary() const { return summary_; }
  /// Real time: |tick k - its schedule| in us for every tick so far, k = 1, 2, ... (the summary's jitter).
  [[nodiscard]] const std::vector<double>& jitter_samples() const { return jitter_.samples(); }

 private:
  struct Claimant {
    SourceId source;
    std::string participant;
    std::uint64_t token = 0;
    TimePoint heard{};  // its last claim or command (with its source and token)
    std::string scheduling;
  };
  struct QueuedCommand {
    std::vector<double> u;
    double exec_time_us = 0.0;
    bool held_non_finite = false;
    TimePoint arrival{};
  };
  struct Injection {
    std::int64_t first;
    std::int64_t last;
    std::vector<double> values;  // (last - first + 1) x dim
  };
  enum class Rejection { unauthorised, not_finite, wrong_dimension, beyond_u_max, duplicate, old_step, future_step };

  [[nodiscard]] bool lockstep() const { return config_.mode == LoopMode::lockstep; }
  [[nodiscard]] bool paced() const { return lockstep() && config_.pace_steps_per_s > 0.0; }
  [[nodiscard]] TimePoint pace_at(std::int64_t k) const;
  [[nodiscard]] double time_of(std::int64_t k) const { return static_cast<double>(k) * config_.h; }
  ClaimUse refuse(const PlantClaim& claim, std::string reason);
  CommandUse reject(Rejection why, const PlantCommand& c, const std::string& detail);
  /// u of a command that passed every check: itself, or clipped to u_max (written to `into`).
  [[nodiscard]] std::span<const double> bounded(std::span<const double> u, std::vector<double>& into, bool& beyond);
  void begin();
  void take_command(std::span<const double> u, double exec_time_us, bool held_non_finite);
  void disturbance();
  bool advance();
  bool publish_step();
  void step_lockstep(std::span<const double> u, double exec_time_us, bool held_non_finite);
  void tick(TimePoint now);
  void hand_over();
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
  std::vector<double> u_max_;   // d entries, or empty: no bound
  std::vector<double> safe_;    // safe_command value: d entries

  std::int64_t k_ = -1;                        // the plant's state is xi_k
  std::int64_t published_ = -1;                // the last step whose state was published
  std::vector<double> u_, d_;                  // u_k (held), d_k
  std::vector<double> u_applied_, d_applied_;  // what reached xi_k; empty at k = 0
  std::vector<double> clipped_;                // a command clipped to u_max
  QueuedCommand queued_;                       // the accepted command of step k_, when has_queued_
  bool has_queued_ = false;
  std::vector<Injection> injections_;

  std::optional<Claimant> controller_;   // the authorised source
  std::optional<Claimant> taking_over_;  // switches in at the next tick
  std::optional<SourceId> monitor_;      // the monitor whose claim counted

  bool begun_ = false;
  bool over_ = false;
  bool finished_ = false;
  bool stop_requested_ = false;
  RunStatus stop_as_ = RunStatus::stopped;
  TimePoint created_{};        // the wait to be served counts from it
  TimePoint t0_{};             // step 0: xi_0 goes out; real-time ticks at t0 + k tick
  TimePoint last_tick_{};      // the previous step (for the period)
  TimePoint published_at_{};   // when xi_k went out (the deadline counts from it)
  TimePoint waiting_since_{};  // lockstep: when the wait for u_k began (the timeout counts from it)

  std::int64_t missing_in_row_ = 0;  // real time: ticks in a row without a command
  bool safe_engaged_ = false;        // degrade: the safe command is applied until a command returns
  bool commanded_ = false;           // real time: the run's controller sent its first command
  std::int64_t safe_since_ = -1;     // the step it was engaged at

  DurationSeries period_, jitter_, exec_;
  std::uint64_t late_ = 0, missing_ = 0, rejected_injections_ = 0, faults_ = 0;
  std::uint64_t degraded_ = 0, clipped_count_ = 0, handovers_ = 0;
  std::uint64_t commanded_steps_ = 0, held_steps_ = 0, safe_steps_ = 0;
  RejectedCommands rejected_;
  std::uint8_t noted_kinds_ = 0;  // one bit per Rejection already noted
  RunStatus status_ = RunStatus::ok;
  std::string message_;
  std::int64_t abort_step_ = -1;
  RunSummary summary_;
};

}  // namespace pma
