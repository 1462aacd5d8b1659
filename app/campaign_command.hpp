#pragma once
/// @file
/// `pma campaign report DB_OR_DIR [--out DIR] [--no-plots]`: the report of a tuning campaign from its SQLite store,
/// complete or still running (optimizer/output/campaign_report.hpp): the table on stdout, and studies.csv,
/// best_so_far.csv, report.txt and comparison.png in --out (default: the database's folder). A missing file or one
/// that is not a campaign database is a ConfigError (exit code 2).

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

namespace pma {

/// The file name of a campaign's database inside its folder.
inline constexpr const char* kCampaignDatabaseName = "campaign.sqlite";

/// The campaign database a command-line argument names: the file itself, or DIR/campaign.sqlite for a folder.
/// Throws ConfigError when there is no such file.
std::filesystem::path resolve_campaign_database(const std::string& db_or_dir);

/// Registers `pma campaign` and its subcommand `report`.
void add_campaign_command(CLI::App& app);

}  // namespace pma
