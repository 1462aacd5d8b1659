// Long-lived plant and controller processes serving many runs: a finished run's instances are unregistered and its
// state released, so thousands of short runs (one per tuning evaluation) go through one pair of participants; and
// `--run-prefix` restricts a participant to the runs of one worker.
#include <gtest/gtest.h>

#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>

#include "dds_support.hpp"
#include "episode/episode.hpp"
#include "idl/pmaPubSubTypes.h"
#include "scenario/scenario.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 150..159 for this file.

/// The test plays the orchestrator, as app/run_command.cpp does: it writes EpisodeControl and reads the plant's
/// EpisodeSummary; after each run it unregisters its START instance (its own writer has the same instance limit).
class Orchestrator {
 public:
  explicit Orchestrator(int domain) : node_(domain, "test-orchestrator", net::Transport::shm) {
    summary_reader_ = &node_.make_reader(net::topics::kSummary, [this](const msg::EpisodeSummary& s) {
      std::lock_guard lock(mutex_);
      summaries_[s.run_id().to_string()] = s;
      changed_.notify_all();
    });
    episode_ = &node_.make_writer(net::topics::kEpisode);
  }

  /// True once `participants` episode readers and a summary writer matched.
  bool wait_matched(int participants, std::chrono::milliseconds timeout) {
    return episode_->matches().wait_for(participants, timeout) && summary_reader_->matches().wait_for(1, timeout);
  }

  bool start(const msg::EpisodeControl& start) { return episode_->write(start); }
  bool unregister(const msg::EpisodeControl& start) { return episode_->unregister(start); }

  std::optional<msg::EpisodeSummary> wait_summary(const std::string& run_id, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, timeout, [&] { return summaries_.count(run_id) != 0; })) return std::nullopt;
    return summaries_.at(run_id);
  }

  bool has_summary(const std::string& run_id) {
    std::lock_guard lock(mutex_);
    return summaries_.count(run_id) != 0;
  }

 private:
  net::DdsNode node_;
  net::Reader<msg::EpisodeSummary>* summary_reader_ = nullptr;
  net::Writer<msg::EpisodeControl>* episode_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, msg::EpisodeSummary> summaries_;
};

/// The resident set of a process, in KiB (0 if unknown).
long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

std::string tail(const std::string& text, std::size_t chars = 3000) {
  return text.size() <= chars ? text : text.substr(text.size() - chars);
}

double in_process_ise(const Scenario& s) {
  DsPlant plant = make_plant(s);
  auto controller = make_controller(s);
  EpisodeOptions options;
  options.record = false;
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, options).metrics.ise;
}

/// A 5-step PMA scenario whose gain depends on n, so that every run has its own ISE (no cross-talk between runs).
Scenario short_scenario(int n) {
  const std::string kp = std::to_string(1.0 + 0.01 * n);
  return load_scenario_text("name: cycle\nt_final: 0.05\ncontroller: {type: pma, kp: " + kp + "}\n", "cycle");
}

// Before finished runs were unregistered, every writer's 256-instance limit (one instance per run id) made the
// 257th run fail (the plant's state and summary writes were refused). The runs go back to back, as a tuning worker
// starts them: each START right after the previous summary.
TEST(RunLifecycle, OnePlantAndControllerServe400ConsecutiveRuns) {
  TestDir dir;
  auto plant = start_pma({"plant", "--domain", "150"}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "150"}, dir.path() / "controller.log");
  Orchestrator orchestrator(150);
  ASSERT_TRUE(orchestrator.wait_matched(2, 20s));
  constexpr int kRuns = 400;
  const auto until = std::chrono::steady_clock::now() + 240s;  // measured: 3 to 6 s
  long plant_rss = 0, controller_rss = 0;
  for (int n = 0; n < kRuns; ++n) {
    if (n == 100) {  // warmed up: pools, the malloc arenas of the run threads
      plant_rss = rss_kib(plant->pid());
      controller_rss = rss_kib(controller->pid());
    }
    ASSERT_LT(std::chrono::steady_clock::now(), until) << "run " << n << ": the test's overall time bound passed";
    const Scenario s = short_scenario(n);
    const std::string id = "cycle-" + std::to_string(n);
    const msg::EpisodeControl start = start_message(id, s);
    ASSERT_TRUE(orchestrator.start(start)) << id;
    const auto summary = orchestrator.wait_summary(id, 20s);
    ASSERT_TRUE(summary.has_value()) << id << ": no summary within 20 s\nplant log tail:\n"
                                     << tail(slurp(dir.path() / "plant.log"));
    ASSERT_EQ(std::string(net::to_string(summary->status())), "ok")
        << id << ": " << summary->message().to_string() << "\nplant log tail:\n"
        << tail(slurp(dir.path() / "plant.log"));
    ASSERT_EQ(summary->steps(), 5u) << id;
    ASSERT_EQ(summary->ise(), in_process_ise(s)) << id << ": differs from its in-process twin";
    EXPECT_TRUE(orchestrator.unregister(start)) << id;
  }
  EXPECT_TRUE(plant->running());
  EXPECT_TRUE(controller->running());
  // A finished run's state is freed: 300 more runs cost no memory worth speaking of (measured: under 0.3 MiB, the
  // bounded memory of finished run ids; the bound catches a leak of more than ~14 KiB per run).
  EXPECT_LT(rss_kib(plant->pid()) - plant_rss, 4096) << "plant RSS grew from " << plant_rss << " KiB";
  EXPECT_LT(rss_kib(controller->pid()) - controller_rss, 4096)
      << "controller RSS grew from " << controller_rss << " KiB";
  plant->stop(5s);
  controller->stop(5s);
  const std::string plant_log = slurp(dir.path() / "plant.log");
  EXPECT_EQ(plant_log.find("not written"), std::string::npos) << tail(plant_log);
  EXPECT_EQ(slurp(dir.path() / "controller.log").find("not written"), std::string::npos);
}

