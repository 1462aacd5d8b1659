#pragma once
// For system tests that play a participant themselves (orchestrator, controller) against real processes.

#include <unistd.h>

#include <charconv>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"
#include "transport/messages.hpp"

namespace pma::system_test {

using namespace std::chrono_literals;

/// The test plays the run's controller: it claims the run as `node`'s participant (the plant begins step 0 only then,
/// and takes commands only from that participant with this token).
inline bool claim_as_controller(net::DdsNode& node, net::Writer<msg::RunClaim>& claims, const std::string& run_id,
                                std::uint64_t token) {
  return claims.write(net::run_claim(run_id, msg::ROLE_CONTROLLER, node.guid(), ::getpid(), token));
}

/// The test's own participant as the orchestrator: writes START, records every state and the run's summary.
class Observer {
 public:
  explicit Observer(int domain) : node(domain, "test-orchestrator", net::Transport::shm) {
    episode = &node.make_writer(net::topics::kEpisode);
    node.make_reader_with_origin(net::topics::kState, [this](const msg::PlantState& s, const net::SampleOrigin& from) {
      std::lock_guard lock(mutex);
      if (from.participant_text() == ignored_writer) return;
      states[static_cast<std::int64_t>(s.step())] = s;
      changed.notify_all();
    });
    summary_reader = &node.make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) {
      std::lock_guard lock(mutex);
      summary = s;
      summaries[s.run_id().to_string()] = s;
      changed.notify_all();
    });
  }

  /// States written by this participant (a rogue writer of the test's) are not the plant's: not recorded.
  void ignore_states_of(const std::string& participant) {
    std::lock_guard lock(mutex);
    ignored_writer = participant;
  }

  std::optional<msg::EpisodeSummary> wait_summary_of(const std::string& run_id,
                                                     std::chrono::milliseconds timeout = 30s) {
    std::unique_lock lock(mutex);
    changed.wait_for(lock, timeout, [&] { return summaries.count(run_id) == 1; });
    const auto it = summaries.find(run_id);
    return it == summaries.end() ? std::nullopt : std::optional(it->second);
  }

  /// Waits until some state of step >= k arrived; returns the latest step then, or -1 after the timeout.
  std::int64_t wait_state(std::int64_t k, std::chrono::milliseconds timeout = 30s) {
    std::unique_lock lock(mutex);
    const bool ok = changed.wait_for(lock, timeout, [&] { return !states.empty() && states.rbegin()->first >= k; });
    return ok ? states.rbegin()->first : -1;
  }

  std::optional<msg::EpisodeSummary> wait_summary(std::chrono::milliseconds timeout = 30s) {
    std::unique_lock lock(mutex);
    changed.wait_for(lock, timeout, [&] { return summary.has_value(); });
    return summary;
  }

  net::DdsNode node;
  net::Writer<msg::EpisodeControl>* episode = nullptr;
  net::Reader<msg::EpisodeSummary>* summary_reader = nullptr;
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::int64_t, msg::PlantState> states;
  std::optional<msg::EpisodeSummary> summary;  // the latest of any run
  std::map<std::string, msg::EpisodeSummary> summaries;
  std::string ignored_writer;
};

inline msg::EpisodeControl start_message(const std::string& run_id, const Scenario& s, double pace_steps_per_s = 0) {
  return net::episode_start(run_id, start_scenario_text(s), true, 1.0, 1.0, pace_steps_per_s);
}

/// The shortest text of x, as the plant writes times in its messages.
inline std::string shortest(double x) {
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, x);
  return error == std::errc{} ? std::string(text, end) : std::string("?");
}

}  // namespace pma::system_test
