#pragma once
/// @file
/// One in-process run of a scenario and its files, shared by `pma simulate` and `pma optimize` (its best gains).

#include <filesystem>
#include <string>

#include "episode/episode.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// Runs the scenario in-process with a fresh plant and controller (the trajectory is recorded).
EpisodeResult simulate_scenario(const Scenario& scenario);

/// Writes into `dir` (which must exist) trajectory.csv, summary.json (status, metrics, faults, wall time, the
/// resolved configuration) and, if `plots`, time.png and phase.png titled `title`. Throws on a failed write.
void write_run_files(const Scenario& scenario, const EpisodeResult& result, const std::filesystem::path& dir,
                     bool plots, double wall_ms, const std::string& title);

}  // namespace pma
