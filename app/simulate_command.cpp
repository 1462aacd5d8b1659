#include "app/simulate_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

#include "app/cli_checks.hpp"
#include "app/exit_codes.hpp"
#include "app/run_files.hpp"
#include "config/config_error.hpp"
#include "episode/episode.hpp"
#include "output/report.hpp"
#include "process/shipped_data.hpp"
#include "runtime/run_status.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

struct SimulateOptions {
  std::vector<std::string> scenarios;
  bool all = false;
  std::string scenario_dir = "scenarios";
  std::string out = "out";
  std::vector<std::string> overrides;
  bool plots = true;
  bool quiet = false;
};

struct RunRow {
  std::string name;
  std::string controller;
  EpisodeResult result;
};

std::vector<std::filesystem::path> shipped_scenarios(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  if (ec) throw ConfigError(dir.string() + ": expected a folder of scenario .yaml files: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw ConfigError(dir.string() + ": expected scenario .yaml files, found none");
  return files;
}

int run_simulate(const SimulateOptions& o) {
  std::vector<std::filesystem::path> files(o.scenarios.begin(), o.scenarios.end());
  if (o.all) {
    // A relative folder not in the working folder is looked up in the data shipped with the program.
    const auto shipped = shipped_scenarios(find_shipped(o.scenario_dir).value_or(o.scenario_dir));
    files.insert(files.end(), shipped.begin(), shipped.end());
  }
  if (files.empty()) throw CLI::ValidationError("simulate", "give one or more scenario files, or --all");

  // Every file is loaded and validated before anything is written.
  std::vector<Scenario> scenarios;
  for (const auto& f : files) scenarios.push_back(load_scenario(f, o.overrides));

  std::vector<RunRow> rows;
  for (const Scenario& s : scenarios) {
    const auto start = std::chrono::steady_clock::now();
    EpisodeResult result = simulate_scenario(s);
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::filesystem::path dest = std::filesystem::path(o.out) / s.name;
    StagedOutput staged(dest);
    write_run_files(s, result, staged.dir(), o.plots, wall_ms, s.name);
    staged.commit();
    if (!o.quiet) {
      std::cerr << fmt::format("[{}/{}] {}: ISE {:.4e}{} -> {}\n", rows.size() + 1, scenarios.size(), s.name,
                               result.metrics.ise, result.diverged ? " (DIVERGED)" : "", dest.string());
    }
    rows.push_back({s.name, controller_type(s.controller), std::move(result)});
  }

  std::cout << fmt::format("{:<28} {:<10} {:>12} {:>12} {:>12} {:>12} {:>12}  {}\n", "scenario", "controller", "ISE",
                           "IAE", "ITAE", "final error", "max error", "status");
  for (const RunRow& r : rows) {
    const Metrics& m = r.result.metrics;
    const runtime::RunStatus status = r.result.diverged ? runtime::RunStatus::diverged : runtime::RunStatus::ok;
    std::cout << fmt::format("{:<28} {:<10} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}  {}\n", r.name,
                             r.controller, m.ise, m.iae, m.itae, m.final_error, m.max_error,
                             runtime::to_string(status));
  }
  const bool diverged = std::any_of(rows.begin(), rows.end(), [](const RunRow& r) { return r.result.diverged; });
  return diverged ? exit_code::kDiverged : exit_code::kOk;
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run scenarios in-process (no DDS) and write, per scenario, OUT/<name>/trajectory.csv, summary.json, "
      "time.png and phase.png; prints one table of the metrics.");
  cmd->add_option("scenario", options->scenarios, "Scenario YAML files")->check(CLI::ExistingFile);
  cmd->add_flag("--all", options->all, "Also run every .yaml of --scenario-dir (the paper's experiments)");
  cmd->add_option("--scenario-dir", options->scenario_dir,
                  "Folder of shipped scenarios (relative: in the working folder, else in the installed data)")
      ->capture_default_str();
  cmd->add_option("--out,-o", options->out, "Output folder")->capture_default_str();
  cmd->add_option("--set", options->overrides,
                  "Override a scenario key: --set controller.kp=2 --set 'xi0=[0.1,0]' (dotted keys, YAML values)")
      ->allow_extra_args(false);
  cmd->add_flag("!--no-plots", options->plots, "Skip the PNG plots");
  cmd->add_flag("--quiet,-q", options->quiet, "Only print the table");
  cmd->footer(
      "Exit status: 0 every run ended ok, 2 a usage or configuration error (nothing is written), 3 a run diverged "
      "(its files are written); the table of `pma run --help` holds for both.");
  cmd->callback([options] {
    cli::require_output_folder("--out", options->out);
    const int code = run_simulate(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
