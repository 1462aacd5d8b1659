#include "app/optimize_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_checks.hpp"
#include "app/optimize_campaign.hpp"
#include "app/run_files.hpp"
#include "config/config_error.hpp"
#include "episode/episode.hpp"
#include "optimizer/core/optimize.hpp"
#include "optimizer/output/tuning_report.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "optimizer/tuning/tuning_config.hpp"
#include "output/report.hpp"
#include "scenario/pma_gains.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

using namespace pma::optimizer;

struct OptimizeOptions {
  std::string scenario;
  std::string config;
  std::string algorithm;
  std::string local_algorithm;
  std::vector<std::string> params;
  std::int64_t max_evals = 0;
  double max_time = 0.0;
  std::uint64_t seed = 0;
  std::size_t starts = 0;
  std::string out = "out";
  std::vector<std::string> overrides;
  bool plots = true;
  bool quiet = false;
  // Which options were given, so that they override the --config file and the defaults only then.
  CLI::Option* algorithm_opt = nullptr;
  CLI::Option* local_algorithm_opt = nullptr;
  CLI::Option* max_evals_opt = nullptr;
  CLI::Option* max_time_opt = nullptr;
  CLI::Option* seed_opt = nullptr;
  CLI::Option* starts_opt = nullptr;
  CampaignCliOptions campaign;
  CLI::Option* workers_opt = nullptr;
  CLI::Option* no_pin_opt = nullptr;
};

/// Defaults, then --config, then the options given on the command line. Every error is a ConfigError naming the
/// option or the file:line and key.
TuningConfig resolve_config(const OptimizeOptions& o) {
  TuningConfig config = default_tuning_config();
  if (!o.config.empty()) read_tuning_config(o.config, config);
  OptimizerOptions& opt = config.options;
  if (o.algorithm_opt->count() > 0) opt.algorithm = parse_algorithm_option("--algorithm", o.algorithm);
  if (o.local_algorithm_opt->count() > 0) {
    opt.nlopt.local_algorithm = parse_algorithm_option("--local-algorithm", o.local_algorithm);
    if (!is_nlopt_local(opt.nlopt.local_algorithm)) {
      throw ConfigError("--local-algorithm " + o.local_algorithm +
                        ": expected a local NLopt solver (LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD)");
    }
  }
  if (o.max_evals_opt->count() > 0) {
    if (o.max_evals < 1) throw ConfigError("--max-evals " + std::to_string(o.max_evals) + ": expected an integer >= 1");
    opt.stop.max_evaluations = o.max_evals;
  }
  if (o.max_time_opt->count() > 0) {
    if (!(o.max_time >= 0.0)) throw ConfigError("--max-time: expected seconds >= 0 (0: no limit)");
    opt.stop.max_time_s = o.max_time;
  }
  if (o.seed_opt->count() > 0) opt.seed = o.seed;
  if (o.starts_opt->count() > 0) {
    if (o.starts < 1) throw ConfigError("--starts 0: expected an integer >= 1");
    opt.multistart.starts = o.starts;
  }
  if (!o.params.empty()) {
    config.parameters.clear();
    for (const std::string& text : o.params) {
      const Parameter p = parse_parameter_option(text);
      for (const Parameter& earlier : config.parameters) {
        if (earlier.name == p.name) throw ConfigError("--param " + text + ": parameter '" + p.name + "' given twice");
      }
      config.parameters.push_back(p);
    }
  }
  validate(config, "optimizer options");
  return config;
}

/// Progress on stderr: one live line on a terminal (redrawn at most every 100 ms), else a plain line every tenth of
/// the budget and at least every 5 s.
class Progress {
 public:
  Progress(std::string label, std::int64_t max_evaluations, bool quiet)
      : label_(std::move(label)),
        max_(max_evaluations),
        quiet_(quiet),
        live_(::isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}

  void update(const EvaluationRecord& r) {
    if (quiet_) return;
    failures_ += r.failed ? 1 : 0;
    best_ = r.best;
    const auto now = std::chrono::steady_clock::now();
    const std::int64_t done = r.id + 1;
    if (live_) {
      if (now - last_ < std::chrono::milliseconds(100) && done != max_) return;
      last_ = now;
      std::fprintf(stderr, "\r\033[K%s", line(done, now).c_str());
      std::fflush(stderr);
      return;
    }
    const std::int64_t every = std::max<std::int64_t>(1, max_ / 10);
    if (done % every == 0 || now - last_ > std::chrono::seconds(5)) {
      last_ = now;
      printed_ = done;
      std::fprintf(stderr, "%s\n", line(done, now).c_str());
    }
    done_ = done;
  }

