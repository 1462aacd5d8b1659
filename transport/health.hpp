#pragma once

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

#include "idl/pmaPubSubTypes.h"
#include "runtime/participant_state.hpp"
#include "transport/dds_node.hpp"

namespace pma::net {

/// Publishes this participant's ParticipantHealth on pma/health: once per state change and as a heartbeat every
/// second, so an orchestrator can wait for `ready` and notice a participant that stopped beating.
class HealthReporter {
 public:
  /// Publishes nothing until the first report().
  HealthReporter(DdsNode& node, msg::ParticipantRole role);
  ~HealthReporter();
  HealthReporter(const HealthReporter&) = delete;
  HealthReporter& operator=(const HealthReporter&) = delete;

  /// Publishes now; `run_id` is the run the state concerns ("" for none).
  void report(runtime::ParticipantState state, const std::string& run_id = "", const std::string& detail = "");
  [[nodiscard]] const std::string& participant() const { return participant_; }

 private:
  void publish_locked();

  Writer<msg::ParticipantHealth>& writer_;
  std::string participant_;
  std::mutex mutex_;
  msg::ParticipantHealth sample_;
  bool reported_ = false;  // the heartbeat repeats the last report, so it waits for the first one
  std::atomic<bool> stop_{false};
  std::thread beat_;
};

/// Installs SIGINT/SIGTERM handlers and blocks until one arrives or `done` becomes true.
void wait_for_shutdown(const std::atomic<bool>& done);
/// True once SIGINT or SIGTERM was received.
bool shutdown_requested();
/// This process's peak resident set size (VmHWM) in MiB, 0 if unknown; participants log it when they stop.
double peak_rss_mib();

}  // namespace pma::net
