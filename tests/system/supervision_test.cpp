// `pma run` supervises its children: one killed mid-run is named (role, pid, signal) at once and the run is stopped
// and recorded; SIGINT and SIGTERM stop the run recorded as `interrupted`, with 130 and 143; a diverged run exits
// with its code; a failed run never touches the previous good record of its id. And the shared memory of a killed
// participant is reclaimed by the next one, never that of a live one.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <map>
#include <optional>
#include <regex>
#include <set>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 60..69 for this file; every test has its own.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";
const std::string kRun = "03_pma_reference_1";

/// A `pma run` started by the test, with what it printed and the pids of its children.
struct RunUnderTest {
  RunUnderTest(const fs::path& dir, const std::string& domain, std::vector<std::string> extra = {})
      : log(dir / ("run_" + domain + ".log")), out(dir / "out") {
    fs::create_directories(dir);
    std::vector<std::string> args{"run", kPma1.string(), "--domain", domain, "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    process = start_pma(args, log);
  }

  /// The children's pids, once `pma run` said them.
  bool wait_children() {
    return eventually(
        [&] {
          std::smatch m;
          const std::string text = slurp(log);
          if (!std::regex_search(text, m, std::regex(R"(plant=(\d+) controller=(\d+) monitor=(\d+))"))) return false;
          pids["plant"] = std::stoi(m[1].str());
          pids["controller"] = std::stoi(m[2].str());
          pids["monitor"] = std::stoi(m[3].str());
          return true;
        },
        30s);
  }

  /// The run is live: the plant has begun stepping (its log, while the run lasts, is in the staged log folder).
  bool wait_live() {
    const fs::path plant_log = out / ("." + kRun + ".logs-" + std::to_string(process->pid())) / "plant.log";
    return wait_children() &&
           eventually([&] { return slurp(plant_log).find("stepping from step 0") != std::string::npos; }, 30s);
  }

  /// None of its children is alive.
  bool children_gone() const {
    for (const auto& [role, pid] : pids) {
      if (::kill(pid, 0) == 0) return false;
    }
    return true;
  }

  /// The failed record its monitor made.
  std::optional<fs::path> record() const {
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string name = e.path().filename().string();
      const std::string suffix = "-" + std::to_string(pids.at("monitor"));
      if (name.rfind(kRun + ".failed-", 0) == 0 && name.size() > suffix.size() &&
          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
        return e.path();
      }
    }
    return std::nullopt;
  }

  fs::path log;
  fs::path out;
  std::unique_ptr<ChildProcess> process;
  std::map<std::string, pid_t> pids;
};

TEST(Supervision, KilledChildIsNamedAtOnceAndTheRunIsStoppedAndRecorded) {
  TestDir dir;
  RunUnderTest run(dir.path(), "60", {"--pace", "50", "--no-plots"});  // 300 steps at 50 steps/s: 6 s
  ASSERT_TRUE(run.wait_live()) << slurp(run.log);
  const pid_t controller = run.pids.at("controller");
  ASSERT_EQ(::kill(controller, SIGKILL), 0);  // pma run's child, by the pid it printed
  const std::string named = "the controller (pid " + std::to_string(controller) + ") was killed by SIGKILL";
  EXPECT_TRUE(eventually([&] { return slurp(run.log).find(named) != std::string::npos; }, 2s)) << slurp(run.log);
  EXPECT_EQ(wait_exit(*run.process, 30s), 5) << slurp(run.log);  // a participant died
  EXPECT_TRUE(run.children_gone());
  // STOP (aborted: a participant was lost) ended the run: the plant's summary says `aborted` and why, and the monitor
  // kept the record beside, not in place.
  const auto record = run.record();
  ASSERT_TRUE(record.has_value()) << slurp(run.log);
  const auto summary = read_json(*record / "summary.json");
  EXPECT_EQ(summary["status"], "aborted");
  EXPECT_NE(summary["plant_summary"]["message"].get<std::string>().find("a participant of the run was lost"),
            std::string::npos)
      << summary.dump();
  EXPECT_LT(summary["plant_summary"]["steps"].get<int>(), 300);
  EXPECT_EQ(summary["plant_summary"]["safety"]["abort_step"], summary["plant_summary"]["steps"]);
  EXPECT_EQ(summary["plant_summary"]["safety"]["rejected_commands"]["unauthorised"], 0);
  EXPECT_NE(slurp(*record / "logs" / "plant.log").find("plant: shutting down"), std::string::npos);
  EXPECT_FALSE(fs::exists(run.out / kRun));
}

