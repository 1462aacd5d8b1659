#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "app/dds_options.hpp"
#include "runtime/orchestrator.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// What `pma run` and `pma start` both take: the scenario, how it runs and for how long at most.
struct RunScenarioOptions {
  std::string scenario;
  std::vector<std::string> overrides;
  DdsCliOptions dds;
  std::string mode = "lockstep";
  double time_scale = 1.0;
  double deadline = 1.0;
  double pace = 0.0;
  std::string run_id;
  double timeout_s = 0.0;
};

/// The scenario positional, --set, the DDS options, --mode, --time-scale, --deadline, --pace, --run-id (`run_id_help`
/// says what the default is) and --timeout, into `o`.
void add_run_scenario_options(CLI::App* cmd, RunScenarioOptions& o, const std::string& run_id_help);

/// A run made ready to START: its scenario resolved and checked, its run id, the START sample's scenario text.
struct PreparedRun {
  Scenario scenario;
  std::string run_id;
  std::string json;
  bool realtime = false;
  runtime::Orchestrator::Duration timeout{};  ///< from START to the summary (--timeout, else 60 s + twice its length)
};
/// Loads the scenario (with no file: the shipped PMA experiment) and checks the run id (`default_id` when --run-id is
/// not given, "" for the scenario's name) and the START's size; throws ConfigError.
PreparedRun prepare_run(const RunScenarioOptions& o, const std::string& default_id = "");

/// The exit code of a run's result (app/exit_codes.hpp); `signal` the one that interrupted it, 0 for none.
int exit_code_of(const runtime::Orchestrator::Result& result, int signal);

/// How `pma run` and `pma start` drive a run's protocol: on SIGINT/SIGTERM STOP (interrupted) with a wind-down short
/// enough that every process stops within 2 s of the signal; after a failure a longer wind-down for the record.
runtime::Orchestrator::Options interactive_run_protocol();

/// The result table of a run on stdout, as `pma run` and `pma start` print it.
void print_run_summary(const runtime::RunSummary& r, const std::string& run_id, const std::string& mode, bool realtime);

/// `pma run`: the orchestrator. Starts plant, controller and monitor as child processes (each bound to this run id,
/// in a process group of its own, its output in OUT/.<run>.logs-<pid>/ until the logs join the run's record), waits
/// (bounded) for each to report ready, publishes START with the resolved scenario, waits for the plant's summary and
/// the monitor's files, publishes STOP and stops the children by PID, plant, controller, monitor (SIGTERM, then
/// SIGKILL). A child that dies is named at once and the run stopped; SIGINT/SIGTERM stop the run as `interrupted`
/// (130/143), a second one kills the children. The protocol is runtime/orchestrator.hpp, driven over DDS by
/// transport/run_session.hpp; this command owns the command line, the children, the output and the exit code
/// (app/exit_codes.hpp).
///
/// It refuses (exit 2, nothing started) when a plant or controller already on the domain, not one of its children,
/// says it serves the run's id too (ParticipantHealth.serves heard during the children's bring-up).
///
/// Reads   pma/health    ParticipantHealth  latest  readiness of its children, matched by PID; the runs other
///                                                  services serve (the refusal above)
///         pma/summary   EpisodeSummary     latest  the run's result
/// Writes  pma/episode   EpisodeControl     latest  START (resolved scenario, loop mode), then STOP (stopped, or
///                                                  interrupted after a signal)
void add_run_command(CLI::App& app);

}  // namespace pma
