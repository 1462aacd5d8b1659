// The monitor participant: what it writes equals the in-process run, its ISE equals the plant's, and a killed
// monitor loses at most the last second of samples.
#include <gtest/gtest.h>

#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "dds_support.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 140..149 for this file.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

TEST(Monitor, SummaryTableAndIseEqualToThePlant) {
  TestDir dir;
  ASSERT_EQ(run_pma({"run", kPma1.string(), "--domain", "140", "--out", (dir.path() / "out").string()},
                    dir.path() / "run.log"),
            0)
      << slurp(dir.path() / "run.log");
  const fs::path run = dir.path() / "out" / "03_pma_reference_1";
  const auto summary = read_json(run / "summary.json");
  EXPECT_EQ(summary["metrics"]["ise"].get<double>(), summary["plant_summary"]["ise"].get<double>());
  EXPECT_TRUE(summary["monitor"]["ise_matches_plant"].get<bool>());
  EXPECT_EQ(summary["config"]["controller"]["type"], "pma");
  EXPECT_GT(fs::file_size(run / "time.png"), 0u);
  EXPECT_GT(fs::file_size(run / "phase.png"), 0u);
  const std::string table = slurp(dir.path() / "out" / "runs.csv");
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "run_id,status,controller,steps,ise,iae,itae,final_error,max_error,late_commands,missing_commands,"
            "rejected_samples,record");
  EXPECT_NE(table.find("\n03_pma_reference_1,ok,pma,300,"), std::string::npos) << table;
  EXPECT_NE(table.find(",complete\n"), std::string::npos) << table;
}

TEST(Monitor, KilledMonitorLosesAtMostTheLastSecond) {
  TestDir dir;
  const std::string id = "monitor_kill";
  auto plant = start_pma({"plant", "--domain", "141", "--run", id}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "141", "--run", id}, dir.path() / "controller.log");
  auto monitor = start_pma(
      {"monitor", "--domain", "141", "--run", id, "--no-plots", "--no-status", "--out", (dir.path() / "out").string()},
      dir.path() / "monitor.log");
  net::DdsNode node(141, "test-orchestrator", net::Transport::shm);
  std::mutex m;
  std::condition_variable cv;
  std::int64_t latest = -1;
  std::optional<msg::EpisodeSummary> summary;
  node.make_reader(net::topics::kState, [&](const msg::PlantState& s) {
    std::lock_guard lock(m);
    latest = std::max<std::int64_t>(latest, static_cast<std::int64_t>(s.step()));
  });
  node.make_reader(net::topics::kSummary, [&](const msg::EpisodeSummary& s) {
    std::lock_guard lock(m);
    summary = s;
    cv.notify_all();
  });
  auto& episode = node.make_writer(net::topics::kEpisode);
  ASSERT_TRUE(episode.matches().wait_for(3, 20s));  // plant, controller, monitor
  const Scenario s = load_scenario(kPma1);
  ASSERT_TRUE(episode.write(start_message(id, s, 100.0)));  // 300 steps at 100 steps/s: 3 s

  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(m);
        return latest >= 200;
      },
      30s));
  std::int64_t at_kill = 0;
  {
    std::lock_guard lock(m);
    at_kill = latest;
  }
  monitor->kill();  // SIGKILL: no chance to flush or clean up
  {
    std::unique_lock lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 30s, [&] { return summary.has_value(); }));
  }
  plant->stop(5s);
  controller->stop(5s);

  // Everything written is a prefix of the in-process CSV, with only whole rows, and covers all but the last second.
  ASSERT_EQ(run_pma({"simulate", kPma1.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                    dir.path() / "sim.log"),
            0);
  const std::string sim_csv = slurp(dir.path() / "sim" / "03_pma_reference_1" / "trajectory.csv");
  // A killed monitor's rows stay in its recording folder (OUT/.<run>.recording-<pid>/), never in OUT/<run>/.
  EXPECT_FALSE(fs::exists(dir.path() / "out" / id));
  const std::string killed_csv =
      slurp(dir.path() / "out" / ("." + id + ".recording-" + std::to_string(monitor->pid())) / "trajectory.csv");
  ASSERT_FALSE(killed_csv.empty());
  ASSERT_EQ(killed_csv.back(), '\n') << "a half-written row";
  EXPECT_EQ(sim_csv.compare(0, killed_csv.size(), killed_csv), 0) << "not a prefix of the in-process run";
  const auto rows = static_cast<std::int64_t>(std::count(killed_csv.begin(), killed_csv.end(), '\n')) - 1;
  // 100 steps/s: the last second is at most ~100 rows (plus the row waiting for its successor).
  EXPECT_GE(rows, at_kill - 100 - 2) << "rows " << rows << " with state " << at_kill << " published at the kill";
  EXPECT_LT(rows, 301);
}

