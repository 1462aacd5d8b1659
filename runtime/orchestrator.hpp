#pragma once
/// @file
/// The run protocol of an orchestrator (docs/dds.md, "The run protocol") as a core: start the participants, wait
/// until each reports ready and the summary writer matched, publish START once, wait for the summary and for the
/// participants that must report `done` (the monitor: its files written), publish STOP. Every wait has a deadline,
/// and a failure says which wait ended, after how long, and which participant it concerns.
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
#include <vector>

#include "runtime/participant_state.hpp"
#include "runtime/run_status.hpp"
#include "runtime/run_summary.hpp"

namespace pma::runtime {

class Orchestrator {
 public:
  using Clock = std::chrono::steady_clock;
  using Duration = Clock::duration;

  /// One participant the orchestrator started; its health is matched by PID.
  struct Participant {
    std::string role;  ///< plant, controller, monitor: names it in a failure
    std::int64_t pid = 0;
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

  /// What the orchestrator does to the outside, called from the thread that calls run() and never under its lock.
  struct Hooks {
    /// Starts the participants and returns them. Called by the first run, and by the next run after one exited or
    /// a bring-up failed (the hook then replaces the participants it started before). May throw.
    std::function<std::vector<Participant>()> start_participants;
    /// Publishes START of the run; false when it could not be sent.
    std::function<bool(const std::string& run_id)> publish_start;
    /// Publishes STOP of the run; called once after every publish_start, whatever became of the run.
    std::function<void(const std::string& run_id)> publish_stop;
  };

  struct Options {
    Duration ready_timeout = std::chrono::seconds(30);  ///< participants ready and summary writer matched
    Duration done_timeout = std::chrono::seconds(60);   ///< each awaited participant `done` after the summary
    /// The role that writes the summary, to name it when its writer does not match.
    std::string summary_writer = "plant";
    /// After on_interrupted, the wait in progress (and every later one) ends at most this much later.
    Duration interrupt_grace{0};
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
    exited,         ///< a participant exited
    start_refused,  ///< START could not be published
    no_summary,     ///< no summary in time
    not_done,       ///< an awaited participant did not report done in time
    interrupted,    ///< on_interrupted, and its grace passed
  };

  struct Result {
    Outcome outcome = Outcome::completed;
    std::string participant;         ///< the role the failure concerns (the first one, when several did not get ready)
    std::string reason;              ///< what failed, naming the wait and its timeout; empty when completed
    bool started = false;            ///< START was published (STOP then followed)
    std::optional<Summary> summary;  ///< the run's summary if it arrived, even when a later wait failed
  };

  /// `waiter` must outlive the orchestrator.
  Orchestrator(Options options, Hooks hooks, Waiter& waiter);
  Orchestrator(const Orchestrator&) = delete;
  Orchestrator& operator=(const Orchestrator&) = delete;

  /// One run: brings the participants up when they are not (first run, or one exited since), publishes START,
  /// waits for the summary and the awaited participants, publishes STOP. Runs one after the other, from one thread.
  /// Throws std::invalid_argument when an awaited role is not a participant; lets what a hook throws through.
  Result run(const Run& run);

  // Events: thread-safe, from any thread. The caller wakes its Waiter after feeding one.

  /// The latest health of the participant with this PID.
  void on_health(std::int64_t pid, ParticipantState state, const std::string& run_id);
  /// Whether the orchestrator's summary reader has matched a summary writer: START waits for this too, so that the
  /// summary is delivered as it is written.
  void on_summary_writer_matched(bool matched);
  /// A summary; kept only when it is the one of the run in progress.
  void on_summary(Summary summary);
  /// A participant exited (by its role).
  void on_exited(const std::string& role);
  /// The orchestrator is asked to stop: waits end after Options::interrupt_grace.
  void on_interrupted();

 private:
  enum class Wait { done, exited, interrupted, timed_out };

  /// Waits until `pred` (called under the lock) holds, a participant exited, the interrupt's grace passed, or
  /// `deadline` passed; the earliest of these wins, `pred` first.
  Wait wait(Clock::time_point deadline, const std::function<bool()>& pred);
  /// Starts the participants when they are not up and waits for them; false (with `result` filled) on a failure.
  bool bring_up(Result& result);
  /// START, the summary, the done reports; STOP is the caller's.
  void await_run(const Run& run, Result& result);

  bool all_in_state_locked(ParticipantState state) const;
  std::vector<std::string> not_in_state_locked(ParticipantState state) const;
  std::int64_t pid_of_locked(const std::string& role) const;  // 0: no participant has this role
  bool is_participant_locked(std::int64_t pid) const;

  Options options_;
  Hooks hooks_;
  Waiter& waiter_;
  bool up_ = false;  // run() thread only: the participants started and all got ready once

  mutable std::mutex mutex_;
  std::vector<Participant> participants_;
  bool starting_ = false;  // health of unknown PIDs is kept only while the participants are being started
  struct Health {
    ParticipantState state = ParticipantState::ready;
    std::string run_id;
  };
  std::map<std::int64_t, Health> health_;
  std::vector<std::string> exited_;
  bool summary_writer_matched_ = false;
  std::string current_run_;
  std::optional<Summary> summary_;
  bool interrupted_ = false;
  std::optional<Clock::time_point> interrupt_deadline_;
};

}  // namespace pma::runtime
