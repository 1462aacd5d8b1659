// Long-lived services keep hearing the domain when a peer is killed with SIGKILL and restarted under CPU load
// (docs/dds.md, "Shared memory and killed peers"), and their health says `degraded`, naming the peer, when they stop
// hearing one (runtime/peer_watch.hpp).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "dds_support.hpp"
#include "episode/episode.hpp"
#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"
#include "transport/transport_options.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 215..219 for this file.

/// Plays the orchestrator of long-lived services (START of a run, the plant's summary) and reads everyone's health.
class Orchestrator {
 public:
  explicit Orchestrator(int domain) : node_(domain, "test-orchestrator", net::Transport::shm) {
    summary_reader_ = &node_.make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) {
      std::lock_guard lock(mutex_);
      summaries_[s.run_id().to_string()] = s;
      changed_.notify_all();
    });
    node_.make_reader(net::topics::kHealth, [this](const msg::ParticipantHealth& h) {
      std::lock_guard lock(mutex_);
      health_[h.pid()] = h;
      changed_.notify_all();
    });
    episode_ = &node_.make_writer(net::topics::kEpisode);
  }
  ~Orchestrator() { node_.close_callbacks(); }

  /// True once `participants` episode readers and a summary writer matched.
  bool wait_matched(int participants, std::chrono::milliseconds timeout) {
    return episode_->matches().wait_for(participants, timeout) && summary_reader_->matches().wait_for(1, timeout);
  }
  bool start(const msg::EpisodeControl& start) { return episode_->write(start); }

  std::optional<msg::EpisodeSummary> wait_summary(const std::string& run_id, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, timeout, [&] { return summaries_.count(run_id) != 0; })) return std::nullopt;
    return summaries_.at(run_id);
  }

  /// Waits until the participant with this PID last reported `state` (and `run_id`, unless empty).
  bool wait_health(pid_t pid, msg::ParticipantState state, const std::string& run_id,
                   std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] {
      const auto it = health_.find(pid);
      return it != health_.end() && it->second.state() == state &&
             (run_id.empty() || it->second.run_id().to_string() == run_id);
    });
  }

  std::optional<msg::ParticipantHealth> health(pid_t pid) {
    std::lock_guard lock(mutex_);
    const auto it = health_.find(pid);
    if (it == health_.end()) return std::nullopt;
    return it->second;
  }

  std::string health_text(pid_t pid) {
    const auto h = health(pid);
    if (!h) return "no health heard";
    return std::string(net::to_string(h->state())) + " '" + h->run_id().to_string() + "' " + h->detail().to_string();
  }

 private:
  net::DdsNode node_;
  net::Reader<msg::EpisodeSummary>* summary_reader_ = nullptr;
  net::Writer<msg::EpisodeControl>* episode_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, msg::EpisodeSummary> summaries_;
  std::map<std::int64_t, msg::ParticipantHealth> health_;
};

double in_process_ise(const Scenario& s) {
  DsPlant plant = make_plant(s);
  auto controller = make_controller(s);
  EpisodeOptions options;
  options.record = false;
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, options).metrics.ise;
}

/// A 5-step PMA scenario whose gain depends on n, so that every run has its own ISE.
Scenario short_scenario(int n) {
  const std::string kp = std::to_string(1.0 + 0.01 * n);
  return load_scenario_text("name: restart\nt_final: 0.05\ncontroller: {type: pma, kp: " + kp + "}\n", "restart");
}

/// The shared-memory port numbers (/dev/shm/fastrtps_port<N>) a process maps, and whether each file still exists:
/// a port it maps whose file was unlinked is one its peers no longer use.
std::map<long, bool> mapped_shm_ports(pid_t pid) {
  std::map<long, bool> ports;
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  const std::string prefix = "/dev/shm/fastrtps_port";
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find(prefix);
    if (at == std::string::npos) continue;
    const long port = std::atol(line.c_str() + at + prefix.size());
    ports[port] = line.find("(deleted)") == std::string::npos;
  }
  return ports;
}

std::string shm_report(const std::vector<std::pair<std::string, pid_t>>& processes) {
  std::string text;
  for (const auto& [role, pid] : processes) {
    text += "\n" + role + " maps the unlinked ports:";
    for (const auto& [port, exists] : mapped_shm_ports(pid)) {
      if (!exists) text += " " + std::to_string(port);
    }
  }
  return text;
}

