#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// `pma run`: the orchestrator. Starts plant, controller and monitor as child processes (each bound to this run id,
/// in a process group of its own, its output in OUT/.<run>.logs-<pid>/ until the logs join the run's record), waits
/// (bounded) for each to report ready, publishes START with the resolved scenario, waits for the plant's summary and
/// the monitor's files, publishes STOP and stops the children by PID, plant, controller, monitor (SIGTERM, then
/// SIGKILL). A child that dies is named at once and the run stopped; SIGINT/SIGTERM stop the run as `interrupted`
/// (130/143), a second one kills the children. The protocol is runtime/orchestrator.hpp, driven over DDS by
/// transport/run_session.hpp; this command owns the command line, the children, the output and the exit code
/// (app/exit_codes.hpp).
///
/// Reads   pma/health    ParticipantHealth  latest  readiness of its children, matched by PID
///         pma/summary   EpisodeSummary     latest  the run's result
/// Writes  pma/episode   EpisodeControl     latest  START (resolved scenario, loop mode), then STOP (stopped, or
///                                                  interrupted after a signal)
void add_run_command(CLI::App& app);

}  // namespace pma
