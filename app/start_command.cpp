#include "app/start_command.hpp"

#include <fmt/format.h>

#include <csignal>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/exit_codes.hpp"
#include "app/run_command.hpp"
#include "process/child_process.hpp"
#include "process/unique_id.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"
#include "transport/run_session.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using Outcome = runtime::Orchestrator::Outcome;
using Participant = runtime::Orchestrator::Participant;

struct StartOptions : RunScenarioOptions {
  double discovery_s = 2.0;
};

/// The run cannot be started on what is on the domain: the message says what was heard.
struct Refused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The services heard on the domain, by participant id (their latest health), and those of them that left.
class Services {
 public:
  void heard(const net::HeardHealth& h) {
    std::lock_guard lock(mutex_);
    heard_[h.participant] = h;
  }

  std::map<std::string, net::HeardHealth> snapshot() const {
    std::lock_guard lock(mutex_);
    return heard_;
  }

  /// The first of `chosen` that reported stopping since it was chosen (each once): it left the domain.
  std::optional<net::ExitedParticipant> next_gone(const std::vector<Participant>& chosen) {
    std::lock_guard lock(mutex_);
    for (const Participant& p : chosen) {
      const auto it = heard_.find(p.participant);
      if (it == heard_.end() || it->second.state != runtime::ParticipantState::stopping) continue;
      if (!gone_.insert(p.participant).second) continue;
      return net::ExitedParticipant(p.role, p.pid, "left the domain (" + p.participant + " reported stopping)");
    }
    return std::nullopt;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, net::HeardHealth> heard_;
  std::set<std::string> gone_;
};

std::string describe(const net::HeardHealth& h) {
  return fmt::format("{} (pid {}, {}, serves '{}')", h.participant, h.pid, runtime::to_string(h.state), h.serves);
}

/// The participants of run `run_id` among the services heard; throws Refused when they cannot serve it.
std::vector<Participant> choose(const std::map<std::string, net::HeardHealth>& heard, const std::string& run_id,
                                int domain, double discovery_s) {
  std::map<std::string, std::vector<const net::HeardHealth*>> serving;  // by role
  std::string everyone;
  for (const auto& [id, h] : heard) {
    everyone += (everyone.empty() ? "" : "; ") + h.role + " " + describe(h);
    if (h.state == runtime::ParticipantState::stopping || !net::serves_run(h.serves, run_id)) continue;
    serving[h.role].push_back(&h);
  }
  const std::string seen =
      everyone.empty() ? "heard no service" : "heard " + std::to_string(heard.size()) + ": " + everyone;
  const std::string where = fmt::format("on domain {} within {} s", domain, discovery_s);
  for (const char* role : {"plant", "controller"}) {
    if (serving[role].empty()) {
      throw Refused(fmt::format("run {}: no {} {} serves this run ({})", run_id, role, where, seen));
    }
  }
  if (serving["plant"].size() > 1) {
    std::string plants;
    for (const net::HeardHealth* h : serving["plant"]) plants += (plants.empty() ? "" : "; ") + describe(*h);
    throw Refused(fmt::format(
        "run {}: {} plants {} serve this run, which is unsafe: {} (host: not stated; a participant id ends with its "
        "DDS GUID prefix); stop one, or give them --run filters that tell their runs apart",
        run_id, serving["plant"].size(), where, plants));
  }
  std::vector<Participant> chosen;
  for (const char* role : {"plant", "controller", "monitor"}) {
    if (serving[role].empty()) continue;
    const net::HeardHealth& h = *serving[role].front();
    if (serving[role].size() > 1) {
      std::cerr << fmt::format("run {}: {} {}s serve this run; its claims decide which one the plant takes\n", run_id,
                               serving[role].size(), role);
    }
    chosen.emplace_back(role, h.pid, h.participant);
  }
  return chosen;
}

/// "<scenario>-<8 random hex digits>": a service serves a run id once (a START of a finished run is ignored), so
/// every start gets a new one unless --run-id says otherwise.
std::string fresh_run_id(const RunScenarioOptions& o) {
  const PreparedRun named = prepare_run(o);
  return named.run_id.substr(0, 55) + "-" + random_id_hex().substr(0, 8);
}

int start_on_services(const StartOptions& o) {
  net::watch_for_shutdown();
  const PreparedRun prepared = prepare_run(o, o.run_id.empty() ? fresh_run_id(o) : "");
  const std::string& run_id = prepared.run_id;

  Services services;
  std::vector<Participant> chosen;
  net::RunParticipants participants;
  participants.heard = [&](const net::HeardHealth& h) { services.heard(h); };
  participants.start = [&] { return chosen; };  // chosen before the run, from what the session heard
  participants.exited = [&] { return services.next_gone(chosen); };
  participants.failed = [&](const runtime::Orchestrator::Result& failure) {
    if (failure.outcome == Outcome::interrupted) {
      std::cerr << fmt::format("run {}: STOP (interrupted) sent; waiting for the plant's summary\n", run_id);
      return;
    }
    std::cerr << "error: run " << run_id << ": " << failure.reason << '\n';
    std::cerr << fmt::format("run {}: STOP sent\n", run_id);
  };

  net::RunSessionOptions session_options;
  session_options.domain = o.dds.domain;
  session_options.transport = o.dds.parsed_transport();
  session_options.name = "pma-start";
  session_options.protocol = interactive_run_protocol();  // as pma run's
  net::RunSession session(std::move(session_options), std::move(participants));

  // Listens the whole window: a second plant serving the run must be heard before START, not after.
  const auto until =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.discovery_s));
  while (Clock::now() < until && !net::shutdown_requested()) std::this_thread::sleep_for(20ms);
  if (net::shutdown_requested()) {
    const int signal = net::shutdown_signal();
    std::cerr << fmt::format("run {}: interrupted by {} before START\n", run_id, signal_name(signal));
    return exit_code::interrupted_by(signal != 0 ? signal : SIGTERM);
  }
  try {
    chosen = choose(services.snapshot(), run_id, o.dds.domain, o.discovery_s);
  } catch (const Refused& refused) {
    std::cerr << "error: " << refused.what() << '\n';
    return exit_code::kUsage;
  }
  const bool with_monitor =
      std::any_of(chosen.begin(), chosen.end(), [](const Participant& p) { return p.role == "monitor"; });
  std::cerr << fmt::format("run {}: domain {}, {} mode, {} steps; services:", run_id, o.dds.domain, o.mode,
                           prepared.scenario.steps);
  for (const Participant& p : chosen) std::cerr << ' ' << p.role << '=' << p.participant << " (pid " << p.pid << ')';
  std::cerr << '\n';
  std::vector<std::string> await_done;
  if (with_monitor) await_done.emplace_back("monitor");  // its files written
  const auto result = session.run(
      net::episode_start(run_id, prepared.json, !prepared.realtime, o.time_scale, o.deadline, o.pace, with_monitor),
      prepared.timeout, await_done);
  const int signal = net::shutdown_signal();
  const bool ok = result.outcome == Outcome::completed;
  if (!result.started && !ok) {
    if (result.outcome == Outcome::interrupted) {
      std::cerr << fmt::format("run {}: interrupted by {} before START\n", run_id, signal_name(signal));
    } else {
      std::cerr << "error: run " << run_id << ": " << result.reason << '\n';
    }
  }
  const int code = exit_code_of(result, signal);
  if (!ok) {
    std::cerr << fmt::format(
        "run {}: {}; exit status {}\n", run_id,
        result.outcome == Outcome::interrupted ? "interrupted by " + signal_name(signal) : "failed: " + result.reason,
        code);
  }
  if (result.summary) print_run_summary(*result.summary, run_id, o.mode, prepared.realtime);
  return code;
}

}  // namespace

void add_start_command(CLI::App& app) {
  auto o = std::make_shared<StartOptions>();
  CLI::App* cmd = app.add_subcommand(
      "start",
      "Run one episode on the services already on the domain (pma plant, pma controller, pma monitor, here or on "
      "other machines): find them, publish START, wait for the plant's summary, print the result as `pma run` does. "
      "Refused (exit 2) when no plant or no controller serves the run id, or two plants do.");
  add_run_scenario_options(cmd, *o,
                           "Run id (default: the scenario's name and 8 random hexadecimal digits: a service serves a "
                           "run id once); the monitor's output folder");
  cmd->add_option("--discovery", o->discovery_s,
                  "Seconds to listen for the services' health before choosing them (the whole window: a second plant "
                  "must be heard before START)")
      ->check(cli::number_in(schema::Range::closed(0.1, 600)))
      ->capture_default_str();
  cmd->footer(std::string(exit_code::kTable));
  cmd->callback([o] {
    const int code = start_on_services(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
