#pragma once
/// @file
/// The run protocol of an orchestrator (docs/dds.md, "The run protocol") as a core: start the participants, wait
/// until each reports ready and the summary writer matched, publish START once, wait for the summary and for the
/// participants that must report `done` (the monitor: its files written), publish STOP. Every wait has a deadline,
/// and a failure says which wait ended, after how long, and which participant it concerns (a participant that
/// exited: its role, pid and how it ended).
///
/// A started run that fails or is interrupted gets STOP at once, then a bounded wind-down: the summary, unless its
/// writer is gone, and the done reports of the awaited participants still running (also when the summary's writer
/// is gone: a monitor records the run of a plant it saw go), so that even a failed run leaves a complete record.
///
/// Everything outside is injected: the clock and the waiting (Waiter), starting the participants and publishing
/// START and STOP (Hooks), and what the domain reports (the on_* events, fed from any thread). `pma run` and the dds
/// backend of `pma worker` drive it through transport/run_session.hpp; the tests drive it with a fake clock.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/participant_state.hpp"
#include "runtime/run_status.hpp"
#include "runtime/run_summary.hpp"

namespace pma::runtime {

class Orchestrator {
 public:
  using Clock = std::chrono::steady_clock;
  using Duration = Clock::duration;

  /// One participant of the runs. One this process started is matched by PID; a service already on the domain
  /// (`pma start`) by its participant id, as services on other machines or in containers may share a PID (PID 1).
  struct Participant {
    Participant() = default;
    Participant(std::string r, std::int64_t p, std::string id = "")
        : role(std::move(r)), pid(p), participant(std::move(id)) {}

    std::string role;  ///< plant, controller, monitor: names it in a failure
    std::int64_t pid = 0;
    /// Its health's participant id when it was not started by this process, "" when it was. Such a service is
    /// ready for a run when it is idle (ready, done, failed or degraded: it may have served runs before).
    std::string participant;
  };

  /// The plant's summary of a run (pma/summary's EpisodeSummary), as received.
  using Summary = RunSummary;

  /// The time, and a way to wait for it.
  class Waiter {
   public:
    virtual ~Waiter() = default;
    virtual Clock::time_point now() = 0;
    /// Returns at `deadline` at the latest; earlier when an event may have been fed, or for no reason at all: the
    /// orchestrator checks its state again after every return.
    virtual void wait_until(Clock::time_point deadline) = 0;
  };

  struct Result;

  /// What the orchestrator does to the outside, called from the thread that calls run() and never under its lock.
  struct Hooks {
    /// Starts the participants and returns them. Called by the first run, and by the next run after one exited or
    /// a bring-up failed (the hook then replaces the participants it started before). May throw.
    std::function<std::vector<Participant>()> start_participants;
    /// Publishes START of the run; false when it could not be sent.
    std::function<bool(const std::string& run_id)> publish_start;
    /// Publishes STOP of the run with the status it ends with: interrupted when the orchestrator was interrupted,
    /// stopped otherwise. Called once after every publish_start, whatever became of the run.
    std::function<void(const std::string& run_id, RunStatus stop_status)> publish_stop;
    /// Optional: a started run failed or was interrupted (the result so far: outcome, participant, reason). Called
    /// once, before STOP and the wind-down, so that the caller can report it at once.
    std::function<void(const Result& failure)> on_failure;
    /// Optional: called once the participants are ready, before START; a non-empty text refuses the run
    /// (Outcome::start_refused, nothing published, Result::reason is the text), e.g. another plant serves it too.
    std::function<std::string(const std::string& run_id)> vet_start;
  };

  struct Options {
    Duration ready_timeout = std::chrono::seconds(30);  ///< participants ready and summary writer matched
    Duration done_timeout = std::chrono::seconds(60);   ///< each awaited participant `done` after the summary
    /// The role that writes the summary, to name it when its writer does not match.
    std::string summary_writer = "plant";
    /// After on_interrupted, the wait in progress (and every later one) ends at most this much later.
    Duration interrupt_grace{0};
    /// On on_interrupted, STOP (interrupted) at once, and the grace spent on the wind-down, so that the interrupted
    /// run ends recorded; otherwise the run goes on during the grace, and STOP follows it.
    bool stop_on_interrupt = false;
    /// How long the wind-down after a failure lasts at most (an interrupted run's lasts until the grace's end).
    Duration wind_down{0};
  };

  /// One run.
  struct Run {
    std::string id;
    Duration summary_timeout{};  ///< from START to the summary
    /// Roles that must report `done` for this run once the summary arrived (each within Options::done_timeout).
    std::vector<std::string> await_done;
  };

  enum class Outcome {
    completed,      ///< the summary arrived and every awaited participant reported done
    not_ready,      ///< a participant did not report ready, or the summary writer did not match, in time
    exited,         ///< a participant exited (Result::reason says how, e.g. "was killed by SIGKILL")
    start_refused,  ///< START could not be published, or Hooks::vet_start refused it
    no_summary,     ///< no summary in time
    not_done,       ///< an awaited participant did not report done in time
    interrupted,    ///< on_interrupted (and, without Options::stop_on_interrupt, its grace passed)
  };

