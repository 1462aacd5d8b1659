#pragma once
/// @file
/// Tuning campaigns read from their SQLite databases (optimizer/output/campaign_store.hpp), in the web view's terms:
/// each study's best value so far against its evaluations, the studies side by side, the workers that computed
/// them. Read through a connection of its own, so a running campaign's database is read while it is written.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace pma::web {

/// OUT/<name>_campaign/campaign.sqlite under `out`, then `extra` (each once), in that order.
[[nodiscard]] std::vector<std::filesystem::path> find_campaigns(const std::filesystem::path& out,
                                                                const std::vector<std::filesystem::path>& extra);

/// The name a page uses for a campaign database: its folder's name ("tune_campaign").
[[nodiscard]] std::string campaign_name(const std::filesystem::path& database);

/// {"name", "file", "studies", "evaluations"}. Throws optimizer::StoreError when the file is not a campaign
/// database.
[[nodiscard]] nlohmann::json campaign_summary(const std::filesystem::path& database);

/// {"name", "file", "now_unix", "studies": [{"id", "algorithm", "scenario", "backend", "status", "budget",
/// "evaluations", "failures", "best_f", "best": [[evaluation, best so far], ...] (at most max_points, the last one
/// always)}], "workers": [{"name", "evaluations", "failures", "last_unix", "per_minute", "state"}]}. A worker is
/// "busy" when it stored an evaluation within the last 10 s and the campaign is not over, else "idle". Throws
/// optimizer::StoreError as campaign_summary.
[[nodiscard]] nlohmann::json campaign_detail(const std::filesystem::path& database, std::size_t max_points = 1000);

}  // namespace pma::web
