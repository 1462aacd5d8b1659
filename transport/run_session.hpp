#pragma once
/// @file
/// The DDS side of the run protocol (runtime/orchestrator.hpp; docs/dds.md, "The run protocol"), shared by `pma run`
/// and the dds backend of `pma worker`: one participant with the readers and the writer the protocol needs, feeding
/// the orchestrator what it reads and publishing what it decides. The caller keeps what is its own: how the
/// participants are started (child processes), the START sample, and what to make of the result.
///
/// Reads   pma/health    ParticipantHealth  latest  the state of the participants started, matched by PID
///         pma/summary   EpisodeSummary     latest  the run's result; START waits until this reader matched a writer,
///                                                  so that the summary arrives as it is written
/// Writes  pma/episode   EpisodeControl     latest  START (the caller's sample), then STOP of the same run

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

/// The participants of the runs, as the caller starts them.
struct RunParticipants {
  /// Starts them, replacing those started before (see Orchestrator::Hooks::start_participants). May throw.
  std::function<std::vector<runtime::Orchestrator::Participant>()> start;
  /// The role of one that exited, if any; polled while the session waits, and before each run.
  std::function<std::optional<std::string>()> exited;
};

class RunSession {
 public:
  /// Joins the domain (throws DdsError) and makes its readers and writer.
  RunSession(RunSessionOptions options, RunParticipants participants);
  ~RunSession();
  RunSession(const RunSession&) = delete;
  RunSession& operator=(const RunSession&) = delete;

  /// One run (Orchestrator::run): START is `start`, its run id names the run; STOP is the same sample with command
  /// STOP and no scenario. SIGINT/SIGTERM (shutdown_requested) interrupts it after Options::protocol's grace. Runs
  /// one after the other, from one thread.
  runtime::Orchestrator::Result run(const msg::EpisodeControl& start, runtime::Orchestrator::Duration summary_timeout,
                                    std::vector<std::string> await_done = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::net