  struct Result {
    Outcome outcome = Outcome::completed;
    std::string participant;         ///< the role the failure concerns (the first one, when several did not get ready)
    std::int64_t pid = 0;            ///< its pid, when the failure concerns one participant
    std::string reason;              ///< what failed, naming the wait and its timeout; empty when completed
    bool started = false;            ///< START was published (STOP then followed)
    std::optional<Summary> summary;  ///< the run's summary if it arrived, even when a later wait failed
  };

  /// `waiter` must outlive the orchestrator.
  Orchestrator(Options options, Hooks hooks, Waiter& waiter);
  Orchestrator(const Orchestrator&) = delete;
  Orchestrator& operator=(const Orchestrator&) = delete;

  /// One run: brings the participants up when they are not (first run, or one exited since), publishes START,
  /// waits for the summary and the awaited participants, publishes STOP (after a failure: STOP, then the
  /// wind-down). Runs one after the other, from one thread.
  /// Throws std::invalid_argument when an awaited role is not a participant; lets what a hook throws through.
  Result run(const Run& run);

  // Events: thread-safe, from any thread. The caller wakes its Waiter after feeding one.

  /// The latest health of the participant with this PID and this participant id ("": none given, it is keyed by
  /// PID alone).
  void on_health(std::int64_t pid, ParticipantState state, const std::string& run_id,
                 const std::string& participant = "");
  /// Whether the orchestrator's summary reader has matched a summary writer: START waits for this too, so that the
  /// summary is delivered as it is written.
  void on_summary_writer_matched(bool matched);
  /// A summary; kept only when it is the one of the run in progress.
  void on_summary(Summary summary);
  /// A participant exited: its role, its pid (0: the one with this role) and how, e.g. "was killed by SIGKILL" or
  /// "exited with status 3". Ignored unless it is one of the participants started (a replaced one is not).
  void on_participant_exited(const std::string& role, std::int64_t pid, const std::string& how);
  /// The orchestrator is asked to stop: see Options::interrupt_grace and Options::stop_on_interrupt.
  void on_interrupted();

 private:
  enum class Wait { done, exited, interrupted, timed_out };
  /// In the run proper any exit and the interrupt end a wait; winding down, only the exit of the participant waited
  /// for does, and the interrupt brings the deadline forward to the grace's end.
  enum class Phase { run, wind_down };

  /// Waits until `pred` (called under the lock) holds, a participant exited, the interrupt ends the wait, or
  /// `deadline` passed; the earliest of these wins, `pred` first. Winding down, only the exit of `role` counts.
  Wait wait(Clock::time_point deadline, const std::function<bool()>& pred, Phase phase = Phase::run,
            const std::string& role = "");
  /// Starts the participants when they are not up and waits for them; false (with `result` filled) on a failure.
  bool bring_up(Result& result);
  /// START, the summary, the done reports; STOP is the caller's.
  void await_run(const Run& run, Result& result);
  /// Fills `result` for a wait that ended otherwise than done or timed out.
  void fail_by(Wait why, Result& result);
  /// After a failure and its STOP: the summary and the awaited done reports, until the wind-down's deadline.
  void wind_down(const Run& run, Result& result);
  void send_stop(const std::string& run_id, RunStatus status);

  struct Health {
    std::int64_t pid = 0;
    ParticipantState state = ParticipantState::ready;
    std::string run_id;
    std::uint64_t sequence = 0;  // of its last update: among health of one PID, the latest wins
  };

  /// Every participant ready (for services: idle); otherwise the roles that are not.
  std::vector<std::string> not_ready_locked() const;
  /// The latest health heard of `p` (by participant id, else by PID); null when none.
  const Health* health_of_locked(const Participant& p) const;
  const Participant* participant_of_locked(const std::string& role) const;  // null: no participant has this role
  std::int64_t pid_of_locked(const std::string& role) const;                // 0: no participant has this role
  bool is_participant_locked(std::int64_t pid, const std::string& participant) const;
  bool exited_locked(const std::string& role) const;
  bool done_locked(const std::string& role, const std::string& run_id) const;

  Options options_;
  Hooks hooks_;
  Waiter& waiter_;
  bool up_ = false;         // run() thread only: the participants started and all got ready once
  bool stop_sent_ = false;  // run() thread only: STOP of the run in progress was published

  mutable std::mutex mutex_;
  std::vector<Participant> participants_;
  bool starting_ = false;  // health of unknown participants is kept only while the participants are being started
  std::map<std::string, Health> health_;  // by participant id ("pid:<pid>" when none was given)
  std::uint64_t health_sequence_ = 0;
  struct Exit {
    std::string role;
    std::int64_t pid = 0;
    std::string how;
  };
  std::vector<Exit> exits_;  // in the order they were reported, one per role
  bool summary_writer_matched_ = false;
  std::string current_run_;
  std::optional<Summary> summary_;
  bool interrupted_ = false;
  std::optional<Clock::time_point> interrupt_deadline_;
};

}  // namespace pma::runtime
