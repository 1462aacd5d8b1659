#include "app/run_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>

#include "process/child_process.hpp"
#include "app/dds_options.hpp"
#include "config/config_error.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "scenario/scenario.hpp"
#include "idl/pmaPubSubTypes.h"

namespace pma {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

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

/// What the orchestrator sees on the domain: the health of its children and the run's summary.
class RunObserver {
 public:
  RunObserver(net::DdsNode& node, std::string run_id) : run_id_(std::move(run_id)) {
    node.make_reader(net::topics::kHealth, [this](const msg::ParticipantHealth& h) {
                                                         std::lock_guard lock(mutex_);
                                                         health_[h.pid()] = h;
                                                         changed_.notify_all();
                                                       });
    summary_reader_ = &node.make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) {
          if (s.run_id().to_string() != run_id_) return;
          std::lock_guard lock(mutex_);
          summary_ = s;
          changed_.notify_all();
        });
  }

  /// Whether this orchestrator's summary reader matched a plant: START waits for this too, so that the summary is
  /// delivered as it is written rather than from the plant's history.
  bool summary_matched() const { return summary_reader_->matches().count() > 0; }

  /// Waits until pred() holds (checked under the lock), the deadline passes, or `alive()` turns false.
  template <class Pred, class Alive>
  bool wait(Pred pred, Clock::time_point deadline, Alive alive) {
    std::unique_lock lock(mutex_);
    while (!pred()) {
      if (Clock::now() >= deadline || !alive() || net::shutdown_requested()) return false;
      changed_.wait_for(lock, 50ms);
    }
    return true;
  }

  bool has_state(pid_t pid, const std::string& state, const std::string& run = "") const {
    const auto it = health_.find(pid);
    return it != health_.end() && it->second.state().to_string() == state &&
           (run.empty() || it->second.run_id().to_string() == run);
  }
  const std::optional<msg::EpisodeSummary>& summary() const { return summary_; }

 private:
  std::string run_id_;
  net::Reader<msg::EpisodeSummary>* summary_reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int32_t, msg::ParticipantHealth> health_;
  std::optional<msg::EpisodeSummary> summary_;
};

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
  std::vector<std::string> common{"--domain", std::to_string(o.dds.domain), "--transport", o.dds.transport,
                                  "--run", run_id};
  auto with = [&](std::string role, std::vector<std::string> extra) {
    std::vector<std::string> args{std::move(role)};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  std::map<std::string, std::unique_ptr<ChildProcess>> children;
  net::DdsNode node(o.dds.domain, "pma-run", o.dds.parsed_transport());
  RunObserver observer(node, run_id);
  auto& episode = node.make_writer(net::topics::kEpisode);

  children["plant"] = std::make_unique<ChildProcess>(self, with("plant", {}), logs / "plant.log");
  children["controller"] = std::make_unique<ChildProcess>(self, with("controller", {}), logs / "controller.log");
  if (o.monitor) {
    std::vector<std::string> extra{"--out", o.out, "--no-status", "--ready-after-plant"};
    if (!o.plots) extra.emplace_back("--no-plots");
    children["monitor"] = std::make_unique<ChildProcess>(self, with("monitor", extra), logs / "monitor.log");
  }
  std::string dead;
  auto alive = [&] {
    for (auto& [role, child] : children) {
      if (!child->running()) {
        dead = role;
        return false;
      }
    }
    return true;
  };
  auto fail = [&](const std::string& what) -> int {
    std::cerr << "error: run " << run_id << ": " << what << '\n';
    if (!dead.empty()) std::cerr << "the " << dead << " exited; its log:\n" << children[dead]->log_tail();
    for (auto& [role, child] : children) child->stop(2s);
    return 1;
  };

  std::cerr << fmt::format("run {}: domain {}, transport {}, {} mode, {} steps; participants:", run_id,
                           o.dds.domain, o.dds.transport, o.mode, s.steps);
  for (auto& [role, child] : children) std::cerr << ' ' << role << '=' << child->pid();
  std::cerr << '\n';

  if (!observer.wait(
          [&] {
            for (auto& [role, child] : children) {
              if (!observer.has_state(child->pid(), "ready")) return false;
            }
            return observer.summary_matched();
          },
          Clock::now() + 30s, alive)) {
    return fail(observer.summary_matched() ? "the participants did not report ready within 30 s"
                                           : "the plant's summary writer was not matched within 30 s");
  }

  const msg::EpisodeControl start = net::episode_start(run_id, json, !realtime, o.time_scale, o.deadline, o.pace);
  if (!episode.write(start)) return fail("cannot publish START");
  const auto started = Clock::now();

  double expected_s = 0.0;
  if (realtime) expected_s = static_cast<double>(s.steps) * s.h * o.time_scale;
  if (o.pace > 0.0) expected_s = static_cast<double>(s.steps) / o.pace;
  const double timeout_s = o.timeout_s > 0.0 ? o.timeout_s : 60.0 + 2.0 * expected_s;
  const auto deadline = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  if (!observer.wait([&] { return observer.summary().has_value(); }, deadline, alive)) {
    return fail(net::shutdown_requested() ? "interrupted" : fmt::format("no summary within {:.0f} s", timeout_s));
  }
  if (o.monitor &&
      !observer.wait([&] { return observer.has_state(children["monitor"]->pid(), "done", run_id); },
                     Clock::now() + 60s, alive)) {
    return fail("the monitor did not finish writing within 60 s");
  }
  msg::EpisodeControl stop = start;
  stop.command(msg::EPISODE_STOP);
  stop.scenario_json("");
  episode.write(stop);
  for (auto& [role, child] : children) {
    if (!child->stop(5s)) std::cerr << "warning: the " << role << " had to be killed\n";
  }

  const msg::EpisodeSummary& r = *observer.summary();
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12} {:>12} {:>12} {:>10} {:>10}  {}\n", "run", "mode", "steps",
                           "ISE", "final error", "max error", "steps/s", "p99 [us]", "status");
  const double wall = r.wall_time_s() > 0 ? r.wall_time_s() : 1e-9;
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12.4e} {:>12.4e} {:>12.4e} {:>10.0f} {:>10.1f}  {}\n", run_id,
                           o.mode, r.steps(), r.ise(), r.final_error(), r.max_error(),
                           static_cast<double>(r.steps()) / wall, r.loop().period_p99_us(), r.status().to_string());
  if (realtime) {
    std::cout << fmt::format("loop period mean {:.1f} us p99 {:.1f} max {:.1f}; jitter mean {:.1f} p99 {:.1f} max {:.1f}; "
                             "controller exec mean {:.1f} us p99 {:.1f}; late {} missing {}\n",
                             r.loop().period_mean_us(), r.loop().period_p99_us(), r.loop().period_max_us(),
                             r.loop().jitter_mean_us(), r.loop().jitter_p99_us(), r.loop().jitter_max_us(),
                             r.loop().exec_mean_us(), r.loop().exec_p99_us(), r.loop().late_commands(),
                             r.loop().missing_commands());
  }
  if (!r.message().to_string().empty()) std::cout << "message: " << r.message().to_string() << '\n';
  if (o.monitor) std::cerr << "outputs: " << (std::filesystem::path(o.out) / run_id).string() << '\n';
  const std::string status = r.status().to_string();
  return status == "ok" || status == "diverged" ? 0 : 1;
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
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--deadline", o->deadline, "Real time: a command later than this fraction of the period is late")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  cmd->add_option("--pace", o->pace, "Lockstep: at most this many steps per second (0: as fast as possible)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--run-id", o->run_id, "Run id (default: the scenario's name); names the output folder");
  cmd->add_option("--out,-o", o->out, "Output folder (the monitor writes OUT/<run id>/)")->capture_default_str();
  cmd->add_flag("!--no-plots", o->plots, "Skip the PNG plots");
  cmd->add_flag("!--no-monitor", o->monitor, "Do not start a monitor (no files; the summary is still printed)");
  cmd->add_option("--timeout", o->timeout_s, "Seconds to wait for the run (default: 60 + twice its duration)")
      ->check(CLI::PositiveNumber);
  cmd->callback([o] {
    const int code = run_episode_over_dds(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