/// A killed plant under `pma run`: named, the others stopped, exit status 5. It sends no summary: the monitor sees it
/// go (liveliness) and records the run aborted at the plant's last state, which `pma run` waits for.
void expect_killed_plant_recorded(const fs::path& dir, const std::vector<std::string>& mode) {
  std::vector<std::string> extra{"--no-plots"};
  extra.insert(extra.end(), mode.begin(), mode.end());
  RunUnderTest run(dir, "69", extra);
  ASSERT_TRUE(run.wait_live()) << slurp(run.log);
  const pid_t plant = run.pids.at("plant");
  ASSERT_EQ(::kill(plant, SIGKILL), 0);
  const std::string named = "the plant (pid " + std::to_string(plant) + ") was killed by SIGKILL";
  EXPECT_TRUE(eventually([&] { return slurp(run.log).find(named) != std::string::npos; }, 2s)) << slurp(run.log);
  EXPECT_EQ(wait_exit(*run.process, 30s), 5) << slurp(run.log);
  EXPECT_TRUE(run.children_gone());
  const auto record = run.record();
  ASSERT_TRUE(record.has_value()) << slurp(run.log);
  ASSERT_TRUE(fs::exists(*record / "summary.json")) << slurp(run.log);
  const auto summary = read_json(*record / "summary.json");
  EXPECT_EQ(summary["status"], "aborted");
  EXPECT_TRUE(summary["plant_summary"].is_null());
  EXPECT_NE(summary["plant_lost"].get<std::string>().find("its plant"), std::string::npos) << summary.dump();
  ASSERT_EQ(summary["monitor"]["lost_peers"].size(), 1u) << summary.dump();
  EXPECT_EQ(summary["monitor"]["rows"].get<std::int64_t>(),
            summary["monitor"]["lost_peers"][0]["after_state"].get<std::int64_t>() + 1);
  EXPECT_TRUE(fs::exists(*record / "logs" / "plant.log"));
  EXPECT_NE(slurp(*record / "logs" / "monitor.log").find("monitor: shutting down"), std::string::npos);
}

/// A killed monitor under `pma run`: named, exit status 5; the plant ends the run aborted by its orchestrator, and
/// the monitor's recording keeps the rows it flushed.
void expect_killed_monitor_leaves_its_rows(const fs::path& dir, const std::vector<std::string>& mode) {
  std::vector<std::string> extra{"--no-plots"};
  extra.insert(extra.end(), mode.begin(), mode.end());
  RunUnderTest run(dir, "69", extra);
  ASSERT_TRUE(run.wait_live()) << slurp(run.log);
  const pid_t monitor = run.pids.at("monitor");
  // Killed once it has flushed some rows (it does every 0.5 s).
  const fs::path staged = run.out / ("." + kRun + ".recording-" + std::to_string(monitor)) / "trajectory.csv";
  ASSERT_TRUE(eventually(
      [&] {
        const std::string text = slurp(staged);
        return std::count(text.begin(), text.end(), '\n') >= 3;
      },
      20s));
  ASSERT_EQ(::kill(monitor, SIGKILL), 0);
  const std::string named = "the monitor (pid " + std::to_string(monitor) + ") was killed by SIGKILL";
  EXPECT_TRUE(eventually([&] { return slurp(run.log).find(named) != std::string::npos; }, 2s)) << slurp(run.log);
  EXPECT_EQ(wait_exit(*run.process, 30s), 5) << slurp(run.log);
  EXPECT_TRUE(run.children_gone());
  // Its recording, moved beside the run's place by `pma run`, with the children's logs.
  const auto record = run.record();
  ASSERT_TRUE(record.has_value()) << slurp(run.log);
  const std::string plant_log = slurp(*record / "logs" / "plant.log");
  EXPECT_NE(plant_log.find("by its orchestrator: a participant of the run was lost"), std::string::npos) << plant_log;
  EXPECT_FALSE(fs::exists(*record / "summary.json")) << "the monitor was killed before the plant's summary";
  const std::string csv = slurp(*record / "trajectory.csv");
  ASSERT_FALSE(csv.empty()) << *record;
  EXPECT_EQ(csv.back(), '\n') << "every row written is whole";
}

