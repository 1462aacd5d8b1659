#pragma once
/// @file
/// The DDS side of the run protocol (runtime/orchestrator.hpp; docs/dds.md, "The run protocol"), shared by `pma run`
/// and the dds backend of `pma worker`: one participant with the readers and the writer the protocol needs, feeding
/// the orchestrator what it reads and publishing what it decides. The caller keeps what is its own: how the
/// participants are started (child processes), the START sample, and what to make of the result.
///
/// Reads   pma/health    ParticipantHealth  latest  the state of the participants: started ones matched by PID,
///                                                  services already running by participant id
///         pma/summary   EpisodeSummary     latest  the run's result; START waits until this reader matched a writer,
///                                                  so that the summary arrives as it is written
/// Writes  pma/episode   EpisodeControl     latest  START (the caller's sample), then STOP of the same run, whose
///                                                  stop_status says how the run ends (stopped, or interrupted)

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idl/pma.h"
#include "runtime/orchestrator.hpp"
#include "transport/transport_options.hpp"

namespace pma::net {

struct RunSessionOptions {
  int domain = 0;
  Transport transport = Transport::shm;
  std::string name = "pma-run";  ///< the DDS participant's name
  std::string partition;         ///< "": the default partition (see DdsNode)
  runtime::Orchestrator::Options protocol;
  /// After STOP, unregister the run's pma/episode instance (Writer::unregister): an orchestrator of many runs keeps
  /// its writer within max_instances this way, and no late joiner replays a finished run.
  bool unregister_finished_runs = false;
};

/// A participant that exited, as the caller saw it.
struct ExitedParticipant {
  /// Only the role (implicit, so that a role converts): the pid is the one started with it, how it ended unknown.
  ExitedParticipant(std::string r) : role(std::move(r)) {}
  ExitedParticipant(std::string r, std::int64_t p, std::string h) : role(std::move(r)), pid(p), how(std::move(h)) {}

  std::string role;
  std::int64_t pid = 0;  ///< 0: the one started with this role
  std::string how;       ///< e.g. "was killed by SIGKILL", "exited with status 3"; "" when not known
};

/// One ParticipantHealth sample as heard, for a caller that looks at who is on the domain.
struct HeardHealth {
  std::string participant;  ///< its health id, "<role>-<random id>-<GUID prefix>"
  std::string role;         ///< plant, controller, monitor
  std::int64_t pid = 0;
  runtime::ParticipantState state = runtime::ParticipantState::ready;
  std::string run_id;
  std::string serves;  ///< ParticipantHealth.serves (serves_run in transport/health.hpp reads it)
};

/// The participants of the runs, as the caller starts them.
struct RunParticipants {
  /// Starts them, replacing those started before (see Orchestrator::Hooks::start_participants). May throw.
  std::function<std::vector<runtime::Orchestrator::Participant>()> start;
  /// One that exited, if any; polled (every 20 ms) while the session waits, and before each run. Reporting each
  /// exit once lets several be seen one after the other.
  std::function<std::optional<ExitedParticipant>()> exited;
  /// Optional: a started run failed or was interrupted (Orchestrator::Hooks::on_failure), called at once.
  std::function<void(const runtime::Orchestrator::Result& failure)> failed;
  /// Optional: every health sample heard, from the reader's thread (the session's own participant joined the domain
  /// before the participants are started, so this sees who else is on it during their bring-up).
  std::function<void(const HeardHealth& health)> heard;
  /// Optional: Orchestrator::Hooks::vet_start, a non-empty text refusing the run before START.
  std::function<std::string(const std::string& run_id)> vet;
};

class RunSession {
 public:
  /// Joins the domain (throws DdsError) and makes its readers and writer.
  RunSession(RunSessionOptions options, RunParticipants participants);
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  /// One run (Orchestrator::run): START is `start`, its run id names the run; STOP is the same sample with command
  /// STOP, no scenario and the status the run ends with. SIGINT/SIGTERM (shutdown_requested) or interrupt()
  /// interrupt it as Options::protocol says. Runs one after the other, from one thread.
  runtime::Orchestrator::Result run(const msg::EpisodeControl& start, runtime::Orchestrator::Duration summary_timeout,
                                    std::vector<std::string> await_done = {});

  /// Interrupts the run in progress and every later one (Orchestrator::on_interrupted), waking its wait at once.
  /// Thread-safe; for a caller that handles signals itself (process/signal_watcher.hpp).
  void interrupt();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::net
