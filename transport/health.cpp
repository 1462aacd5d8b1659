#include "transport/health.hpp"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>

#include "transport/messages.hpp"

namespace pma::net {
namespace {

std::atomic<bool> g_signalled{false};

void on_signal(int) { g_signalled.store(true); }

}  // namespace

HealthReporter::HealthReporter(DdsNode& node, msg::ParticipantRole role) : writer_(node.make_writer(topics::kHealth)) {
  participant_ = std::string(to_string(role)) + "-" + std::to_string(::getpid()) + "-" + node.guid().substr(0, 24);
  sample_.participant(bounded(participant_, 96));
  sample_.role(role);
  sample_.pid(static_cast<int32_t>(::getpid()));
  beat_ = std::thread([this] {
    while (!stop_.load()) {
      for (int i = 0; i < 10 && !stop_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::lock_guard lock(mutex_);
      if (!stop_.load() && reported_) publish_locked();
    }
  });
}

HealthReporter::~HealthReporter() {
  stop_.store(true);
  if (beat_.joinable()) beat_.join();
}

void HealthReporter::report(runtime::ParticipantState state, const std::string& run_id, const std::string& detail) {
  std::lock_guard lock(mutex_);
  reported_ = true;
  sample_.state(to_msg(state));
  sample_.run_id(bounded(run_id, 64));
  sample_.detail(bounded(detail, 256));
  publish_locked();
}

void HealthReporter::publish_locked() {
  sample_.heartbeat(sample_.heartbeat() + 1);
  writer_.write(sample_);
}

void wait_for_shutdown(const std::atomic<bool>& done) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  while (!g_signalled.load() && !done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

bool shutdown_requested() { return g_signalled.load(); }

double peak_rss_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmHWM:   1234 kB"
  }
  return 0.0;
}

}  // namespace pma::net
