#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "idl/pmaPubSubTypes.h"
#include "runtime/participant_state.hpp"
#include "runtime/peer_watch.hpp"
#include "runtime/run_table.hpp"
#include "transport/dds_node.hpp"

namespace pma::net {

/// Publishes this participant's ParticipantHealth on pma/health: once per state change and as a heartbeat every
/// second, so an orchestrator can wait for `ready` and notice a participant that stopped beating.
///
/// Reads pma/health too: every other participant's samples feed a runtime::PeerWatch. While the last report is
/// idle (ready, done or failed) and a peer is lost, the heartbeat publishes `degraded` instead, with the report's run
/// and a detail naming the peers lost ("not hearing controller-41-... (silent 7.2 s, no new controller heard
/// since)"); once none is, the report again. A report is always published as given, and `degraded` follows it only a
/// heartbeat period later, so that an orchestrator waiting for `done` sees it. `running` and `stopping` are never
/// replaced: a run in progress fails by its own timeouts, which say why.
class HealthReporter {
 public:
  static constexpr std::chrono::milliseconds kHeartbeatPeriod{1000};

  /// Publishes nothing until the first report().
  HealthReporter(DdsNode& node, msg::ParticipantRole role, runtime::PeerWatch::Options watch = {});
  /// Publishes `stopping` unless that was the last report: peers then know it left and do not miss it.
  ~HealthReporter();
  HealthReporter(const HealthReporter&) = delete;
  HealthReporter& operator=(const HealthReporter&) = delete;

  /// The runs this participant serves (ParticipantHealth.serves, see serves_text); set before the first report.
  void serves(const RunFilter& filter);
  /// Publishes now; `run_id` is the run the state concerns ("" for none).
  void report(runtime::ParticipantState state, const std::string& run_id = "", const std::string& detail = "");
  [[nodiscard]] const std::string& participant() const { return participant_; }

 private:
  /// What the reader callback uses: shared with it, so that a callback still running when the reporter goes away
  /// uses a live object (the reader itself lives as long as the node).
  struct Peers {
    explicit Peers(runtime::PeerWatch::Options options) : watch(options) {}
    std::mutex mutex;
    runtime::PeerWatch watch;
  };

  void beat();
  /// Fills the sample with `state` and `detail` (the report's run) and writes it. Under mutex_.
  void publish_locked(runtime::ParticipantState state, const std::string& detail);

  Writer<msg::ParticipantHealth>& writer_;
  std::string participant_;
  std::shared_ptr<Peers> peers_;
  std::mutex mutex_;
  msg::ParticipantHealth sample_;
  bool reported_ = false;  // the heartbeat repeats the last report, so it waits for the first one
  runtime::ParticipantState state_ = runtime::ParticipantState::ready;  // the last report
  std::string detail_;                                                  // and its detail
  std::string lost_;  // the lost peers published with `degraded`, "" when the report is published
  std::chrono::steady_clock::time_point reported_at_{};
  std::chrono::steady_clock::time_point published_at_{};
  std::atomic<bool> stop_{false};
  std::thread beat_;
};

/// ParticipantHealth.serves of a filter: "*" for every run (no --run, no --run-prefix); else its run ids and its
/// prefixes followed by '*', space-separated, cut at 256 characters at a token's end (a run id never holds a space or
/// a '*').
std::string serves_text(const RunFilter& filter);
/// Whether a participant whose ParticipantHealth.serves is `serves` serves run `run_id`.
bool serves_run(std::string_view serves, std::string_view run_id);

/// From now until the process exits, SIGINT and SIGTERM are a stop request (a process/ SignalWatcher) that every
/// wait of a participant heeds. Called first thing by each participant: a process without a handler is not ended
/// by SIGTERM when it is a container's PID 1. Idempotent; not with another SignalWatcher alive (`pma run`).
void watch_for_shutdown();
/// watch_for_shutdown(), then blocks until a stop request or `done` becomes true.
void wait_for_shutdown(const std::atomic<bool>& done);
/// Blocks until a stop request (true) or `timeout` passed (false).
bool wait_for_shutdown_for(std::chrono::milliseconds timeout);
/// True once SIGINT or SIGTERM was received after watch_for_shutdown().
bool shutdown_requested();
/// The signal of that request (SIGINT or SIGTERM), 0 before any.
int shutdown_signal();
/// This process's peak resident set size (VmHWM) in MiB, 0 if unknown; participants log it when they stop.
double peak_rss_mib();

}  // namespace pma::net