// The plant, then the monitor, killed under `pma run`, in lockstep and in real time (one run after the other on
// one domain). The controller: KilledChildIsNamedAtOnceAndTheRunIsStoppedAndRecorded above, and in real time here.
TEST(Supervision, KilledPlantOrMonitorIsNamedAndTheRunRecordedAsFarAsItCanBe) {
  TestDir dir;
  expect_killed_plant_recorded(dir.path() / "ls_plant", {"--pace", "50"});
  expect_killed_monitor_leaves_its_rows(dir.path() / "ls_monitor", {"--pace", "50"});
  // Real time, the plant or the monitor killed: the watchdog allows half a second without a command (25 ticks), not
  // three ticks, which a loaded 2-core machine can miss now and then; it is not the subject here.
  const std::vector<std::string> real_time{"--mode", "realtime", "--time-scale",
                                           "2",      "--set",    "plant.safety.command_timeout_periods=25"};
  expect_killed_plant_recorded(dir.path() / "rt_plant", real_time);
  expect_killed_monitor_leaves_its_rows(dir.path() / "rt_monitor", real_time);
  // Real time, the controller killed: the orchestrator's STOP or the plant's watchdog ends the run, aborted.
  RunUnderTest run(dir.path() / "rt_controller", "69", {"--mode", "realtime", "--time-scale", "2", "--no-plots"});
  ASSERT_TRUE(run.wait_live()) << slurp(run.log);
  ASSERT_EQ(::kill(run.pids.at("controller"), SIGKILL), 0);
  EXPECT_EQ(wait_exit(*run.process, 30s), 5) << slurp(run.log);
  EXPECT_TRUE(run.children_gone());
  const auto record = run.record();
  ASSERT_TRUE(record.has_value()) << slurp(run.log);
  const auto summary = read_json(*record / "summary.json");
  EXPECT_EQ(summary["status"], "aborted");
  EXPECT_EQ(summary["plant_summary"]["safety"]["abort_step"], summary["plant_summary"]["steps"]);
}

/// SIGINT and SIGTERM: exit 130 and 143, the run recorded as `interrupted` with every log complete, every child gone
/// within 2 s of the signal.
void expect_interrupted_by(int signal, const std::string& domain, int code) {
  TestDir dir;
  RunUnderTest run(dir.path(), domain, {"--pace", "50"});
  ASSERT_TRUE(run.wait_live()) << slurp(run.log);
  const auto signalled = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(run.process->pid(), signal), 0);
  EXPECT_TRUE(eventually([&] { return !run.process->running() && run.children_gone(); }, 2s))
      << "not every process stopped within 2 s of the signal:\n"
      << slurp(run.log);
  EXPECT_EQ(wait_exit(*run.process, 30s), code) << slurp(run.log);
  EXPECT_TRUE(run.children_gone());
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, 30s);
  const auto record = run.record();
  ASSERT_TRUE(record.has_value()) << slurp(run.log);
  const auto summary = read_json(*record / "summary.json");
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_EQ(summary["plant_summary"]["status"], "interrupted");
  EXPECT_EQ(summary["monitor"]["rows"].get<int>(), summary["plant_summary"]["steps"].get<int>() + 1);
  for (const char* role : {"plant", "controller", "monitor"}) {
    EXPECT_NE(slurp(*record / "logs" / (std::string(role) + ".log")).find(std::string(role) + ": shutting down"),
              std::string::npos)
        << role << " log incomplete";
  }
  EXPECT_NE(slurp(run.log).find("interrupted by " + std::string(signal == SIGINT ? "SIGINT" : "SIGTERM")),
            std::string::npos)
      << slurp(run.log);
  EXPECT_FALSE(fs::exists(run.out / kRun));  // not a run that ran to its end
}

