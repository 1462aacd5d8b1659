#include "app/run_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "app/cli_checks.hpp"
#include "app/dds_options.hpp"
#include "app/exit_codes.hpp"
#include "app/web_options.hpp"
#include "config/config_error.hpp"
#include "monitor/node/run_files.hpp"
#include "process/child_process.hpp"
#include "process/shipped_data.hpp"
#include "process/signal_watcher.hpp"
#include "runtime/orchestrator.hpp"
#include "scenario/scenario.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "transport/run_session.hpp"

namespace pma {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using Outcome = runtime::Orchestrator::Outcome;

/// From the first SIGINT/SIGTERM to the last child stopped: every process stops within 2 s of SIGTERM.
constexpr auto kInterruptBudget = 1800ms;
/// Of it, the wind-down: STOP reaches the plant, which ends the run and publishes its summary, and the monitor
/// writes the run's files; the rest is for stopping the children one after the other.
constexpr auto kInterruptGrace = 1100ms;
/// After a failure, the wind-down for the failed run's record (the plant's summary and the monitor's files).
constexpr auto kFailureWindDown = 5s;
/// Each child's SIGTERM grace at the end of a run, SIGKILL after it.
constexpr auto kStopGrace = 5s;

struct RunOptions : RunScenarioOptions {
  std::string out = "out";
  bool plots = true;
  bool monitor = true;
  WebCliOptions web;
  int rt_priority = 0;  // 0: not asked for
  int plant_cpu = -1;
  int controller_cpu = -1;
  int spin_us = 0;
  std::string jitter_log;
};

/// The monitor child's "web: http://..." line (its address, with the port it picked), echoed for the user; waited
/// for at most 3 s (the monitor starts its server before it joins the domain).
void echo_web_address(const std::filesystem::path& monitor_log) {
  const auto deadline = Clock::now() + 3s;
  while (Clock::now() < deadline) {
    std::ifstream in(monitor_log);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("web: ", 0) == 0) {
        std::cerr << line << '\n';
        return;
      }
    }
    std::this_thread::sleep_for(50ms);
  }
  std::cerr << "web: the monitor printed no address within 3 s (see " << monitor_log.string() << ")\n";
}

/// The plant's and the controller's scheduling options, passed on as given.
std::vector<std::string> scheduling_args(int rt_priority, int cpu) {
  std::vector<std::string> args;
  if (rt_priority > 0) args.insert(args.end(), {"--rt-priority", std::to_string(rt_priority)});
  if (cpu >= 0) args.insert(args.end(), {"--cpu", std::to_string(cpu)});
  return args;
}

/// The shipped PMA experiment when no scenario is given: from the working folder, else from the data shipped with
/// the program (find_shipped); else the built-in defaults (the same sanity setup).
Scenario default_scenario() {
  if (const auto file = find_shipped("scenarios/03_pma_reference_1.yaml")) return load_scenario(*file);
  return load_scenario_text("name: 03_pma_reference_1\n", "03_pma_reference_1");
}

/// The children of one run in the order they are stopped: the plant first, so that its summary reaches the
/// monitor; then the controller; the monitor last. Thread-safe: the signal watcher kills them while the run's
/// thread waits or stops them.
class Children {
 public:
  /// Replaces the children (the orchestrator starts them again after a failed bring-up).
  void start(std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> children) {
    std::lock_guard lock(mutex_);
    children_ = std::move(children);
    reported_.clear();
  }

  std::vector<runtime::Orchestrator::Participant> participants() const {
    std::lock_guard lock(mutex_);
    std::vector<runtime::Orchestrator::Participant> p;
    for (const auto& [role, child] : children_) p.push_back({role, child->pid()});
    return p;
  }

  /// The first child that exited and was not reported yet, with its pid and how it ended.
  std::optional<net::ExitedParticipant> next_exit() {
    std::lock_guard lock(mutex_);
    for (const auto& [role, child] : children_) {
      if (reported_.count(role) == 0 && !child->running()) {
        reported_.insert(role);
        return net::ExitedParticipant(role, child->pid(), child->describe_exit());
      }
    }
    return std::nullopt;
  }

  ChildProcess* find(const std::string& role) {
    std::lock_guard lock(mutex_);
    for (const auto& [r, child] : children_) {
      if (r == role) return child.get();
    }
    return nullptr;
  }

