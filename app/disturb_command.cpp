#include "app/disturb_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <condition_variable>
#include <iostream>
#include <mutex>
#include <optional>

#include "app/dds_options.hpp"
#include "app/exit_codes.hpp"
#include "config/config_error.hpp"
#include "disturb/node/injector.hpp"
#include "idl/pmaPubSubTypes.h"
#include "process/unique_id.hpp"
#include "scenario/scenario.hpp"
#include "transport/dds_node.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;

struct DisturbOptions {
  DdsCliOptions dds;
  std::string run;
  std::string schedule;
  std::string profile;
  std::string window;
  std::string window_mode;
  std::vector<int> axes;
  std::map<std::string, std::string> params;  // flag -> YAML key value, only those given
  int timeout_ms = 10000;
};

YAML::Node window_node(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw ConfigError("--window " + text + ": expected T_ALPHA:T_BETA, e.g. 1.74:1.81");
  YAML::Node w(YAML::NodeType::Sequence);
  w.push_back(YAML::Load(text.substr(0, colon)));
  w.push_back(YAML::Load(text.substr(colon + 1)));
  return w;
}

int run_disturb(const DisturbOptions& o) {
  YAML::Node entries;
  std::string label;
  if (!o.schedule.empty()) {
    ConfigSource source;
    YAML::Node root = load_yaml_with_overrides(o.schedule, {}, source);
    entries = root["disturbances"];
    label = o.schedule;
    if (!entries.IsSequence()) throw ConfigError(o.schedule + ": disturbances: expected a list of disturbances");
  } else {
    if (o.profile.empty() || o.window.empty()) {
      throw ConfigError("command line: expected --profile and --window (or --schedule FILE)");
    }
    YAML::Node e(YAML::NodeType::Map);
    e["profile"] = o.profile;
    e["window"] = window_node(o.window);
    if (!o.window_mode.empty()) e["window_mode"] = o.window_mode;
    if (!o.axes.empty()) e["axes"] = o.axes;
    for (const auto& [key, value] : o.params) e[key] = YAML::Load(value);
    entries.push_back(e);
    label = "command line";
  }
  net::watch_for_shutdown();
  InjectorOptions io;
  io.domain = o.dds.domain;
  io.transport = o.dds.parsed_transport();
  io.run_id = o.run;
  io.timeout = std::chrono::milliseconds(o.timeout_ms);
  std::vector<InjectionResult> results;
  try {
    results = inject_disturbances(io, entries, label);
  } catch (const InjectionInterrupted&) {
    std::cerr << "disturb: interrupted before every injection was acknowledged\n";
    return exit_code::interrupted_by(net::shutdown_signal());
  }
  bool all = true;
  for (const InjectionResult& r : results) {
    std::cout << fmt::format("injection {} ({}, steps {}..{}): {}{}\n", r.injection_id, r.profile, r.first_step,
                             r.last_step, r.accepted ? "accepted" : "REJECTED by the plant: ", r.reason);
    all = all && r.accepted;
  }
  return all ? 0 : 1;
}

struct GainsOptions {
  DdsCliOptions dds;
  std::string run;
  std::vector<double> gains;            // kp ki k_alpha k_beta, for all axes
  std::vector<std::string> axis_gains;  // "kp,ki,k_alpha,k_beta" per axis
  long long from_step = -1;
  int timeout_ms = 10000;
};

int run_gains(const GainsOptions& o) {
  std::vector<std::vector<double>> sets;
  if (!o.gains.empty()) {
    if (o.gains.size() != 4) throw ConfigError("--gains: expected 4 numbers kp ki k_alpha k_beta");
    sets.push_back(o.gains);
  }
  for (const std::string& text : o.axis_gains) {
    std::vector<double> g;
    std::stringstream in(text);
    for (std::string cell; std::getline(in, cell, ',');) {
      try {
        g.push_back(std::stod(cell));
      } catch (const std::exception&) {
        throw ConfigError("--axis-gains " + text + ": expected numbers, got '" + cell + "'");
      }
    }
    if (g.size() != 4) throw ConfigError("--axis-gains " + text + ": expected 4 numbers kp ki k_alpha k_beta");
    sets.push_back(std::move(g));
  }
  if (sets.empty() || sets.size() > net::kMaxDim) {
    throw ConfigError("command line: expected --gains KP KI KA KB or 1 to 16 --axis-gains");
  }
  net::watch_for_shutdown();
  GainsAnswer answer;
  try {
    // Random, not the pid: in containers every `pma gains` may be PID 1.
    answer = request_gains(o.dds, o.run, sets, o.from_step, std::chrono::milliseconds(o.timeout_ms),
                           static_cast<std::uint32_t>(random_id64()));
  } catch (const GainsInterrupted&) {
    std::cerr << "gains: interrupted before the controller answered\n";
    return exit_code::interrupted_by(net::shutdown_signal());
  }
  if (answer.accepted) {
    std::cout << "gains request " << answer.request_id << " accepted: applied from step " << answer.applied_from_step
              << '\n';
    return 0;
  }
  std::cout << "gains request " << answer.request_id << " REFUSED: " << answer.reason << '\n';
  return 1;
}

}  // namespace

