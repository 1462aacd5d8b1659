#pragma once
/// @file
/// Finished runs read back from a monitor's output folder (OUT/<run>/summary.json and trajectory.csv, the files
/// the monitor and `pma simulate` write), in the web view's terms: a runs table row and a decimated series.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "web/live_runs.hpp"

namespace pma::web {

/// The rows of the runs recorded under `out`, by id; a folder without a readable summary.json is left out. At most
/// `limit` runs, the newest ones.
[[nodiscard]] std::vector<RunRow> archived_runs(const std::filesystem::path& out, std::size_t limit = 256);

/// Run `id` under `out` with the points of steps > after (decimated as a live run of `limits` would be); nullopt
/// when it has no readable summary.json. Throws std::runtime_error for a trajectory.csv it cannot parse.
[[nodiscard]] std::optional<RunView> archived_view(const std::filesystem::path& out, const std::string& id,
                                                   std::int64_t after, const LiveRunsLimits& limits = {});

}  // namespace pma::web