  /// Ends the live line, or logs the final state if the run stopped between two log lines.
  void finish() {
    if (quiet_) return;
    if (live_) {
      std::fputs("\n", stderr);
    } else if (done_ != printed_) {
      std::fprintf(stderr, "%s\n", line(done_, std::chrono::steady_clock::now()).c_str());
    }
  }

 private:
  [[nodiscard]] std::string line(std::int64_t done, std::chrono::steady_clock::time_point now) const {
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    std::string text = fmt::format("{}: {}/{} evaluations, {} failed, best ISE {:.4e}, {:.0f} eval/s", label_, done,
                                   max_, failures_, best_, rate);
    if (rate > 0.0 && done < max_) text += fmt::format(", ETA {:.1f} s", static_cast<double>(max_ - done) / rate);
    return text;
  }

  std::string label_;
  std::int64_t max_;
  bool quiet_;
  bool live_;
  std::chrono::steady_clock::time_point start_, last_;
  std::int64_t failures_ = 0;
  std::int64_t done_ = 0;
  std::int64_t printed_ = 0;
  double best_ = 0.0;
};

nlohmann::json gains_to_json(const std::vector<PmaGains>& gains) {
  nlohmann::json axes = nlohmann::json::array();
  for (const PmaGains& g : gains) {
    nlohmann::json axis = nlohmann::json::object();
    for (const PmaGainInfo& info : kPmaGains) axis[std::string(info.key)] = g.*info.field;
    axes.push_back(std::move(axis));
  }
  return axes;
}

nlohmann::json tuned_to_json(const std::vector<Parameter>& parameters, const std::vector<double>& x) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < parameters.size() && i < x.size(); ++i) j[parameters[i].name] = x[i];
  return j;
}

/// The best gains re-run as a normal `pma simulate` output: trajectory.csv, summary.json, time.png, phase.png.
void write_best_run(const Scenario& s, const std::filesystem::path& dir, bool plots) {
  const auto start = std::chrono::steady_clock::now();
  const EpisodeResult r = simulate_scenario(s);
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::filesystem::create_directories(dir);
  write_run_files(s, r, dir, plots, wall_ms, s.name + " (optimised gains)");
}