/// Busy loops, one per core of this machine, to load the CPU while the services run.
std::vector<std::unique_ptr<ChildProcess>> start_cpu_load(const fs::path& log) {
  std::vector<std::unique_ptr<ChildProcess>> loops;
  for (unsigned i = 0; i < std::max(2u, std::thread::hardware_concurrency()); ++i) {
    loops.push_back(
        std::make_unique<ChildProcess>("/bin/sh", std::vector<std::string>{"-c", "while :; do :; done"}, log));
  }
  return loops;
}

// The failure of docs/dds.md, "Shared memory and killed peers": the plant and the monitor stop discovering any new
// participant (the run's orchestrator is never matched), or the plant never gets a command from the restarted
// controller. Each run is started by a participant the services have never seen, as a tool or a new tuning session
// would be.
TEST(ServiceRestart, ServicesServeEveryRunAfter20KillsAndRestartsOfTheirControllerUnderLoad) {
  TestDir dir;
  constexpr int kDomain = 215;
  const std::string d = std::to_string(kDomain);
  const auto load = start_cpu_load(dir.path() / "load.log");
  auto plant = start_pma({"plant", "--domain", d}, dir.path() / "plant.log");
  auto monitor =
      start_pma({"monitor", "--domain", d, "--no-plots", "--no-status", "--out", (dir.path() / "out").string()},
                dir.path() / "monitor.log");
  std::unique_ptr<ChildProcess> controller;
  constexpr int kCycles = 20;
  const auto until = std::chrono::steady_clock::now() + 110s;  // measured: 20 to 28 s
  auto last_kill = std::chrono::steady_clock::now();
  for (int n = 0; n < kCycles; ++n) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << "cycle " << n << ": the test's overall time bound passed";
    controller = start_pma({"controller", "--domain", d}, dir.path() / "controller.log");
    const Scenario s = short_scenario(n);
    const std::string id = "restart-" + std::to_string(n);
    std::string failure;
    {
      Orchestrator orchestrator(kDomain);
      if (!orchestrator.wait_matched(3, 20s)) {
        failure = "the run's orchestrator did not match the plant, the monitor and the controller within 20 s";
      } else if (!orchestrator.start(start_message(id, s))) {
        failure = "START refused";
      } else if (const auto summary = orchestrator.wait_summary(id, 20s); !summary) {
        failure = "no summary within 20 s";
      } else if (std::string(net::to_string(summary->status())) != "ok") {
        failure =
            "the run ended " + std::string(net::to_string(summary->status())) + ": " + summary->message().to_string();
      } else if (summary->steps() != 5u || summary->ise() != in_process_ise(s)) {
        failure = "the run differs from its in-process twin";
      } else if (!orchestrator.wait_health(monitor->pid(), msg::PARTICIPANT_DONE, id, 20s)) {
        failure = "the monitor did not report done: " + orchestrator.health_text(monitor->pid());
      }
      if (!failure.empty()) {
        failure += "\nplant health: " + orchestrator.health_text(plant->pid()) +
                   "\nmonitor health: " + orchestrator.health_text(monitor->pid()) +
                   shm_report({{"plant", plant->pid()}, {"monitor", monitor->pid()}});
      }
    }
    ASSERT_TRUE(failure.empty()) << id << ", after " << n << " restarts of the controller: " << failure
                                 << "\nplant log tail:\n"
                                 << plant->log_tail(20);
    if (n + 1 < kCycles) {
      controller->kill();  // SIGKILL, as a crash
      last_kill = std::chrono::steady_clock::now();
    }
  }
  for (const auto& loop : load) loop->kill();
  // Every killed controller was replaced by a restarted one, which the services heard: neither is degraded.
  Orchestrator observer(kDomain);
  std::this_thread::sleep_until(last_kill + 7s);  // past the silence that makes a peer lost (5 s)
  for (const auto& [role, pid] : {std::pair{"plant", plant->pid()}, std::pair{"monitor", monitor->pid()}}) {
    ASSERT_TRUE(observer.wait_health(pid, msg::PARTICIPANT_DONE, "restart-19", 10s))
        << role << ": " << observer.health_text(pid);
  }
  EXPECT_TRUE(controller->stop(5s));
  EXPECT_TRUE(plant->stop(5s));
  EXPECT_TRUE(monitor->stop(5s));
}