// `pma run` starts its monitor with --ready-after-plant, and sends START only once the monitor is ready.
TEST(Monitor, ReadyAfterPlantWaitsForAPlantsWriters) {
  TestDir dir;
  net::DdsNode node(142, "test-observer", net::Transport::shm);
  std::mutex m;
  std::condition_variable cv;
  std::map<int, std::string> states;
  node.make_reader(net::topics::kHealth, [&](const msg::ParticipantHealth& h) {
    std::lock_guard lock(m);
    states[h.pid()] = std::string(net::to_string(h.state()));
    cv.notify_all();
  });
  auto monitor = start_pma({"monitor", "--domain", "142", "--run", "r1", "--ready-after-plant", "--no-status", "--out",
                            (dir.path() / "out").string()},
                           dir.path() / "monitor.log");
  const auto ready = [&](pid_t pid) { return states.count(pid) != 0 && states[pid] == "ready"; };
  std::unique_lock lock(m);
  EXPECT_FALSE(cv.wait_for(lock, 2s, [&] { return ready(monitor->pid()); })) << "ready without a plant";
  lock.unlock();
  auto plant = start_pma({"plant", "--domain", "142", "--run", "r1"}, dir.path() / "plant.log");
  lock.lock();
  EXPECT_TRUE(cv.wait_for(lock, 30s, [&] { return ready(monitor->pid()); })) << slurp(dir.path() / "monitor.log");
  lock.unlock();
  monitor->stop(5s);
  plant->stop(5s);
}

// A monitor started in the middle of a run records the whole run: the state stream is TRANSIENT_LOCAL and keeps a
// run's 4096 latest states per writer, so the late joiner gets states 0.. first (docs/dds.md, "QoS"). Its ISE is
// the plant's to the bit, every row is there.
TEST(Monitor, AMonitorStartedMidRunRecordsTheWholeRun) {
  TestDir dir;
  const std::string id = "late_monitor";
  auto plant = start_pma({"plant", "--domain", "143", "--run", id}, dir.path() / "plant.log");
  auto controller = start_pma({"controller", "--domain", "143", "--run", id}, dir.path() / "controller.log");
  Observer o(143);
  ASSERT_TRUE(o.episode->matches().wait_for(2, 20s) && o.summary_reader->matches().wait_for(1, 20s));
  const Scenario s = load_scenario(kPma1);
  ASSERT_TRUE(o.episode->write(start_message(id, s, 100.0)));  // 300 steps at 100 steps/s: 3 s
  ASSERT_GE(o.wait_state(100), 100) << slurp(dir.path() / "plant.log");
  auto monitor = start_pma(
      {"monitor", "--domain", "143", "--run", id, "--no-plots", "--no-status", "--out", (dir.path() / "out").string()},
      dir.path() / "monitor.log");
  const fs::path recorded = dir.path() / "out" / id / "summary.json";
  ASSERT_TRUE(eventually([&] { return fs::exists(recorded); }, 30s)) << slurp(dir.path() / "monitor.log");
  const auto summary = read_json(recorded);
  EXPECT_EQ(summary["status"], "ok");
  EXPECT_EQ(summary["monitor"]["rows"].get<std::int64_t>(), s.steps + 1);
  EXPECT_EQ(summary["monitor"]["ise_matches_plant"], true);
  EXPECT_EQ(summary["monitor"]["rejected_samples"].get<std::int64_t>(), 0);
  // Its claim of the run was unregistered once the run was closed (a writer holds at most 256 instances): a reader
  // that matches now gets no claim of the monitor's, though the topic is TRANSIENT_LOCAL. The controller's claim,
  // unregistered when its run ended too, is the sign that the replay would have come by then.
  std::mutex m;
  std::vector<msg::RunClaim> replayed;
  net::DdsNode late(143, "test-late-reader", net::Transport::shm);
  auto& claims = late.make_reader(net::topics::kRunClaim, [&](const msg::RunClaim& c) {
    std::lock_guard lock(m);
    replayed.push_back(c);
  });
  ASSERT_TRUE(claims.matches().wait_for(2, 20s));  // the monitor's and the controller's claim writers
  std::this_thread::sleep_for(1s);
  {
    std::lock_guard lock(m);
    for (const msg::RunClaim& c : replayed) {
      EXPECT_NE(c.role(), msg::ROLE_MONITOR) << "the monitor's claim of a closed run is still kept for late joiners";
    }
  }
  EXPECT_TRUE(monitor->stop(5s));
  EXPECT_TRUE(controller->stop(5s));
  EXPECT_TRUE(plant->stop(5s));
}

}  // namespace
}  // namespace pma::system_test
