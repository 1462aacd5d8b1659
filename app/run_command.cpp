#include "app/run_command.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "app/cli_checks.hpp"
#include "app/dds_options.hpp"
#include "config/config_error.hpp"
#include "process/child_process.hpp"
#include "runtime/orchestrator.hpp"
#include "scenario/scenario.hpp"
#include "transport/messages.hpp"
#include "transport/run_session.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;

struct RunOptions {
  std::string scenario;
  std::vector<std::string> overrides;
  DdsCliOptions dds;
  std::string mode = "lockstep";
  double time_scale = 1.0;
  double deadline = 1.0;
  double pace = 0.0;
  std::string run_id;
  std::string out = "out";
  bool plots = true;
  bool monitor = true;
  double timeout_s = 0.0;
};

/// The shipped PMA experiment when no scenario is given: from the working folder, else beside the executable's
/// source tree; else the built-in defaults (the same sanity setup).
Scenario default_scenario() {
  const std::filesystem::path name = "scenarios/03_pma_reference_1.yaml";
  for (const auto& base : {std::filesystem::current_path(), std::filesystem::path(PMA_SOURCE_DIR)}) {
    if (std::filesystem::is_regular_file(base / name)) return load_scenario(base / name);
  }
  return load_scenario_text("name: 03_pma_reference_1\n", "03_pma_reference_1");
}

