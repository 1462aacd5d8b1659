#include "app/simulate_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>

#include "common/config_error.hpp"
#include "common/scenario.hpp"
#include "monitor/report.hpp"
#include "sim/episode.hpp"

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

void write_outputs(const Scenario& s, const EpisodeResult& r, const std::filesystem::path& dest, bool plots,
                   double wall_ms) {
  StagedOutput staged(dest);
  const std::filesystem::path csv = staged.dir() / "trajectory.csv";
  {
    std::ofstream out(csv);
    write_trajectory_csv(out, r.trajectory, s.h);
    if (!out.flush()) throw std::runtime_error(csv.string() + ": write failed");
  }
  nlohmann::json summary = {
      {"scenario", s.name},
      {"status", r.diverged ? "diverged" : "ok"},
      {"controller", s.controller.type},
      {"steps", s.steps},
      {"h", s.h},
      {"metrics", metrics_to_json(r.metrics)},
      {"controller_faults", r.controller_faults},
      {"wall_time_ms", wall_ms},
      {"config", scenario_to_json(s)},
  };
  if (r.diverged_at) summary["diverged_at"] = *r.diverged_at;
  {
    std::ofstream out(staged.dir() / "summary.json");
    out << summary.dump(2) << '\n';
    if (!out.flush()) throw std::runtime_error("summary.json: write failed");
  }
  if (plots) {
    PlotRequest request{csv, staged.dir(), s.name, s.dim(), s.xi0, s.target, {}};
    for (const auto& e : s.schedule->events()) {
      request.shaded_windows.emplace_back(static_cast<double>(e.window.first) * s.h,
                                          static_cast<double>(e.window.last) * s.h);
    }
    render_plots(request);
  }
  staged.commit();
}

int run_simulate(const SimulateOptions& o) {
  std::vector<std::filesystem::path> files(o.scenarios.begin(), o.scenarios.end());
  if (o.all) {
    const auto shipped = shipped_scenarios(o.scenario_dir);
    files.insert(files.end(), shipped.begin(), shipped.end());
  }
  if (files.empty()) throw CLI::ValidationError("simulate", "give one or more scenario files, or --all");

  // Every file is loaded and validated before anything is written.
  std::vector<Scenario> scenarios;
  for (const auto& f : files) scenarios.push_back(load_scenario(f, o.overrides));

  std::vector<RunRow> rows;
  for (const Scenario& s : scenarios) {
    const auto start = std::chrono::steady_clock::now();
    DsPlant plant = make_plant(s);
    const std::unique_ptr<Controller> controller = make_controller(s);
    EpisodeOptions options;
    options.divergence_bound = s.plant.divergence_bound;
    EpisodeResult result = run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, options);
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const std::filesystem::path dest = std::filesystem::path(o.out) / s.name;
    write_outputs(s, result, dest, o.plots, wall_ms);
    if (!o.quiet) {
      std::cerr << fmt::format("[{}/{}] {}: ISE {:.4e}{} -> {}\n", rows.size() + 1, scenarios.size(), s.name,
                               result.metrics.ise, result.diverged ? " (DIVERGED)" : "", dest.string());
    }
    rows.push_back({s.name, s.controller.type, std::move(result)});
  }

  std::cout << fmt::format("{:<28} {:<10} {:>12} {:>12} {:>12} {:>12} {:>12}  {}\n", "scenario", "controller", "ISE",
                           "IAE", "ITAE", "final error", "max error", "status");
  for (const RunRow& r : rows) {
    const Metrics& m = r.result.metrics;
    std::cout << fmt::format("{:<28} {:<10} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e} {:>12.4e}  {}\n", r.name,
                             r.controller, m.ise, m.iae, m.itae, m.final_error, m.max_error,
                             r.result.diverged ? "diverged" : "ok");
  }
  return 0;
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
  cmd->add_option("--scenario-dir", options->scenario_dir, "Folder of shipped scenarios")->capture_default_str();
  cmd->add_option("--out,-o", options->out, "Output folder")->capture_default_str();
  cmd->add_option("--set", options->overrides,
                  "Override a scenario key: --set controller.kp=2 --set 'xi0=[0.1,0]' (dotted keys, YAML values)")
      ->allow_extra_args(false);
  cmd->add_flag("!--no-plots", options->plots, "Skip the PNG plots");
  cmd->add_flag("--quiet,-q", options->quiet, "Only print the table");
  cmd->callback([options] {
    const int code = run_simulate(*options);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