void run_optimize(const OptimizeOptions& o) {
  // Everything is loaded and validated before anything is written.
  Scenario scenario = load_scenario(o.scenario, o.overrides);
  const TuningConfig config = resolve_config(o);
  const std::vector<PmaGain> gains = tuned_gains(config.parameters, "--param");
  std::unique_ptr<PmaTuningObjective> objective;
  try {
    objective = std::make_unique<PmaTuningObjective>(scenario, gains);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(o.scenario + ": " + e.what());
  }
  const SearchSpace space(config.parameters);
  const std::vector<double> start = objective->scenario_values();
  const double start_ise = objective->ise(start);

  const std::string label = "optimize " + scenario.name;
  if (!o.quiet) {
    std::string bounds;
    for (const Parameter& p : config.parameters) {
      bounds += fmt::format(" {}[{:g}, {:g}{}]", p.name, p.lower, p.upper, p.log ? ", log" : "");
    }
    std::cerr << fmt::format("{}: {} (seed {}), up to {} evaluations,{}\n", label, to_string(config.options.algorithm),
                             config.options.seed, config.options.stop.max_evaluations, bounds);
  }
  Progress progress(label, config.options.stop.max_evaluations, o.quiet);
  const OptimizationResult result = optimize(space, objective->objective(), config.options, start,
                                             [&progress](const EvaluationRecord& r) { progress.update(r); });
  progress.finish();

  const Scenario best = objective->with_gains(result.best_x);
  const std::filesystem::path dest = std::filesystem::path(o.out) / (scenario.name + "_opt");
  StagedOutput staged(dest);
  const std::filesystem::path history_csv = staged.dir() / "history.csv";
  {
    std::ofstream out(history_csv);
    write_history_csv(out, config.parameters, result.history, "ise");
    if (!out.flush()) throw std::runtime_error(history_csv.string() + ": write failed");
  }
  std::int64_t best_id = -1;
  for (const EvaluationRecord& r : result.history) {
    if (r.f == result.best_f) {
      best_id = r.id;
      break;
    }
  }
  const nlohmann::json summary = {
      {"scenario", scenario.name},
      {"algorithm", std::string(to_string(result.algorithm))},
      {"seed", result.seed},
      {"status", result.best_failed ? "failed" : "ok"},
      {"best", tuned_to_json(config.parameters, result.best_x)},
      {"ise", result.best_f},
      {"best_evaluation", best_id},
      {"gains", gains_to_json(std::get<PmaParams>(best.controller).gains)},
      // The scenario's own gains, the start point (ISE null when they diverge).
      {"start",
       {{"gains", tuned_to_json(config.parameters, start)},
        {"ise", std::isfinite(start_ise) ? nlohmann::json(start_ise) : nlohmann::json()}}},
      {"improvement",
       std::isfinite(start_ise) && result.best_f > 0.0 ? nlohmann::json(start_ise / result.best_f) : nlohmann::json()},
      {"evaluations", result.evaluations},
      {"failures", result.failures},
      {"wall_time_s", result.wall_time_s},
      {"stop_reason", std::string(to_string(result.stop_reason))},
      {"config", to_json(config)},
      {"scenario_config", scenario_to_json(best)},
  };
  {
    std::ofstream out(staged.dir() / "best.json");
    out << summary.dump(2) << '\n';
    if (!out.flush()) throw std::runtime_error("best.json: write failed");
  }
  if (o.plots) {
    ConvergencePlot plot{history_csv, staged.dir() / "convergence.png",
                         fmt::format("{}: {} (seed {})", scenario.name, to_string(result.algorithm), result.seed),
                         config.parameters.size(), "ise"};
    render_convergence_plot(plot, result.failures);
  }
  write_best_run(best, staged.dir() / "best", o.plots);
  // StagedOutput::commit moves entries by rename, which cannot replace a non-empty folder: the previous best/ goes
  // only now, once every new file exists.
  std::filesystem::remove_all(dest / "best");
  staged.commit();

  // The start's ISE is infinite when the scenario's own gains diverge: no ratio to print then.
  std::string versus_start;
  if (!std::isfinite(start_ise)) {
    versus_start = "the scenario's own gains diverged";
  } else if (result.best_f > 0.0) {
    versus_start = fmt::format("{:.2f}x below the scenario's gains, ISE {:.6e}", start_ise / result.best_f, start_ise);
  } else {
    versus_start = fmt::format("the scenario's gains: ISE {:.6e}", start_ise);
  }
  const std::string found = result.best_failed
                                ? fmt::format("every evaluation diverged (penalty {:.6e})", result.best_f)
                                : fmt::format("best ISE {:.6e}", result.best_f);
  std::cout << fmt::format("{}: {} ({}) after {} evaluations ({} failed), {:.2f} s, stopped by {}\n", scenario.name,
                           found, versus_start, result.evaluations, result.failures, result.wall_time_s,
                           to_string(result.stop_reason));
  for (std::size_t i = 0; i < config.parameters.size(); ++i) {
    std::cout << fmt::format("  {:<8} {:.6g}   (scenario {:.6g})\n", config.parameters[i].name, result.best_x[i],
                             start[i]);
  }
  std::cout << "  -> " << dest.string() << '\n';
}

}  // namespace