TEST(Supervision, SigintStopsTheRunRecordedAsInterruptedWith130) { expect_interrupted_by(SIGINT, "61", 130); }

TEST(Supervision, SigtermStopsTheRunRecordedAsInterruptedWith143) { expect_interrupted_by(SIGTERM, "62", 143); }

TEST(Supervision, DivergedRunExitsWithItsCodeAndItsFilesInPlace) {
  TestDir dir;
  const fs::path open_loop = source_dir() / "scenarios" / "01_open_loop.yaml";
  const std::vector<std::string> diverging{"--set", "plant.divergence_bound=0.5", "--no-plots", "--out",
                                           (dir.path() / "out").string()};
  std::vector<std::string> run{"run", open_loop.string(), "--domain", "63"};
  run.insert(run.end(), diverging.begin(), diverging.end());
  EXPECT_EQ(run_pma(run, dir.path() / "run.log"), 3) << slurp(dir.path() / "run.log");
  EXPECT_EQ(read_json(dir.path() / "out" / "01_open_loop" / "summary.json")["status"], "diverged");
  std::vector<std::string> simulate{"simulate", open_loop.string(), "-q"};
  simulate.insert(simulate.end(), diverging.begin(), diverging.end());
  EXPECT_EQ(run_pma(simulate, dir.path() / "simulate.log"), 3) << slurp(dir.path() / "simulate.log");
}

TEST(Supervision, FailedRunLeavesThePreviousGoodRecordOfItsIdByteIdentical) {
  TestDir dir;
  {
    RunUnderTest good(dir.path(), "64", {"--no-plots"});
    ASSERT_EQ(wait_exit(*good.process, 120s), 0) << slurp(good.log);
  }
  const fs::path place = dir.path() / "out" / kRun;
  const std::string csv = slurp(place / "trajectory.csv");
  const std::string summary = slurp(place / "summary.json");
  const std::string plant_log = slurp(place / "logs" / "plant.log");
  ASSERT_EQ(read_json(place / "summary.json")["status"], "ok");

  // The same id again, and its plant killed mid-run: no summary can come.
  RunUnderTest failed(dir.path(), "65", {"--pace", "50", "--no-plots"});
  ASSERT_TRUE(failed.wait_live()) << slurp(failed.log);
  ASSERT_EQ(::kill(failed.pids.at("plant"), SIGKILL), 0);
  EXPECT_EQ(wait_exit(*failed.process, 30s), 5) << slurp(failed.log);

  EXPECT_TRUE(slurp(place / "trajectory.csv") == csv);
  EXPECT_TRUE(slurp(place / "summary.json") == summary);
  EXPECT_TRUE(slurp(place / "logs" / "plant.log") == plant_log);
  const auto record = failed.record();
  ASSERT_TRUE(record.has_value()) << slurp(failed.log);
  // No summary came: the monitor saw the plant go and recorded the run aborted at its last state (u = d = 0 there).
  EXPECT_EQ(read_json(*record / "summary.json")["status"], "aborted");
  const std::string partial = slurp(*record / "trajectory.csv");
  const std::string upto_last = partial.substr(0, partial.rfind('\n', partial.size() - 2) + 1);
  EXPECT_EQ(csv.compare(0, upto_last.size(), upto_last), 0) << "the partial trajectory is a prefix of the good one";
  EXPECT_LT(partial.size(), csv.size());
  EXPECT_NE(slurp(*record / "logs" / "controller.log").find("controller: shutting down"), std::string::npos);
}