// A stream writer keeps the last 4096 samples of each run. When the plant kept a finished run's instances until the
// next run ended, a next run longer than that dropped its own oldest samples behind the finished run's, leaving a
// hole of sequence numbers that grew with every step; Fast DDS walks such a hole one number at a time at every
// heartbeat, and the second run slowed from ~8000 to ~150 steps/s from step ~8600 on (measured: 30 000-step runs
// ended "stopped" at the summary timeout). Three runs of 20 000 steps back to back: each ends ok with its in-process
// ISE, well within a bound (measured: 2 to 4 s each) that the slowed runs overran many times over.
TEST(RunLifecycle, RunsLongerThanAStreamsDepthFollowEachOtherAtFullSpeed) {
  TestDir dir;
  auto plant = start_pma({"plant", "--domain", "152"}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "152"}, dir.path() / "controller.log");
  Orchestrator orchestrator(152);
  ASSERT_TRUE(orchestrator.wait_matched(2, 20s));
  for (int n = 0; n < 3; ++n) {
    const Scenario s = load_scenario(source_dir() / "scenarios" / "03_pma_reference_1.yaml",
                                     {"h=0.00015", "controller.kp=" + std::to_string(1.0 + 0.1 * n)});
    ASSERT_EQ(s.steps, 20000);
    const std::string id = "long-" + std::to_string(n);
    const msg::EpisodeControl start = start_message(id, s);
    ASSERT_TRUE(orchestrator.start(start)) << id;
    const auto summary = orchestrator.wait_summary(id, 60s);
    ASSERT_TRUE(summary.has_value()) << id << ": no summary within 60 s\nplant log tail:\n"
                                     << tail(slurp(dir.path() / "plant.log"));
    ASSERT_EQ(std::string(net::to_string(summary->status())), "ok") << id << ": " << summary->message().to_string();
    ASSERT_EQ(summary->steps(), 20000u) << id;
    EXPECT_EQ(summary->ise(), in_process_ise(s)) << id << ": differs from its in-process twin";
    EXPECT_TRUE(orchestrator.unregister(start)) << id;
  }
  plant->stop(5s);
  controller->stop(5s);
}

TEST(RunLifecycle, RunPrefixServesOnlyRunsWithThatPrefix) {
  TestDir dir;
  // The prefix is validated with the run-id rules.
  EXPECT_NE(run_pma({"plant", "--domain", "151", "--run-prefix", "a/"}, dir.path() / "bad_prefix.log", 30s), 0);
  EXPECT_NE(slurp(dir.path() / "bad_prefix.log").find("run id"), std::string::npos)
      << slurp(dir.path() / "bad_prefix.log");

  auto plant =
      start_pma({"plant", "--domain", "151", "--run-prefix", "a-", "--run", "exact"}, dir.path() / "plant.log");
  auto controller =
      start_pma({"controller", "--domain", "151", "--run-prefix", "a-", "--run-prefix", "b-", "--run", "exact"},
                dir.path() / "controller.log");
  Orchestrator orchestrator(151);
  ASSERT_TRUE(orchestrator.wait_matched(2, 20s));
  const Scenario s = short_scenario(0);
  // b-1 first: had the plant served it, its summary would arrive before a-1's.
  ASSERT_TRUE(orchestrator.start(start_message("b-1", s)));
  ASSERT_TRUE(orchestrator.start(start_message("a-1", s)));
  ASSERT_TRUE(orchestrator.start(start_message("exact", s)));
  for (const char* id : {"a-1", "exact"}) {
    const auto summary = orchestrator.wait_summary(id, 20s);
    ASSERT_TRUE(summary.has_value()) << id << ":\n"
                                     << tail(slurp(dir.path() / "plant.log")) << "\ncontroller log tail:\n"
                                     << tail(slurp(dir.path() / "controller.log"));
    EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << id;
    EXPECT_EQ(summary->ise(), in_process_ise(s)) << id;
  }
  EXPECT_FALSE(orchestrator.wait_summary("b-1", 1500ms).has_value()) << "the plant served b-1";
  plant->stop(5s);
  controller->stop(5s);
  EXPECT_EQ(slurp(dir.path() / "plant.log").find("run b-1"), std::string::npos) << slurp(dir.path() / "plant.log");
}

}  // namespace
}  // namespace pma::system_test
