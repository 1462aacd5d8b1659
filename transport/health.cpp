#include "transport/health.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <vector>

#include "process/signal_watcher.hpp"
#include "process/unique_id.hpp"
#include "transport/messages.hpp"

namespace pma::net {
namespace {

std::atomic<bool> g_signalled{false};
std::atomic<int> g_signal{0};

}  // namespace

HealthReporter::HealthReporter(DdsNode& node, msg::ParticipantRole role, runtime::PeerWatch::Options watch)
    : writer_(node.make_writer(topics::kHealth)), peers_(std::make_shared<Peers>(watch)) {
  // A random part, not the pid: in containers every participant may be PID 1 on a host of the same name.
  participant_ = std::string(to_string(role)) + "-" + random_id_hex() + "-" + node.guid().substr(0, 24);
  sample_.participant(bounded(participant_, 96));
  sample_.role(role);
  sample_.pid(static_cast<int32_t>(::getpid()));
  node.make_reader(topics::kHealth,
                   [peers = std::weak_ptr<Peers>(peers_), self = participant_](const msg::ParticipantHealth& h) {
                     const std::string participant = h.participant().to_string();
                     if (participant == self) return;
                     const auto live = peers.lock();
                     if (!live) return;
                     std::lock_guard lock(live->mutex);
                     live->watch.on_health(participant, std::string(to_string(h.role())), from_msg(h.state()),
                                           std::chrono::steady_clock::now());
                   });
  beat_ = std::thread([this] { beat(); });
}

HealthReporter::~HealthReporter() {
  stop_.store(true);
  if (beat_.joinable()) beat_.join();
  std::lock_guard lock(mutex_);
  if (reported_ && state_ != runtime::ParticipantState::stopping) {
    state_ = runtime::ParticipantState::stopping;
    sample_.run_id("");
    publish_locked(state_, "");
  }
}

void HealthReporter::serves(const RunFilter& filter) {
  std::lock_guard lock(mutex_);
  sample_.serves(serves_text(filter));
}

void HealthReporter::report(runtime::ParticipantState state, const std::string& run_id, const std::string& detail) {
  std::lock_guard lock(mutex_);
  reported_ = true;
  state_ = state;
  detail_ = detail;
  lost_.clear();
  sample_.run_id(bounded(run_id, 64));
  reported_at_ = std::chrono::steady_clock::now();
  publish_locked(state_, detail_);
}

void HealthReporter::beat() {
  using Clock = std::chrono::steady_clock;
  while (!stop_.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const Clock::time_point now = Clock::now();
    std::vector<runtime::PeerWatch::LostPeer> lost;
    {
      std::lock_guard lock(peers_->mutex);
      lost = peers_->watch.check(now);
    }
    std::string names;
    for (const auto& peer : lost) names += peer.participant + " ";
    std::lock_guard lock(mutex_);
    if (stop_.load() || !reported_) continue;
    const bool idle = state_ == runtime::ParticipantState::ready || state_ == runtime::ParticipantState::done ||
                      state_ == runtime::ParticipantState::failed;
    if (!idle) names.clear();
    // A change of the peers lost is published at once, but never within a period of a report (see the class).
    const bool changed = names != lost_ && now - reported_at_ >= kHeartbeatPeriod;
    if (!changed && now - published_at_ < kHeartbeatPeriod) continue;
    if (changed) lost_ = names;
    if (lost_.empty()) {
      publish_locked(state_, detail_);
    } else {
      publish_locked(runtime::ParticipantState::degraded, runtime::PeerWatch::describe(lost, now));
    }
  }
}

void HealthReporter::publish_locked(runtime::ParticipantState state, const std::string& detail) {
  sample_.state(to_msg(state));
  sample_.detail(bounded(detail, 256));
  sample_.heartbeat(sample_.heartbeat() + 1);
  published_at_ = std::chrono::steady_clock::now();
  writer_.write(sample_);
}

std::string serves_text(const RunFilter& filter) {
  if (filter.runs.empty() && filter.prefixes.empty()) return "*";
  std::string text;
  const auto add = [&](const std::string& token) {
    if (text.size() + token.size() + 1 > 256) return;
    if (!text.empty()) text += ' ';
    text += token;
  };
  for (const std::string& id : filter.runs) add(id);
  for (const std::string& prefix : filter.prefixes) add(prefix + "*");
  return text;
}

bool serves_run(std::string_view serves, std::string_view run_id) {
  std::size_t begin = 0;
  while (begin < serves.size()) {
    std::size_t end = serves.find(' ', begin);
    if (end == std::string_view::npos) end = serves.size();
    const std::string_view token = serves.substr(begin, end - begin);
    if (!token.empty() && token.back() == '*') {
      if (run_id.substr(0, token.size() - 1) == token.substr(0, token.size() - 1)) return true;
    } else if (token == run_id) {
      return true;
    }
    begin = end + 1;
  }
  return false;
}

void watch_for_shutdown() {
  // Made once, never destroyed: the handlers stay until the process exits, as a late signal must still be seen.
  static SignalWatcher* const watcher = new SignalWatcher([](int signal, int) {
    int none = 0;
    g_signal.compare_exchange_strong(none, signal);
    g_signalled.store(true);
  });
  (void)watcher;
}

void wait_for_shutdown(const std::atomic<bool>& done) {
  watch_for_shutdown();
  while (!g_signalled.load() && !done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

bool wait_for_shutdown_for(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!g_signalled.load()) {
    const auto left = until - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return false;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(left, std::chrono::milliseconds(20)));
  }
  return true;
}

bool shutdown_requested() { return g_signalled.load(); }

int shutdown_signal() { return g_signal.load(); }

double peak_rss_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // "VmHWM:   1234 kB"
  }
  return 0.0;
}

}  // namespace pma::net
