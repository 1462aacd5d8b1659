#include "app/campaign_command.hpp"

#include <iostream>
#include <memory>
#include <optional>

#include "app/cli_checks.hpp"
#include "config/config_error.hpp"
#include "optimizer/output/campaign_report.hpp"
#include "optimizer/output/campaign_store.hpp"

namespace pma {
namespace {

struct ReportOptions {
  std::string database;
  std::string out;
  bool plots = true;
};

void run_report(const ReportOptions& o) {
  const std::filesystem::path file = resolve_campaign_database(o.database);
  // A file that is not a campaign database is an input error like a missing one (exit code 2); a store failing
  // later (e.g. the disk) is not.
  std::optional<optimizer::CampaignStore> store;
  try {
    store.emplace(optimizer::CampaignStore::open(file));
  } catch (const optimizer::StoreError& e) {
    throw ConfigError(e.what());
  }
  const std::filesystem::path folder = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  const std::filesystem::path out = o.out.empty() ? folder : std::filesystem::path(o.out);
  optimizer::print_campaign_table(std::cout, *store);
  optimizer::write_campaign_report(*store, out, o.plots);
  std::cout << "  -> " << out.string() << '\n';
}

}  // namespace

std::filesystem::path resolve_campaign_database(const std::string& db_or_dir) {
  std::filesystem::path file(db_or_dir);
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) file /= kCampaignDatabaseName;
  if (!std::filesystem::exists(file, ec)) {
    throw ConfigError(file.string() + ": no such file (expected a campaign database, or a folder holding " +
                      kCampaignDatabaseName + ")");
  }
  return file;
}

void add_campaign_command(CLI::App& app) {
  CLI::App* campaign =
      app.add_subcommand("campaign", "Tuning campaigns: many optimisation studies in one SQLite store");
  campaign->require_subcommand(1);

  auto o = std::make_shared<ReportOptions>();
  CLI::App* report = campaign->add_subcommand(
      "report",
      "Report on a campaign, finished or still running: one row per study (scenario, algorithm, seed, backend, "
      "status, evaluations, failures, best ISE and gains, wall time) and the algorithms side by side on stdout; "
      "studies.csv, best_so_far.csv, report.txt and comparison.png (best ISE so far against evaluations, one line "
      "per study, one colour per algorithm) in --out.");
  report
      ->add_option("database", o->database,
                   std::string("The campaign database (.sqlite), or a folder holding ") + kCampaignDatabaseName)
      ->required();
  report->add_option("--out,-o", o->out, "Output folder (default: the database's folder)");
  report->add_flag("!--no-plots", o->plots, "Skip comparison.png");
  report->callback([o] {
    if (!o->out.empty()) cli::require_output_folder("--out", o->out);
    run_report(*o);
  });
}

}  // namespace pma