// A shm participant has no shared-memory discovery port (discovery goes over UDP on 127.0.0.1), and listens for data
// on a port number of its own above every RTPS well-known port; a participant created after it takes another one.
TEST(ServiceRestart, ShmParticipantsListenOnDataPortsOfTheirOwnAndNoSharedDiscoveryPort) {
  constexpr int kDomain = 216;
  const auto ports_before = mapped_shm_ports(::getpid());
  std::set<long> data_ports;
  for (int i = 0; i < 2; ++i) {
    net::DdsNode writer_node(kDomain, "port-test-writer", net::Transport::shm);
    net::DdsNode reader_node(kDomain, "port-test-reader", net::Transport::shm);
    std::mutex m;
    std::condition_variable cv;
    int received = 0;
    auto& reader = reader_node.make_reader(net::topics::kHealth, [&](const msg::ParticipantHealth&) {
      std::lock_guard lock(m);
      ++received;
      cv.notify_all();
    });
    auto& writer = writer_node.make_writer(net::topics::kHealth);
    ASSERT_TRUE(writer.matches().wait_for(1, 20s));
    ASSERT_TRUE(reader.matches().wait_for(1, 20s));
    msg::ParticipantHealth h;
    h.participant("port-test");
    ASSERT_TRUE(writer.write(h));
    {
      std::unique_lock lock(m);
      ASSERT_TRUE(cv.wait_for(lock, 20s, [&] { return received == 1; }));
    }
    for (const auto& [port, exists] : mapped_shm_ports(::getpid())) {
      if (ports_before.count(port) != 0 || !exists) continue;
      EXPECT_GE(port, static_cast<long>(net::kShmDataPortMin));
      EXPECT_LE(port, static_cast<long>(net::kShmDataPortMax));
      data_ports.insert(port);
    }
    reader_node.close_callbacks();
  }
  EXPECT_EQ(data_ports.size(), 4u) << "two pairs of participants, four data ports of their own";
  struct stat st {};
  EXPECT_NE(::stat(("/dev/shm/fastrtps_port" + std::to_string(7400 + 250 * kDomain)).c_str(), &st), 0)
      << "a shared-memory discovery port of domain " << kDomain << " exists";
}

// The plant's health says `degraded`, naming the controller, once a controller it heard is killed and no new one is
// heard; a restarted controller makes it `ready` again; a controller that stops cleanly leaves it ready.
TEST(ServiceRestart, HealthIsDegradedNamingAKilledControllerUntilARestartedOneIsHeard) {
  TestDir dir;
  constexpr int kDomain = 217;
  const std::string d = std::to_string(kDomain);
  auto plant = start_pma({"plant", "--domain", d}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", d}, dir.path() / "controller.log");
  Orchestrator observer(kDomain);
  ASSERT_TRUE(observer.wait_health(plant->pid(), msg::PARTICIPANT_READY, "", 20s))
      << observer.health_text(plant->pid());
  ASSERT_TRUE(observer.wait_health(controller->pid(), msg::PARTICIPANT_READY, "", 20s));
  std::this_thread::sleep_for(2s);  // a few of the controller's heartbeats reach the plant
  // Its health names it; the name carries a random id, not the pid (as every participant may be PID 1 somewhere).
  const auto heard = observer.health(controller->pid());
  ASSERT_TRUE(heard.has_value());
  const std::string killed = heard->participant().to_string() + " ";
  controller->kill();
  ASSERT_TRUE(observer.wait_health(plant->pid(), msg::PARTICIPANT_DEGRADED, "", 20s))
      << observer.health_text(plant->pid());
  const std::string detail = observer.health(plant->pid())->detail().to_string();
  EXPECT_EQ(detail.rfind("not hearing " + killed, 0), 0u) << detail;
  EXPECT_NE(detail.find("no new controller heard since)"), std::string::npos) << detail;

  auto restarted = start_pma({"controller", "--domain", d}, dir.path() / "controller.log");
  ASSERT_TRUE(observer.wait_health(plant->pid(), msg::PARTICIPANT_READY, "", 20s))
      << observer.health_text(plant->pid());
  EXPECT_EQ(observer.health(plant->pid())->detail().to_string(), "");

  EXPECT_TRUE(restarted->stop(5s));  // SIGTERM: it reports stopping
  std::this_thread::sleep_for(7s);   // past the silence that would make it lost
  EXPECT_EQ(observer.health_text(plant->pid()), "ready '' ");
  EXPECT_TRUE(plant->stop(5s));
}

}  // namespace
}  // namespace pma::system_test