/// The Fast DDS shared-memory files a process holds the lock of (/proc/locks names the holder's pid and the lock
/// file's inode), with what each lock guards: the segment or port of the same name, a port's mutex.
std::set<std::string> shm_files_of(pid_t pid) {
  std::set<unsigned long> inodes;
  std::ifstream locks("/proc/locks");
  for (std::string line; std::getline(locks, line);) {
    std::smatch m;
    if (line.find("->") == std::string::npos &&
        std::regex_search(line, m, std::regex(R"(FLOCK\s+\S+\s+\S+\s+(\d+)\s+[0-9a-f]+:[0-9a-f]+:(\d+))")) &&
        std::stol(m[1].str()) == pid) {
      inodes.insert(std::stoul(m[2].str()));
    }
  }
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    struct stat st {};
    const std::string name = e.path().filename().string();
    if (name.rfind("fastrtps_", 0) != 0 || ::stat(e.path().c_str(), &st) != 0 || inodes.count(st.st_ino) == 0) continue;
    const std::string guarded = name.substr(0, name.size() - 3);  // "_el", "_sl"
    for (const std::string& f : {name, guarded, "sem." + guarded + "_mutex"}) {
      if (fs::exists("/dev/shm/" + f)) files.insert(f);
    }
  }
  return files;
}

/// Newest modification of these files, in seconds ago.
double youngest_age_s(const std::set<std::string>& files) {
  double age = 1e9;
  for (const auto& f : files) {
    std::error_code ec;
    const auto t = fs::last_write_time("/dev/shm/" + f, ec);
    if (!ec) age = std::min(age, std::chrono::duration<double>(fs::file_time_type::clock::now() - t).count());
  }
  return age;
}

TEST(ShmReclaim, KilledParticipantsSegmentsAreReclaimedByTheNextOneAndALiveOnesStay) {
  TestDir dir;
  // Each alone on a domain of its own, so that no live peer of the killed one watches (and removes) its segment.
  auto live = start_pma({"plant", "--domain", "66"}, dir.path() / "live.log");
  auto dead = start_pma({"controller", "--domain", "67"}, dir.path() / "dead.log");
  std::set<std::string> live_files, dead_files;
  const auto segment_of = [](const std::set<std::string>& files) {
    return std::count_if(files.begin(), files.end(),
                         [](const std::string& f) { return std::regex_match(f, std::regex("fastrtps_[0-9a-f]{16}")); });
  };
  // Each has its segment, and its set of files no longer grows (its ports are open).
  std::set<std::string> seen;
  ASSERT_TRUE(eventually(
      [&] {
        live_files = shm_files_of(live->pid());
        dead_files = shm_files_of(dead->pid());
        const bool settled = segment_of(live_files) == 1 && segment_of(dead_files) == 1 && dead_files == seen;
        seen = dead_files;
        if (!settled) std::this_thread::sleep_for(300ms);
        return settled;
      },
      30s));
  dead->kill();
  // Nobody is left to remove them: they stay, until the reclaimer judges them old enough (2 s).
  ASSERT_TRUE(eventually([&] { return youngest_age_s(dead_files) > 2.5; }, 10s));
  for (const auto& f : dead_files) ASSERT_TRUE(fs::exists("/dev/shm/" + f)) << f << " went before the reclaim";

  auto next = start_pma({"plant", "--domain", "68"}, dir.path() / "next.log");
  std::set<std::string> next_files;
  ASSERT_TRUE(eventually(
      [&] {
        next_files = shm_files_of(next->pid());
        return segment_of(next_files) == 1;
      },
      30s));
  for (const auto& f : dead_files) EXPECT_FALSE(fs::exists("/dev/shm/" + f)) << f << " of the killed one stays";
  for (const auto& f : live_files) EXPECT_TRUE(fs::exists("/dev/shm/" + f)) << f << " of the live one went";

  // A clean exit releases everything a participant had.
  EXPECT_TRUE(live->stop(5s));
  EXPECT_TRUE(next->stop(5s));
  for (const auto& f : live_files) EXPECT_FALSE(fs::exists("/dev/shm/" + f)) << f << " left by a clean exit";
  for (const auto& f : next_files) EXPECT_FALSE(fs::exists("/dev/shm/" + f)) << f << " left by a clean exit";
}

}  // namespace
}  // namespace pma::system_test
