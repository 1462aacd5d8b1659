#include "disturb/node/injector.hpp"

#include <spdlog/spdlog.h>
#include <algorithm>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "idl/pmaPubSubTypes.h"
#include "process/unique_id.hpp"
#include "scenario/scenario.hpp"
#include "transport/dds_node.hpp"
#include "transport/health.hpp"
#include "transport/messages.hpp"

namespace pma {
namespace {

/// A wait of the injector: `pred` under `lock`, for up to `timeout`, in short slices so that a stop request
/// (SIGTERM) ends it at once (InjectionInterrupted).
template <class Pred>
bool wait_unless_stopped(std::unique_lock<std::mutex>& lock, std::condition_variable& changed,
                         std::chrono::milliseconds timeout, Pred pred) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (net::shutdown_requested()) throw InjectionInterrupted("interrupted");
    const auto now = std::chrono::steady_clock::now();
    if (now >= until) return false;
    changed.wait_for(lock, std::min<std::chrono::steady_clock::duration>(until - now, std::chrono::milliseconds(20)));
  }
  return true;
}

template <class Matches>
void wait_match_unless_stopped(Matches& matches, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!matches.wait_for(1, std::chrono::milliseconds(20))) {
    if (net::shutdown_requested()) throw InjectionInterrupted("interrupted");
    if (std::chrono::steady_clock::now() >= until) return;
  }
}

}  // namespace

std::vector<InjectionResult> inject_disturbances(const InjectorOptions& o, const YAML::Node& entries,
                                                 const std::string& label) {
  net::validate_run_id(o.run_id);
  if (!entries.IsSequence() || entries.size() == 0) {
    throw ConfigError(label + ": expected a non-empty list of disturbances");
  }
  net::watch_for_shutdown();
  net::DdsNode node(o.domain, "pma-disturb", o.transport);
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<std::string> scenario_json;
  std::int64_t current_step = -1;
  std::map<std::uint32_t, msg::DisturbanceAck> acks;

  auto& writer = node.make_writer(net::topics::kDisturbance);
  auto& episode_reader = node.make_reader(net::topics::kEpisode, [&](const msg::EpisodeControl& e) {
    if (e.run_id().to_string() != o.run_id) return;
    std::lock_guard lock(mutex);
    if (e.command() == msg::EPISODE_START) {
      scenario_json = e.scenario_json();
    }
    changed.notify_all();
  });
  auto& state_reader = node.make_reader(net::topics::kState, [&](const msg::PlantState& s) {
    if (s.run_id().to_string() != o.run_id) return;
    std::lock_guard lock(mutex);
    current_step = std::max(current_step, static_cast<std::int64_t>(s.step()));
    changed.notify_all();
  });
  node.make_reader(net::topics::kDisturbanceAck, [&](const msg::DisturbanceAck& a) {
    if (a.run_id().to_string() != o.run_id) return;
    std::lock_guard lock(mutex);
    acks[a.injection_id()] = a;
    changed.notify_all();
  });

  std::unique_lock lock(mutex);
  if (!wait_unless_stopped(lock, changed, o.timeout, [&] { return scenario_json.has_value(); })) {
    throw std::runtime_error("run '" + o.run_id + "' was not found on domain " + std::to_string(o.domain) + " within " +
                             std::to_string(o.timeout.count()) + " ms (" +
                             std::to_string(episode_reader.matches().count()) + " episode publishers matched)");
  }
  const Scenario s = load_start_scenario(*scenario_json, o.run_id);
  lock.unlock();
  // Judge "in the past" against the run's latest state: wait for the plant to hear us, then for its state history
  // (TRANSIENT_LOCAL delivers it right after the match; a run that has not stepped yet has none).
  wait_match_unless_stopped(writer.matches(), o.timeout);
  wait_match_unless_stopped(state_reader.matches(), o.timeout);
  lock.lock();
  if (wait_unless_stopped(lock, changed,
                          std::min<std::chrono::milliseconds>(o.timeout, std::chrono::milliseconds(3000)),
                          [&] { return current_step >= 0; })) {
    changed.wait_for(lock, std::chrono::milliseconds(100), [] { return false; });  // the rest of the history burst
  }
  lock.unlock();

  // Validate every entry before injecting any.
  ConfigSource source;
  source.file = label;
  auto shared = std::make_shared<const ConfigSource>(source);
  std::vector<DisturbanceSpec> specs;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    ConfigMap m(entries[i], "disturbances." + std::to_string(i), shared);
    specs.push_back(read_disturbance(m, s.dim(), s.h));
  }

  std::vector<InjectionResult> results;
  // Random, not the pid: injectors in containers are all PID 1. The low 16 bits number this call's entries.
  const auto base_id = static_cast<std::uint32_t>(random_id64() >> 48) << 16;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const DisturbanceEvent event = to_event(specs[i], s.h);
    InjectionResult r;
    r.injection_id = base_id + static_cast<std::uint32_t>(i);
    r.profile = std::string(profile_name(specs[i].profile));
    r.first_step = event.window.first;
    r.last_step = event.window.last;
    lock.lock();
    const std::int64_t now = current_step;
    lock.unlock();
    if (event.window.first <= now) {
      throw ConfigError(label + ": disturbances." + std::to_string(i) +
                        ".window: expected a window in the future: it starts at step " +
                        std::to_string(event.window.first) + " (t = " + std::to_string(specs[i].t_alpha) +
                        ") but the run is already at step " + std::to_string(now));
    }
    if (event.window.first > s.steps) {
      throw ConfigError(label + ": disturbances." + std::to_string(i) +
                        ".window: expected a window before the run's end at step " + std::to_string(s.steps) +
                        ", it starts at step " + std::to_string(event.window.first));
    }
    DisturbanceSchedule one(s.dim(), s.h);
    one.add(event);
    msg::DisturbanceInjection inj;
    inj.run_id(o.run_id);
    inj.injection_id(r.injection_id);
    inj.profile(net::bounded(r.profile, 32));
    inj.t_alpha(specs[i].t_alpha);
    inj.t_beta(specs[i].t_beta);
    inj.first_step(event.window.first);
    inj.last_step(event.window.last);
    inj.dim(static_cast<std::uint32_t>(s.dim()));
    const auto values = static_cast<std::size_t>(event.window.size()) * s.dim();
    if (values > msg::MAX_DISTURBANCE_VALUES) {
      throw ConfigError(label + ": disturbances." + std::to_string(i) + ".window: expected at most " +
                        std::to_string(msg::MAX_DISTURBANCE_VALUES / s.dim()) + " steps, got " +
                        std::to_string(event.window.size()));
    }
    inj.values().resize(values);
    for (std::int64_t k = event.window.first; k <= event.window.last; ++k) {
      one.value(k, {inj.values().data() + static_cast<std::size_t>(k - event.window.first) * s.dim(), s.dim()});
    }
    if (!writer.write(inj)) throw std::runtime_error("the injection could not be written");
    lock.lock();
    if (!wait_unless_stopped(lock, changed, o.timeout, [&] { return acks.count(r.injection_id) != 0; })) {
      throw std::runtime_error("the plant of run '" + o.run_id + "' did not acknowledge injection " +
                               std::to_string(r.injection_id) + " within " + std::to_string(o.timeout.count()) + " ms");
    }
    r.accepted = acks[r.injection_id].accepted();
    r.reason = acks[r.injection_id].reason().to_string();
    lock.unlock();
    results.push_back(r);
  }
  return results;
}

}  // namespace pma
