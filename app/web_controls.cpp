#include "app/web_controls.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <limits>
#include <set>
#include <thread>

#include "app/disturb_command.hpp"
#include "config/config_error.hpp"
#include "disturb/node/injector.hpp"
#include "idl/pmaPubSubTypes.h"
#include "process/unique_id.hpp"
#include "transport/dds_node.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

using namespace std::chrono_literals;

/// The longest wait of a control for the run's participants to answer.
constexpr auto kControlTimeout = 5s;

/// The keys of a disturbance request: the scenario's `disturbances` keys, as `pma disturb` takes them.
const std::set<std::string>& disturbance_keys() {
  static const std::set<std::string> keys{
      "profile",     "window",       "window_mode", "axes",   "initial",      "increment", "semantics", "amplitude",
      "width_steps", "period_steps", "slope",       "offset", "frequency_hz", "phase",     "stddev",    "seed"};
  return keys;
}

YAML::Node to_yaml(const nlohmann::json& j) {
  if (j.is_array()) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& v : j) n.push_back(to_yaml(v));
    return n;
  }
  if (j.is_string()) return YAML::Node(j.get<std::string>());
  if (j.is_boolean()) return YAML::Node(j.get<bool>());
  if (j.is_number_integer()) return YAML::Node(j.get<long long>());
  if (j.is_number()) return YAML::Node(j.get<double>());
  throw web::ControlRejected("disturbance: expected numbers, strings or lists, got " + j.dump());
}

}  // namespace

web::WebControls make_web_controls(const DdsCliOptions& dds, std::shared_ptr<const web::LiveRuns> live) {
  web::WebControls c;
  c.disturb = [dds](const std::string& run, const nlohmann::json& request) {
    YAML::Node entry(YAML::NodeType::Map);
    for (const auto& [key, value] : request.items()) {
      if (disturbance_keys().count(key) == 0) throw web::ControlRejected("disturbance: unknown key '" + key + "'");
      entry[key] = to_yaml(value);
    }
    YAML::Node entries(YAML::NodeType::Sequence);
    entries.push_back(entry);
    InjectorOptions io;
    io.domain = dds.domain;
    io.transport = dds.parsed_transport();
    io.run_id = run;
    io.timeout = kControlTimeout;
    std::vector<InjectionResult> results;
    try {
      results = inject_disturbances(io, entries, "web request");
    } catch (const ConfigError& ex) {
      throw web::ControlRejected(ex.what());
    }
    const InjectionResult& r = results.at(0);
    const std::string text =
        fmt::format("injection {} ({}, steps {}..{})", r.injection_id, r.profile, r.first_step, r.last_step);
    if (!r.accepted) throw web::ControlRejected(text + " rejected by the plant: " + r.reason);
    return text + " accepted";
  };
  c.gains = [dds](const std::string& run, const nlohmann::json& request) {
    std::vector<std::vector<double>> sets;
    long long from_step = -1;
    try {
      if (request.contains("gains")) sets.push_back(request.at("gains").get<std::vector<double>>());
      if (request.contains("axis_gains")) {
        for (const auto& g : request.at("axis_gains")) sets.push_back(g.get<std::vector<double>>());
      }
      if (request.contains("from_step")) from_step = request.at("from_step").get<long long>();
    } catch (const nlohmann::json::exception&) {
      throw web::ControlRejected(
          "gains: expected {\"gains\": [kp, ki, k_alpha, k_beta]} or \"axis_gains\": [[...], ...]");
    }
    GainsAnswer answer;
    try {
      // Random, as pma gains's: several monitors' pages may ask the same controller.
      answer = request_gains(dds, run, sets, from_step, kControlTimeout, static_cast<std::uint32_t>(random_id64()));
    } catch (const ConfigError& ex) {
      throw web::ControlRejected(ex.what());
    }
    if (!answer.accepted) {
      throw web::ControlRejected(fmt::format("gains request {} refused: {}", answer.request_id, answer.reason));
    }
    return fmt::format("gains request {} accepted: applied from step {}", answer.request_id, answer.applied_from_step);
  };
  c.stop = [dds, live](const std::string& run) {
    net::DdsNode node(dds.domain, "pma-web-stop", dds.parsed_transport());
    auto& writer = node.make_writer(net::topics::kEpisode);
    if (!writer.matches().wait_for(1, std::chrono::duration_cast<std::chrono::milliseconds>(kControlTimeout))) {
      throw std::runtime_error("no plant on domain " + std::to_string(dds.domain));
    }
    msg::EpisodeControl stop = net::episode_start(run, "");
    stop.command(msg::EPISODE_STOP);
    stop.stop_status(msg::RUN_STOPPED);
    if (!writer.write(stop)) throw std::runtime_error("the STOP could not be written");
    // The writer stays until the run's record ends (the plant's summary reached this monitor), at most the timeout.
    const auto deadline = std::chrono::steady_clock::now() + kControlTimeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto v = live->view(run, std::numeric_limits<std::int64_t>::max());
      if (!v || !v->row.live) return "STOP sent: the run ended (" + (v ? v->row.status : std::string("?")) + ")";
      std::this_thread::sleep_for(50ms);
    }
    return std::string("STOP sent; the run has not ended yet");
  };
  return c;
}

}  // namespace pma