void add_optimize_command(CLI::App& app) {
  auto o = std::make_shared<OptimizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "optimize",
      "Tune a PMA scenario's gains {" + pma_gain_names() +
          "} (any subset) for the lowest ISE (docs/math.md §6).\nWith a scenario file: in-process; the scenario's "
          "own gains are a start point; a diverging episode scores the failure penalty and is marked failed. Writes "
          "OUT/<scenario>_opt/: history.csv, best.json, convergence.png, and best/ (the best gains re-run: "
          "trajectory.csv, summary.json, time.png, phase.png).\nWith a campaign file (a YAML with `studies:`, e.g. "
          "scenarios/campaigns/paper_tuning.yaml): every study over a pool of `pma worker` processes (--workers "
          "local ones, plus any on the domain), each evaluation stored in OUT/<campaign>_campaign/campaign.sqlite as "
          "it completes; --resume continues a killed campaign; at the end the report (report.txt, studies.csv, "
          "best_so_far.csv, comparison.png).");
  cmd->add_option("file", o->scenario,
                  "Scenario YAML (its controller must be pma) or campaign YAML; with --resume also a campaign's "
                  "folder or campaign.sqlite")
      ->check(CLI::ExistingPath);
  cmd->add_option("--config,-c", o->config,
                  "YAML file with an `optimizer:` section (algorithm, bounds, budgets, solver options)")
      ->check(CLI::ExistingFile);
  o->algorithm_opt =
      cmd->add_option("--algorithm,-a", o->algorithm, "Solver: " + algorithm_list() + " (default multistart_bfo)");
  o->local_algorithm_opt =
      cmd->add_option("--local-algorithm", o->local_algorithm, "G_MLSL_LDS's local solver (default LN_SBPLX)");
  cmd->add_option("--param,-p", o->params,
                  "A gain to tune and its bounds, NAME:MIN:MAX[:log|:linear], e.g. kp:0.01:100:log (repeatable; "
                  "replaces the default set, all four gains log-scaled)")
      ->allow_extra_args(false);
  o->max_evals_opt = cmd->add_option("--max-evals,-n", o->max_evals, "Evaluation budget (default 1000)");
  o->max_time_opt = cmd->add_option("--max-time", o->max_time, "Wall-time budget in seconds (default: none)");
  o->seed_opt = cmd->add_option("--seed", o->seed, "Seed of every stochastic part (default 1)");
  o->starts_opt = cmd->add_option("--starts", o->starts, "multistart_bfo: local searches raced (default 2)");
  cmd->add_option("--out,-o", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--set", o->overrides, "Override a scenario key: --set t_final=2 (dotted keys, YAML values)")
      ->allow_extra_args(false);
  cmd->add_flag("!--no-plots", o->plots, "Skip the PNG plots");
  cmd->add_flag("--quiet,-q", o->quiet, "No progress output");
  cmd->add_flag("--resume", o->campaign.resume,
                "Campaign: continue the campaign stored in FILE (its folder or campaign.sqlite, or the campaign YAML: "
                "then in OUT/<campaign>_campaign/) without redoing a stored evaluation");
  o->workers_opt = cmd->add_option("--workers,-w", o->campaign.workers,
                                   "Campaign: local workers to start (default: the campaign's `workers`, else one per "
                                   "core; 0: only workers already on the domain)")
                       ->check(cli::integer_in(schema::Range::closed(-1, 64)));
  o->no_pin_opt = cmd->add_flag("!--no-pin", o->campaign.pin_workers,
                                "Campaign: do not pin the local workers (default, with one local worker per CPU: "
                                "worker i with its dds backend's plant and controller on the i-th CPU, so that each "
                                "lockstep loop stays on one core)");
  cmd->add_option("--worker-wait", o->campaign.worker_wait_s,
                  "Campaign: seconds to wait for a first worker on the domain; then it fails (exit 1), its database "
                  "kept for --resume")
      ->check(cli::number_in(schema::Range::closed(1, 86400)))
      ->capture_default_str();
  add_dds_options(cmd, o->campaign.dds, false);
  add_web_options(cmd, o->campaign.web, false);
  cmd->callback([o] {
    if (o->scenario.empty()) throw ConfigError("optimize: expected a scenario or campaign file (see --help)");
    cli::require_output_folder("--out", o->out);
    const bool campaign =
        o->campaign.resume || (std::filesystem::is_regular_file(o->scenario) && is_campaign_file(o->scenario));
    if (!campaign) {
      for (const CLI::Option* opt : {o->workers_opt, o->no_pin_opt}) {
        if (opt->count() > 0) throw ConfigError(opt->get_name() + ": applies to a campaign file, not a scenario");
      }
      if (o->campaign.web.enabled()) throw ConfigError("--http: applies to a campaign file, not a scenario");
      run_optimize(*o);
      return;
    }
    for (const CLI::Option* opt :
         {o->algorithm_opt, o->local_algorithm_opt, o->max_evals_opt, o->max_time_opt, o->seed_opt, o->starts_opt}) {
      if (opt->count() > 0) {
        throw ConfigError(opt->get_name() + ": applies to a scenario; a campaign sets it per study in its file");
      }
    }
    if (!o->params.empty() || !o->config.empty() || !o->overrides.empty()) {
      throw ConfigError("--param, --config and --set apply to a scenario; a campaign sets them per study");
    }
    o->campaign.file = o->scenario;
    o->campaign.out = o->out;
    o->campaign.plots = o->plots;
    o->campaign.quiet = o->quiet;
    const int code = run_campaign_command(o->campaign);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