GainsAnswer request_gains(const DdsCliOptions& dds, const std::string& run,
                          const std::vector<std::vector<double>>& sets, long long from_step,
                          std::chrono::milliseconds timeout, std::uint32_t request_id) {
  net::validate_run_id(run);
  if (sets.empty() || sets.size() > net::kMaxDim) throw ConfigError("gains: expected 1 to 16 sets of 4 numbers");
  msg::GainsUpdate update;
  update.run_id(run);
  update.request_id(request_id);
  update.apply_from_step(from_step);
  for (const std::vector<double>& g : sets) {
    if (g.size() != 4) throw ConfigError("gains: expected 4 numbers kp ki k_alpha k_beta per set");
    msg::PmaGainSet set;
    set.kp(g[0]);
    set.ki(g[1]);
    set.k_alpha(g[2]);
    set.k_beta(g[3]);
    update.gains().push_back(set);
  }

  // Declared before the node, so they outlive its callbacks.
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<msg::GainsAck> ack;
  net::DdsNode node(dds.domain, "pma-gains", dds.parsed_transport());
  auto& writer = node.make_writer(net::topics::kGains);
  node.make_reader(net::topics::kGainsAck, [&](const msg::GainsAck& a) {
    if (a.run_id().to_string() != run || a.request_id() != update.request_id()) {
      return;
    }
    std::lock_guard lock(mutex);
    ack = a;
    changed.notify_all();
  });
  // Both waits in short slices: a stop request (SIGTERM) ends them at once.
  const auto until = std::chrono::steady_clock::now() + timeout;
  const auto interrupted = [] {
    if (net::shutdown_requested()) throw GainsInterrupted("interrupted");
    return false;
  };
  while (!writer.matches().wait_for(1, 20ms)) {
    if (interrupted() || std::chrono::steady_clock::now() >= until) {
      throw std::runtime_error("no controller on domain " + std::to_string(dds.domain));
    }
  }
  if (!writer.write(update)) throw std::runtime_error("the gains update could not be written");
  std::unique_lock lock(mutex);
  const auto answered = [&] {
    while (!ack.has_value()) {
      const auto now = std::chrono::steady_clock::now();
      if (interrupted() || now >= until) return false;
      changed.wait_for(lock, std::min<std::chrono::steady_clock::duration>(until - now, 20ms));
    }
    return true;
  };
  if (!answered()) {
    throw std::runtime_error("no controller of run '" + run + "' acknowledged within " +
                             std::to_string(timeout.count()) + " ms");
  }
  return {update.request_id(), ack->accepted(), ack->applied_from_step(), ack->reason().to_string()};
}

void add_disturb_command(CLI::App& app) {
  auto o = std::make_shared<DisturbOptions>();
  CLI::App* cmd = app.add_subcommand(
      "disturb",
      "Inject a disturbance into a running run: the profile is validated and turned into per-step values here, "
      "then applied by the plant at exactly those steps. Keys are the scenario's `disturbances` keys.");
  add_dds_options(cmd, o->dds, false);
  cmd->add_option("--run", o->run, "The run to disturb")->required();
  cmd->add_option("--schedule", o->schedule, "YAML file with a `disturbances:` list (scenario schema)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--profile", o->profile, "linear | log | step | pulse | ramp | sinusoid | noise | values");
  cmd->add_option("--window", o->window, "T_ALPHA:T_BETA in seconds, e.g. 1.74:1.81");
  cmd->add_option("--window-mode", o->window_mode, "strict (t_a < t_k < t_b, default) | inclusive");
  cmd->add_option("--axes", o->axes, "Axes to disturb (default: all)")->delimiter(',');
  for (const char* key : {"initial", "increment", "semantics", "amplitude", "width_steps", "period_steps", "slope",
                          "offset", "frequency_hz", "phase", "stddev", "seed", "path"}) {
    std::string flag = std::string("--") + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    cmd->add_option_function<std::string>(
        flag, [o, key](const std::string& v) { o->params[key] = v; }, std::string("Profile key `") + key + "`");
  }
  cmd->add_option("--timeout-ms", o->timeout_ms, "Longest wait for the run and the plant's answer")
      ->capture_default_str();
  cmd->callback([o] {
    const int code = run_disturb(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

void add_gains_command(CLI::App& app) {
  auto o = std::make_shared<GainsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "gains", "Send new PMA gains to the live controller of a run: validated, acknowledged, applied from a step.");
  add_dds_options(cmd, o->dds, false);
  cmd->add_option("--run", o->run, "The run")->required();
  cmd->add_option("--gains", o->gains, "KP KI K_ALPHA K_BETA for every axis")->expected(4);
  cmd->add_option("--axis-gains", o->axis_gains, "kp,ki,k_alpha,k_beta for one axis; repeat once per axis");
  cmd->add_option("--from-step", o->from_step, "First step to use them (default: the next step)");
  cmd->add_option("--timeout-ms", o->timeout_ms, "Longest wait for the controller's answer")->capture_default_str();
  cmd->callback([o] {
    const int code = run_gains(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace pma