  /// SIGKILL to every child at once (a second signal).
  void kill_all() {
    std::lock_guard lock(mutex_);
    for (const auto& [role, child] : children_) child->signal(SIGKILL);
  }

  /// SIGTERM to each in order, waiting for it to exit until `grace` passed or `hurry()` (the deadline a signal
  /// sets) came, then SIGKILL. Returns the roles that had to be killed.
  std::vector<std::string> stop_in_order(Clock::duration grace,
                                         const std::function<std::optional<Clock::time_point>()>& hurry) {
    std::vector<std::pair<std::string, ChildProcess*>> order;
    {
      std::lock_guard lock(mutex_);
      for (const auto& [role, child] : children_) order.emplace_back(role, child.get());
    }
    std::vector<std::string> killed;
    for (const auto& [role, child] : order) {
      child->signal(SIGTERM);
      const Clock::time_point normal = Clock::now() + grace;
      for (;;) {
        if (!child->running()) break;
        Clock::time_point until = normal;
        if (const auto h = hurry()) until = std::min(until, *h);
        if (Clock::now() >= until) {
          child->kill();
          killed.push_back(role);
          break;
        }
        std::this_thread::sleep_for(5ms);
      }
    }
    return killed;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> children_;
  std::set<std::string> reported_;  // exits already handed to the session
};

/// The children's logs: written into OUT/.<run>.logs-<pid>/ while the run lasts, then moved beside the run's
/// record, so that the logs of an earlier run are never deleted before a new one succeeded; whatever happens, they
/// end in a record (a failed one when nothing else claimed them).
class RunLogs {
 public:
  RunLogs(fs::path out, std::string run_id)
      : out_(std::move(out)),
        run_id_(std::move(run_id)),
        dir_(out_ / ("." + run_id_ + ".logs-" + std::to_string(::getpid()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~RunLogs() {
    if (kept_) return;
    try {
      keep_in(new_failed_dir(out_, run_id_, ::getpid()));
    } catch (const std::exception&) {
    }
  }
  RunLogs(const RunLogs&) = delete;
  RunLogs& operator=(const RunLogs&) = delete;

  [[nodiscard]] const fs::path& dir() const { return dir_; }

  /// Moves them into record/logs/, replacing the logs of an earlier run there; returns that folder.
  fs::path keep_in(const fs::path& record) {
    const fs::path logs = record / "logs";
    const fs::path earlier = record / (".logs.replaced-" + std::to_string(::getpid()));
    fs::create_directories(record);
    if (fs::exists(logs)) fs::rename(logs, earlier);
    fs::rename(dir_, logs);
    fs::remove_all(earlier);
    kept_ = true;
    return logs;
  }

 private:
  fs::path out_;
  std::string run_id_;
  fs::path dir_;
  bool kept_ = false;
};

/// The failed records of the run that exist now (to tell a new one from an earlier one of a reused pid).
std::set<fs::path> failed_records(const fs::path& out, const std::string& run_id) {
  std::set<fs::path> records;
  std::error_code ec;
  const std::string prefix = run_id + ".failed-";
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    if (entry.path().filename().string().rfind(prefix, 0) == 0) records.insert(entry.path());
  }
  return records;
}

/// Where this run's record is once every child stopped: the monitor's failed record when it made one in this run
/// (its recording, if a killed monitor left one, becomes one now), else OUT/<run>/ when the monitor placed this
/// run there (its summary.json is newer than `started`; without a monitor: when the run ran to its end), else
/// nothing.
std::optional<fs::path> record_of_run(const fs::path& out, const std::string& run_id, pid_t monitor,
                                      const std::set<fs::path>& earlier, fs::file_time_type started,
                                      const runtime::Orchestrator::Result& result) {
  if (monitor == 0) {
    if (result.outcome == Outcome::completed && completes_record(result.summary->status)) return out / run_id;
    return std::nullopt;
  }
  const fs::path recording = recording_dir(out, run_id, monitor);
  if (fs::exists(recording)) return place_record(recording, run_id, false);
  if (const auto failed = failed_record_of(out, run_id, monitor); failed && earlier.count(*failed) == 0) return failed;
  std::error_code ec;
  const auto written = fs::last_write_time(out / run_id / "summary.json", ec);
  if (!ec && written >= started) return out / run_id;
  return std::nullopt;
}

/// Who else serves a run: the plants and controllers heard on the domain, by participant id (their latest health).
class OtherServices {
 public:
  void heard(const net::HeardHealth& h) {
    if (h.role != "plant" && h.role != "controller") return;
    std::lock_guard lock(mutex_);
    heard_[h.participant] = h;
  }

  /// The refusal of run `run_id` when a plant or controller that is none of `children` serves it, else "".
  std::string refusal(const std::string& run_id, const std::vector<runtime::Orchestrator::Participant>& children) {
    std::lock_guard lock(mutex_);
    std::string others;
    for (const auto& [id, h] : heard_) {
      if (h.state == runtime::ParticipantState::stopping || !net::serves_run(h.serves, run_id)) continue;
      const bool child = std::any_of(children.begin(), children.end(), [&](const auto& c) { return c.pid == h.pid; });
      if (child) continue;
      others += fmt::format("{}{} {} (pid {}, serves '{}')", others.empty() ? "" : "; ", h.role, h.participant, h.pid,
                            h.serves);
    }
    if (others.empty()) return "";
    return "refused: already on the domain and serving this run too: " + others +
           "; two plants or controllers serving one run is unsafe: stop them, give them --run filters that exclude "
           "this run, use another domain, or start the run on them with `pma start`";
  }

 private:
  std::mutex mutex_;
  std::map<std::string, net::HeardHealth> heard_;
};

int run_episode_over_dds(const RunOptions& o) {
  const PreparedRun prepared = prepare_run(o);
  const Scenario& s = prepared.scenario;
  const std::string& run_id = prepared.run_id;
  const std::string& json = prepared.json;
  const bool realtime = prepared.realtime;

  // Declared first, destroyed last: the signal watcher (below) reaches them until it is gone.
  Children children;
  std::optional<net::RunSession> session;
  std::atomic<net::RunSession*> live_session{nullptr};
  std::atomic<Clock::rep> signalled_at{0};  // steady clock ticks of the first signal; 0: none
  SignalWatcher signals([&](int signal, int count) {
    if (count == 1) {
      signalled_at.store(Clock::now().time_since_epoch().count());
      std::cerr << fmt::format("run {}: {}: stopping the run (a second signal kills the participants at once)\n",
                               run_id, signal_name(signal));
      if (net::RunSession* live = live_session.load()) live->interrupt();
    } else {
      std::cerr << fmt::format("run {}: {} again: killing the participants\n", run_id, signal_name(signal));
      children.kill_all();
    }
  });
  const auto hurry = [&]() -> std::optional<Clock::time_point> {
    const Clock::rep at = signalled_at.load();
    if (at == 0) return std::nullopt;
    return Clock::time_point(Clock::duration(at)) + kInterruptBudget;
  };

  const fs::path out = o.out;
  RunLogs logs(out, run_id);
  const std::filesystem::path self = self_executable();
  std::vector<std::string> common{"--domain", std::to_string(o.dds.domain), "--transport", o.dds.transport, "--run",
                                  run_id};
  auto with = [&](std::string role, std::vector<std::string> extra) {
    std::vector<std::string> args{std::move(role)};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  // Own process groups: a Ctrl-C on the terminal reaches only this process, which stops them in order.
  const ChildOptions child_options{.own_process_group = true};
  net::RunParticipants participants;
  participants.start = [&] {
    std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> started;
    std::vector<std::string> plant_extra = scheduling_args(o.rt_priority, o.plant_cpu);
    if (o.spin_us > 0) plant_extra.insert(plant_extra.end(), {"--spin-us", std::to_string(o.spin_us)});
    if (!o.jitter_log.empty()) plant_extra.insert(plant_extra.end(), {"--jitter-log", o.jitter_log});
    started.emplace_back("plant", std::make_unique<ChildProcess>(self, with("plant", plant_extra),
                                                                 logs.dir() / "plant.log", child_options));
    started.emplace_back("controller", std::make_unique<ChildProcess>(
                                           self, with("controller", scheduling_args(o.rt_priority, o.controller_cpu)),
                                           logs.dir() / "controller.log", child_options));
    if (o.monitor) {
      std::vector<std::string> extra{"--out", o.out, "--no-status", "--ready-after-plant"};
      if (!o.plots) extra.emplace_back("--no-plots");
      if (o.web.enabled()) {
        extra.insert(extra.end(), {"--http", o.web.http});
        if (o.web.controls) extra.emplace_back("--http-controls");
      }
      started.emplace_back("monitor", std::make_unique<ChildProcess>(self, with("monitor", extra),
                                                                     logs.dir() / "monitor.log", child_options));
    }
    children.start(std::move(started));
    if (o.monitor && o.web.enabled()) echo_web_address(logs.dir() / "monitor.log");
    std::cerr << fmt::format("run {}: domain {}, transport {}, {} mode, {} steps; participants:", run_id, o.dds.domain,
                             o.dds.transport, o.mode, s.steps);
    const auto started_participants = children.participants();
    for (const auto& p : started_participants) std::cerr << ' ' << p.role << '=' << p.pid;
    std::cerr << "; logs in " << logs.dir().string() << '\n';
    return started_participants;
  };
  participants.exited = [&] { return children.next_exit(); };
  // Another plant or controller serving this run is heard while the children come up: refused before START.
  OtherServices others;
  participants.heard = [&](const net::HeardHealth& h) { others.heard(h); };
  participants.vet = [&](const std::string& id) { return others.refusal(id, children.participants()); };
  // Said when it happens, not once the run is wound down and its children stopped.
  participants.failed = [&](const runtime::Orchestrator::Result& failure) {
    if (failure.outcome == Outcome::interrupted) {
      std::cerr << fmt::format("run {}: STOP (interrupted) sent; waiting for the plant's summary and the files\n",
                               run_id);
      return;
    }
    std::cerr << "error: run " << run_id << ": " << failure.reason;
    ChildProcess* child = failure.outcome == Outcome::exited ? children.find(failure.participant) : nullptr;
    if (child != nullptr) {
      std::cerr << "; its log:\n" << child->log_tail();
    } else {
      std::cerr << '\n';
    }
    std::cerr << fmt::format("run {}: STOP sent; the others are stopped in order\n", run_id);
  };
  net::RunSessionOptions session_options;
  session_options.domain = o.dds.domain;
  session_options.transport = o.dds.parsed_transport();
  session_options.name = "pma-run";
  session_options.protocol = interactive_run_protocol();
  session.emplace(std::move(session_options), std::move(participants));
  live_session.store(&*session);
  if (signals.count() > 0) session->interrupt();  // a signal that came while the session was being made

  const auto timeout = prepared.timeout;
  std::vector<std::string> await_done;
  if (o.monitor) await_done.emplace_back("monitor");  // its files written
  const std::set<fs::path> earlier_failures = failed_records(out, run_id);
  const fs::file_time_type started = fs::file_time_type::clock::now();
  const auto result = session->run(
      net::episode_start(run_id, json, !realtime, o.time_scale, o.deadline, o.pace, o.monitor), timeout, await_done);

  const bool ok = result.outcome == Outcome::completed;
  const ChildProcess* monitor = children.find("monitor");
  const pid_t monitor_pid = monitor != nullptr ? monitor->pid() : 0;
  for (const std::string& role : children.stop_in_order(ok ? kStopGrace : 2s, hurry)) {
    std::cerr << "warning: run " << run_id << ": the " << role << " had to be killed\n";
  }
  const int signal = signals.first_signal();
  if (!result.started && !ok) {
    // Nothing was sent, so nothing was said yet.
    if (result.outcome == Outcome::interrupted) {
      std::cerr << fmt::format("run {}: interrupted by {} before START\n", run_id, signal_name(signal));
    } else {
      std::cerr << "error: run " << run_id << ": " << result.reason;
      ChildProcess* child = result.outcome == Outcome::exited ? children.find(result.participant) : nullptr;
      if (child != nullptr) {
        std::cerr << "; its log:\n" << child->log_tail();
      } else {
        std::cerr << '\n';
      }
    }
  }
  const std::optional<fs::path> record = record_of_run(out, run_id, monitor_pid, earlier_failures, started, result);
  const fs::path kept_logs = logs.keep_in(record ? *record : new_failed_dir(out, run_id, ::getpid()));
  const int code = exit_code_of(result, signal);
  const bool placed = record && *record == out / run_id;
  if (!ok) {
    std::cerr << fmt::format(
        "run {}: {}; exit status {}\n", run_id,
        result.outcome == Outcome::interrupted ? "interrupted by " + signal_name(signal) : "failed: " + result.reason,
        code);
  }
  if (!placed) std::cerr << "the record of this attempt: " << kept_logs.parent_path().string() << '\n';
  if (!result.summary) return code;

  print_run_summary(*result.summary, run_id, o.mode, realtime);
  if (placed && o.monitor) std::cerr << "outputs: " << kept_logs.parent_path().string() << '\n';
  return code;
}

}  // namespace

void add_run_scenario_options(CLI::App* cmd, RunScenarioOptions& o, const std::string& run_id_help) {
  cmd->add_option("scenario", o.scenario, "Scenario YAML (default: scenarios/03_pma_reference_1.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o.overrides, "Override a scenario key (as for simulate)");
  add_dds_options(cmd, o.dds, false);
  cmd->add_option("--mode", o.mode, "lockstep (bit-identical to simulate) or realtime (wall-clock period)")
      ->check(CLI::IsMember({"lockstep", "realtime"}))
      ->capture_default_str();
  cmd->add_option("--time-scale", o.time_scale, "Real time: step every h * time_scale seconds")
      ->check(cli::number_in(schema::Range::above(0)))
      ->capture_default_str();
  cmd->add_option("--deadline", o.deadline, "Real time: a command later than this fraction of the period is late")
      ->check(cli::number_in(schema::Range::closed(0.01, 1.0)))
      ->capture_default_str();
  cmd->add_option("--pace", o.pace, "Lockstep: at most this many steps per second (0: as fast as possible)")
      ->check(cli::number_in(schema::Range::at_least(0)))
      ->capture_default_str();
  cmd->add_option("--run-id", o.run_id, run_id_help);
  cmd->add_option("--timeout", o.timeout_s, "Seconds to wait for the run (default: 60 + twice its duration)")
      ->check(cli::number_in(schema::Range::above(0)));
}

PreparedRun prepare_run(const RunScenarioOptions& o, const std::string& default_id) {
  PreparedRun p;
  p.scenario = o.scenario.empty() ? default_scenario() : load_scenario(o.scenario, o.overrides);
  if (o.scenario.empty() && !o.overrides.empty()) throw ConfigError("--set needs a scenario file");
  const Scenario& s = p.scenario;
  p.run_id = !o.run_id.empty() ? o.run_id : !default_id.empty() ? default_id : s.name;
  net::validate_run_id(p.run_id);
  if (p.run_id.front() == '.') {
    throw ConfigError("run id: it names the output folder, so it must not start with '.', got '" + p.run_id + "'");
  }
  p.json = start_scenario_text(s);
  p.realtime = o.mode == "realtime";
  double expected_s = 0.0;
  if (p.realtime) expected_s = static_cast<double>(s.steps) * s.h * o.time_scale;
  if (o.pace > 0.0) expected_s = static_cast<double>(s.steps) / o.pace;
  const double timeout_s = o.timeout_s > 0.0 ? o.timeout_s : 60.0 + 2.0 * expected_s;
  p.timeout = std::chrono::duration_cast<runtime::Orchestrator::Duration>(std::chrono::duration<double>(timeout_s));
  return p;
}

runtime::Orchestrator::Options interactive_run_protocol() {
  runtime::Orchestrator::Options protocol;
  protocol.interrupt_grace = kInterruptGrace;
  protocol.stop_on_interrupt = true;
  protocol.wind_down = kFailureWindDown;
  return protocol;
}

int exit_code_of(const runtime::Orchestrator::Result& result, int signal) {
  switch (result.outcome) {
    case Outcome::completed: return exit_code::of_status(result.summary->status);
    case Outcome::interrupted: return exit_code::interrupted_by(signal != 0 ? signal : SIGTERM);
    case Outcome::exited: return exit_code::kParticipantDied;
    case Outcome::not_ready:
    case Outcome::no_summary:
    case Outcome::not_done: return exit_code::kTimeout;
    // Refused before START (another service serves the run): nothing ran.
    case Outcome::start_refused: return result.started ? exit_code::kError : exit_code::kUsage;
  }
  return exit_code::kError;
}

void print_run_summary(const runtime::RunSummary& r, const std::string& run_id, const std::string& mode,
                       bool realtime) {
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12} {:>12} {:>12} {:>10} {:>10}  {}\n", "run", "mode", "steps",
                           "ISE", "final error", "max error", "steps/s", "p99 [us]", "status");
  const double wall = r.wall_time_s > 0 ? r.wall_time_s : 1e-9;
  std::cout << fmt::format("{:<28} {:<10} {:>8} {:>12.4e} {:>12.4e} {:>12.4e} {:>10.0f} {:>10.1f}  {}\n", run_id, mode,
                           r.steps, r.metrics.ise, r.metrics.final_error, r.metrics.max_error,
                           static_cast<double>(r.steps) / wall, r.period.p99, runtime::to_string(r.status));
  if (realtime) {
    std::cout << fmt::format(
        "loop period mean {:.1f} us p99 {:.1f} max {:.1f}; jitter mean {:.1f} p99 {:.1f} max {:.1f}; "
        "controller exec mean {:.1f} us p99 {:.1f}; late {} missing {}\n",
        r.period.mean, r.period.p99, r.period.max, r.jitter.mean, r.jitter.p99, r.jitter.max, r.exec.mean, r.exec.p99,
        r.late_commands, r.missing_commands);
    std::cout << fmt::format("steps by policy: {} commanded, {} held, {} safe\n", r.commanded_steps, r.held_steps,
                             r.safe_steps);
    std::cout << fmt::format("scheduling: plant {}; controller {}\n", r.plant_scheduling,
                             r.controller_scheduling.empty() ? "not stated" : r.controller_scheduling);
  }
  if (r.rejected_samples > 0 || r.degraded_steps > 0 || r.clipped_commands > 0 || r.handovers > 0) {
    const runtime::RejectedCommands& x = r.rejected;
    std::cout << fmt::format(
        "safety: {} degraded steps, {} clipped, {} handovers; rejected commands: {} unauthorised, {} not finite, {} "
        "wrong dimension, {} beyond u_max, {} duplicate, {} old step, {} future step, {} unknown run\n",
        r.degraded_steps, r.clipped_commands, r.handovers, x.unauthorised, x.not_finite, x.wrong_dimension,
        x.beyond_u_max, x.duplicate, x.old_step, x.future_step, x.unknown_run);
  }
  if (!r.message.empty()) std::cout << "message: " << r.message << '\n';
}

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run one episode over DDS: start the plant, controller and monitor participants as child processes, wait "
      "for the run, stop them, print the result. With no scenario: the paper's PMA experiment.");
  add_run_scenario_options(cmd, *o, "Run id (default: the scenario's name); names the output folder");
  cmd->add_option("--rt-priority", o->rt_priority,
                  "The plant's and the controller's threads under SCHED_FIFO at this priority "
                  "(1..99) with locked memory (a warning and normal scheduling when the system refuses)")
      ->type_name("N")
      ->check(cli::integer_in(schema::Range::closed(1, 99)));
  cmd->add_option("--plant-cpu", o->plant_cpu, "Pin the plant's threads to this CPU")
      ->type_name("CPU")
      ->check(cli::integer_in(schema::Range::closed(0, kMaxCpu)));
  cmd->add_option("--controller-cpu", o->controller_cpu, "Pin the controller's threads to this CPU")
      ->type_name("CPU")
      ->check(cli::integer_in(schema::Range::closed(0, kMaxCpu)));
  cmd->add_option("--spin-us", o->spin_us,
                  "Real time: the plant waits busy for this many microseconds before each tick")
      ->type_name("US")
      ->check(cli::integer_in(schema::Range::closed(0, kMaxSpinUs)));
  cmd->add_option("--jitter-log", o->jitter_log,
                  "Real time: the plant writes the run's tick jitter (one tick a line, us) to this file")
      ->type_name("FILE");
  cmd->add_option("--out,-o", o->out, "Output folder (the monitor writes OUT/<run id>/)")->capture_default_str();
  cmd->add_flag("!--no-plots", o->plots, "Skip the PNG plots");
  cmd->add_flag("!--no-monitor", o->monitor, "Do not start a monitor (no files; the summary is still printed)");
  add_web_options(cmd, o->web, true);
  cmd->footer(std::string(exit_code::kTable));
  cmd->callback([o] {
    if (o->web.enabled() && !o->monitor)
      throw CLI::ValidationError("--http", "the web view is the monitor's: drop --no-monitor");
    if (o->monitor) cli::require_output_folder("--out", o->out);
    const int code = run_episode_over_dds(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
