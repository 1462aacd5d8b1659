#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// `pma start`: a run on services already on the domain (`pma plant`, `pma controller`, `pma monitor`, on this
/// machine or others). Joins the domain, listens for --discovery seconds to the services' health, and picks the
/// ones whose ParticipantHealth.serves takes the run id: exactly one plant, a controller (the first by participant id
/// when several), the monitor when one serves it (START then requires it, and the run waits for its files). It
/// refuses, exit 2 and naming what it heard, when no plant or no controller serves the run, or two plants do. Then
/// the run protocol of `pma run` (runtime/orchestrator.hpp, the services matched by participant id, not by PID):
/// START, the summary, the monitor's done, STOP; the same result table and exit status as `pma run`.
///
/// Reads   pma/health    ParticipantHealth  latest  who serves the run, and their readiness
///         pma/summary   EpisodeSummary     latest  the run's result
/// Writes  pma/episode   EpisodeControl     latest  START (resolved scenario, loop mode), then STOP
void add_start_command(CLI::App& app);

}  // namespace pma