int run_episode_over_dds(const RunOptions& o) {
  Scenario s = o.scenario.empty() ? default_scenario() : load_scenario(o.scenario, o.overrides);
  if (o.scenario.empty() && !o.overrides.empty()) throw ConfigError("--set needs a scenario file");
  const std::string run_id = o.run_id.empty() ? s.name : o.run_id;
  net::validate_run_id(run_id);
  const std::string json = scenario_to_json(s).dump();
  if (json.size() >= msg::MAX_SCENARIO_BYTES) {
    throw ConfigError("scenario: the resolved configuration has " + std::to_string(json.size()) +
                      " bytes, expected fewer than " + std::to_string(msg::MAX_SCENARIO_BYTES));
  }
  const bool realtime = o.mode == "realtime";

  const std::filesystem::path logs = std::filesystem::path(o.out) / run_id / "logs";
  std::filesystem::remove_all(logs);
  const std::filesystem::path self = self_executable();
  std::vector<std::string> common{"--domain", std::to_string(o.dds.domain), "--transport", o.dds.transport, "--run",
                                  run_id};
  auto with = [&](std::string role, std::vector<std::string> extra) {
    std::vector<std::string> args{std::move(role)};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  std::map<std::string, std::unique_ptr<ChildProcess>> children;
  net::RunParticipants participants;
  participants.start = [&] {
    children["plant"] = std::make_unique<ChildProcess>(self, with("plant", {}), logs / "plant.log");
    children["controller"] = std::make_unique<ChildProcess>(self, with("controller", {}), logs / "controller.log");
    if (o.monitor) {
      std::vector<std::string> extra{"--out", o.out, "--no-status", "--ready-after-plant"};
      if (!o.plots) extra.emplace_back("--no-plots");
      children["monitor"] = std::make_unique<ChildProcess>(self, with("monitor", extra), logs / "monitor.log");
    }
    std::cerr << fmt::format("run {}: domain {}, transport {}, {} mode, {} steps; participants:", run_id, o.dds.domain,
                             o.dds.transport, o.mode, s.steps);
    std::vector<runtime::Orchestrator::Participant> started;
    for (auto& [role, child] : children) {
      std::cerr << ' ' << role << '=' << child->pid();
      started.push_back({role, child->pid()});
    }
    std::cerr << '\n';
    return started;
  };
  participants.exited = [&]() -> std::optional<std::string> {
    for (auto& [role, child] : children) {
      if (!child->running()) return role;
    }
    return std::nullopt;
  };
  net::RunSessionOptions session_options;
  session_options.domain = o.dds.domain;
  session_options.transport = o.dds.parsed_transport();
  session_options.name = "pma-run";
  net::RunSession session(std::move(session_options), std::move(participants));

  double expected_s = 0.0;
  if (realtime) expected_s = static_cast<double>(s.steps) * s.h * o.time_scale;
  if (o.pace > 0.0) expected_s = static_cast<double>(s.steps) / o.pace;
  const double timeout_s = o.timeout_s > 0.0 ? o.timeout_s : 60.0 + 2.0 * expected_s;
  const auto timeout =
      std::chrono::duration_cast<runtime::Orchestrator::Duration>(std::chrono::duration<double>(timeout_s));
  std::vector<std::string> await_done;
  if (o.monitor) await_done.emplace_back("monitor");  // its files written
  const auto result =
      session.run(net::episode_start(run_id, json, !realtime, o.time_scale, o.deadline, o.pace), timeout, await_done);

  if (result.outcome != runtime::Orchestrator::Outcome::completed) {
    std::cerr << "error: run " << run_id << ": " << result.reason;
    if (result.outcome == runtime::Orchestrator::Outcome::exited) {
      std::cerr << "; its log:\n" << children[result.participant]->log_tail();
    } else {
      std::cerr << '\n';
    }
    for (auto& [role, child] : children) child->stop(2s);
    return 1;
  }
  for (auto& [role, child] : children) {
    if (!child->stop(5s)) std::cerr << "warning: the " << role << " had to be killed\n";
  }

  const runtime::Orchestrator::Summary& r = *result.summary;
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12} {:>12} {:>12} {:>10} {:>10}  {}\n", "run", "mode", "steps",
                           "ISE", "final error", "max error", "steps/s", "p99 [us]", "status");
  const double wall = r.wall_time_s > 0 ? r.wall_time_s : 1e-9;
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12.4e} {:>12.4e} {:>12.4e} {:>10.0f} {:>10.1f}  {}\n", run_id,
                           o.mode, r.steps, r.ise, r.final_error, r.max_error, static_cast<double>(r.steps) / wall,
                           r.loop.period_p99_us, runtime::to_string(r.status));
  if (realtime) {
    std::cout << fmt::format(
        "loop period mean {:.1f} us p99 {:.1f} max {:.1f}; jitter mean {:.1f} p99 {:.1f} max {:.1f}; "
        "controller exec mean {:.1f} us p99 {:.1f}; late {} missing {}\n",
        r.loop.period_mean_us, r.loop.period_p99_us, r.loop.period_max_us, r.loop.jitter_mean_us, r.loop.jitter_p99_us,
        r.loop.jitter_max_us, r.loop.exec_mean_us, r.loop.exec_p99_us, r.loop.late_commands, r.loop.missing_commands);
  }
  if (!r.message.empty()) std::cout << "message: " << r.message << '\n';
  if (o.monitor) std::cerr << "outputs: " << (std::filesystem::path(o.out) / run_id).string() << '\n';
  return r.status == runtime::RunStatus::ok || r.status == runtime::RunStatus::diverged ? 0 : 1;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run one episode over DDS: start the plant, controller and monitor participants as child processes, wait "
      "for the run, stop them, print the result. With no scenario: the paper's PMA experiment.");
  cmd->add_option("scenario", o->scenario, "Scenario YAML (default: scenarios/03_pma_reference_1.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->overrides, "Override a scenario key (as for simulate)");
  add_dds_options(cmd, o->dds, false);
  cmd->add_option("--mode", o->mode, "lockstep (bit-identical to simulate) or realtime (wall-clock period)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  cmd->add_option("--time-scale", o->time_scale, "Real time: step every h * time_scale seconds")
      ->check(cli::number_in(schema::Range::above(0)))
      ->capture_default_str();
  cmd->add_option("--deadline", o->deadline, "Real time: a command later than this fraction of the period is late")
      ->check(cli::number_in(schema::Range::closed(0.01, 1.0)))
      ->capture_default_str();
  cmd->add_option("--pace", o->pace, "Lockstep: at most this many steps per second (0: as fast as possible)")
      ->check(cli::number_in(schema::Range::at_least(0)))
      ->capture_default_str();
  cmd->add_option("--run-id", o->run_id, "Run id (default: the scenario's name); names the output folder");
  cmd->add_option("--out,-o", o->out, "Output folder (the monitor writes OUT/<run id>/)")->capture_default_str();
  cmd->add_flag("!--no-plots", o->plots, "Skip the PNG plots");
  cmd->add_flag("!--no-monitor", o->monitor, "Do not start a monitor (no files; the summary is still printed)");
  cmd->add_option("--timeout", o->timeout_s, "Seconds to wait for the run (default: 60 + twice its duration)")
      ->check(cli::number_in(schema::Range::above(0)));
  cmd->callback([o] {
    const int code = run_episode_over_dds(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
