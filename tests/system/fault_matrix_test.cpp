// The fault matrix over long-lived services (docs/dds.md, "Lost peers"): a plant, a controller, a monitor or an
// injector killed with SIGKILL in the middle of a lockstep or a real-time run, the test playing the run's
// orchestrator. What each survivor does, and what the record says, are checked; the survivors keep serving and stop
// within 2 s of SIGTERM. (`pma run` with a killed child: supervision_test.cpp; a killed controller in real time and
// lockstep with the plant's timeouts: safety_test.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <optional>
#include <thread>

#include "dds_support.hpp"
#include "scenario/scenario.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 220..226 for this file; every test has its own.
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";
// A real-time run whose subject is another peer's loss: its watchdog allows half a second without a command
// (50 ticks), not three, which a loaded 2-core machine can miss now and then (the watchdog has tests of its own).
Scenario tolerant_real_time() { return load_scenario(kPma1, {"plant.safety.command_timeout_periods=50"}); }

/// A plant, a controller and a monitor serving one run id on one domain, and the test as its orchestrator.
struct Services {
  Services(const fs::path& folder, int domain, const std::string& run, std::vector<std::string> plant_extra = {})
      : dir(folder), out(folder / "out"), id(run) {
    const std::string d = std::to_string(domain);
    std::vector<std::string> plant_args{"plant", "--domain", d, "--run", id};
    plant_args.insert(plant_args.end(), plant_extra.begin(), plant_extra.end());
    plant = start_pma(plant_args, dir / "plant.log");
    controller = start_pma({"controller", "--domain", d, "--run", id}, dir / "controller.log");
    monitor = start_pma({"monitor", "--domain", d, "--run", id, "--out", out.string(), "--no-plots", "--no-status"},
                        dir / "monitor.log");
    observer = std::make_unique<Observer>(domain);
  }

  /// Every service matched the test's START writer, and the plant its summary reader.
  bool ready() const {
    return observer->episode->matches().wait_for(3, 20s) && observer->summary_reader->matches().wait_for(1, 20s);
  }

  /// The monitor's record of the run once it ended without completing: OUT/<run>.failed-.../ with its summary.json.
  std::optional<fs::path> failed_record() const {
    if (!fs::exists(out)) return std::nullopt;
    for (const auto& e : fs::directory_iterator(out)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(id + ".failed-", 0) == 0 && fs::exists(e.path() / "summary.json")) return e.path();
    }
    return std::nullopt;
  }

  std::string log(const std::string& role) const { return slurp(dir / (role + ".log")); }

  /// SIGTERM to every live service: each is gone within 2 s.
  void expect_survivors_stop_within_2s(std::initializer_list<ChildProcess*> survivors) const {
    for (ChildProcess* p : survivors) {
      ASSERT_TRUE(p->running()) << "a survivor died";
      ::kill(p->pid(), SIGTERM);
    }
    for (ChildProcess* p : survivors) {
      EXPECT_TRUE(eventually([&] { return !p->running(); }, 2s)) << "not stopped within 2 s of SIGTERM";
    }
  }

  fs::path dir, out;
  std::string id;
  std::unique_ptr<ChildProcess> plant, controller, monitor;
  std::unique_ptr<Observer> observer;
};

/// A killed plant: the controller ends the run, the monitor records it aborted at the plant's last state.
void expect_plant_loss_is_recorded(Services& s, const Scenario& scenario, const msg::EpisodeControl& start) {
  ASSERT_TRUE(s.ready()) << s.log("plant");
  ASSERT_TRUE(s.observer->episode->write(start));
  const std::int64_t at_kill = s.observer->wait_state(60);
  ASSERT_GE(at_kill, 60) << s.log("plant");
  s.plant->kill();
  // The liveliness lease (2 s), then the record.
  ASSERT_TRUE(eventually([&] { return s.failed_record().has_value(); }, 15s)) << s.log("monitor");
  const fs::path record = *s.failed_record();
  const auto summary = read_json(record / "summary.json");
  EXPECT_EQ(summary["status"], "aborted");
  EXPECT_TRUE(summary["plant_summary"].is_null()) << "the plant never said how the run ended";
  const std::string why = summary["plant_lost"].get<std::string>();
  EXPECT_NE(why.find("is gone (it left, or gave no sign of life within its liveliness lease)"), std::string::npos)
      << why;
  ASSERT_EQ(summary["monitor"]["lost_peers"].size(), 1u) << summary.dump(2);
  const auto& lost = summary["monitor"]["lost_peers"][0];
  EXPECT_EQ(lost["role"], "plant");
  const std::int64_t last = lost["after_state"].get<std::int64_t>();
  EXPECT_GE(last, at_kill);
  EXPECT_LT(last, scenario.steps);
  // Rows 0..last: the last state the plant published ends the record, where the plant stays.
  EXPECT_EQ(summary["monitor"]["rows"].get<std::int64_t>(), last + 1);
  const std::string csv = slurp(record / "trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), last + 2) << "a header and rows 0.." << last;
  EXPECT_EQ(why, "aborted after step " + std::to_string(last) + ": its plant " +
                     lost["participant"].get<std::string>() +
                     " is gone (it left, or gave no sign of life within its liveliness lease) and sent no summary; the "
                     "monitor ended the "
                     "record at its last state");
  EXPECT_TRUE(summary["monitor"]["ise_matches_plant"].is_null());
  EXPECT_TRUE(eventually(
      [&] {
        const std::string text = s.log("controller");
        return text.find("run " + s.id + ": its plant " + lost["participant"].get<std::string>() +
                         " is gone (it left, or gave no sign of life within its liveliness lease)") !=
                   std::string::npos &&
               text.find("the run ends here") != std::string::npos;
      },
      10s))
      << s.log("controller");
  s.expect_survivors_stop_within_2s({s.controller.get(), s.monitor.get()});
}

TEST(FaultMatrix, LockstepPlantKilledEndsTheControllersRunAndTheMonitorRecordsItAborted) {
  TestDir dir;
  Services s(dir.path(), 220, "ls_plant");
  const Scenario scenario = load_scenario(kPma1);  // 300 steps at 100 steps/s: 3 s
  expect_plant_loss_is_recorded(s, scenario, start_message(s.id, scenario, 100.0));
}

TEST(FaultMatrix, RealTimePlantKilledEndsTheControllersRunAndTheMonitorRecordsItAborted) {
  TestDir dir;
  Services s(dir.path(), 221, "rt_plant");
  const Scenario scenario = tolerant_real_time();  // 300 ticks of 10 ms
  expect_plant_loss_is_recorded(s, scenario, net::episode_start(s.id, scenario_to_json(scenario).dump(), false));
}

// Lockstep, the controller killed: the plant learns it from liveliness and ends the run aborted at its step long
// before its 30 s command timeout; the monitor records the plant's summary.
TEST(FaultMatrix, LockstepControllerKilledAbortsTheRunAtOnceAndTheMonitorRecordsIt) {
  TestDir dir;
  Services s(dir.path(), 222, "ls_controller", {"--command-timeout-ms", "30000"});
  const Scenario scenario = load_scenario(kPma1);
  ASSERT_TRUE(s.ready()) << s.log("plant");
  ASSERT_TRUE(s.observer->episode->write(start_message(s.id, scenario, 100.0)));
  const std::int64_t at_kill = s.observer->wait_state(60);
  ASSERT_GE(at_kill, 60) << s.log("plant");
  const auto killed = std::chrono::steady_clock::now();
  s.controller->kill();
  const auto summary = s.observer->wait_summary(20s);
  ASSERT_TRUE(summary.has_value()) << s.log("plant");
  EXPECT_LT(std::chrono::steady_clock::now() - killed, 20s) << "the command timeout would have taken 30 s";
  EXPECT_EQ(std::string(net::to_string(summary->status())), "aborted");
  const std::int64_t k = summary->abort_step();
  EXPECT_EQ(k, static_cast<std::int64_t>(summary->steps()));
  EXPECT_GE(k, at_kill);
  const std::string message = summary->message().to_string();
  EXPECT_EQ(message.rfind("aborted at step " + std::to_string(k) +
                              " (t = " + shortest(static_cast<double>(k) * scenario.h) + " s): its controller ",
                          0),
            0u)
      << message;
  EXPECT_NE(message.find(
                " is gone (it left, or gave no sign of life within its liveliness lease); the plant stays at state " +
                std::to_string(k)),
            std::string::npos)
      << message;
  ASSERT_TRUE(eventually([&] { return s.failed_record().has_value(); }, 15s)) << s.log("monitor");
  const auto recorded = read_json(*s.failed_record() / "summary.json");
  EXPECT_EQ(recorded["status"], "aborted");
  EXPECT_EQ(recorded["plant_summary"]["message"], message);
  EXPECT_EQ(recorded["monitor"]["rows"].get<std::int64_t>(), k + 1);
  EXPECT_EQ(recorded["monitor"]["ise_matches_plant"], true);
  s.expect_survivors_stop_within_2s({s.plant.get(), s.monitor.get()});
}

// The monitor killed: the run is not the monitor's to stop (standalone, no monitor was required): it completes,
// the plant notes the lost monitor, and the dead monitor's staged trajectory keeps complete rows up to its end.
void expect_monitor_loss_leaves_the_run(Services& s, const Scenario& scenario, const msg::EpisodeControl& start) {
  ASSERT_TRUE(s.ready()) << s.log("plant");
  ASSERT_TRUE(s.observer->episode->write(start));
  ASSERT_GE(s.observer->wait_state(50), 50) << s.log("plant");
  const pid_t monitor_pid = s.monitor->pid();
  s.monitor->kill();
  const auto summary = s.observer->wait_summary(30s);
  ASSERT_TRUE(summary.has_value()) << s.log("plant");
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(static_cast<std::int64_t>(summary->steps()), scenario.steps);
  EXPECT_TRUE(eventually(
      [&] {
        return s.log("plant").find(
                   "the monitor is gone (it left, or gave no sign of life within its liveliness lease)") !=
               std::string::npos;
      },
      10s))
      << s.log("plant");
  const fs::path staged = s.out / ("." + s.id + ".recording-" + std::to_string(monitor_pid)) / "trajectory.csv";
  const std::string csv = slurp(staged);
  ASSERT_FALSE(csv.empty()) << staged << " not found or empty\n" << s.log("monitor");
  EXPECT_EQ(csv.back(), '\n') << "every row written is whole";
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 2) << "the header and the rows flushed before the kill";
  s.expect_survivors_stop_within_2s({s.plant.get(), s.controller.get()});
}

TEST(FaultMatrix, LockstepMonitorKilledLeavesTheRunToCompleteAndItsRowsOnDisk) {
  TestDir dir;
  Services s(dir.path(), 223, "ls_monitor");
  const Scenario scenario = load_scenario(kPma1);
  expect_monitor_loss_leaves_the_run(s, scenario, start_message(s.id, scenario, 50.0));  // 300 steps at 50/s: 6 s
}

TEST(FaultMatrix, RealTimeMonitorKilledLeavesTheRunToCompleteAndItsRowsOnDisk) {
  TestDir dir;
  Services s(dir.path(), 225, "rt_monitor");
  const Scenario scenario = tolerant_real_time();  // 300 ticks of 20 ms: 6 s
  expect_monitor_loss_leaves_the_run(s, scenario,
                                     net::episode_start(s.id, scenario_to_json(scenario).dump(), false, 2.0));
}

// An injector killed while it waits for the plant's answer: the run is unaffected and completes.
void expect_injector_loss_leaves_the_run(Services& s, int domain, const Scenario& scenario,
                                         const msg::EpisodeControl& start) {
  ASSERT_TRUE(s.ready()) << s.log("plant");
  ASSERT_TRUE(s.observer->episode->write(start));
  ASSERT_GE(s.observer->wait_state(20), 20) << s.log("plant");
  auto injector = start_pma({"disturb", "--domain", std::to_string(domain), "--run", s.id, "--profile", "step",
                             "--window", "2.0:2.5", "--amplitude", "0.1"},
                            s.dir / "disturb.log");
  std::this_thread::sleep_for(100ms);
  injector->kill();
  const auto summary = s.observer->wait_summary(30s);
  ASSERT_TRUE(summary.has_value()) << s.log("plant");
  EXPECT_EQ(std::string(net::to_string(summary->status())), "ok") << summary->message().to_string();
  EXPECT_EQ(static_cast<std::int64_t>(summary->steps()), scenario.steps);
  s.expect_survivors_stop_within_2s({s.plant.get(), s.controller.get(), s.monitor.get()});
}

TEST(FaultMatrix, LockstepInjectorKilledMidRequestLeavesTheRunToComplete) {
  TestDir dir;
  Services s(dir.path(), 224, "ls_injector");
  const Scenario scenario = load_scenario(kPma1);
  expect_injector_loss_leaves_the_run(s, 224, scenario, start_message(s.id, scenario, 100.0));
}

TEST(FaultMatrix, RealTimeInjectorKilledMidRequestLeavesTheRunToComplete) {
  TestDir dir;
  Services s(dir.path(), 226, "rt_injector");
  const Scenario scenario = tolerant_real_time();
  expect_injector_loss_leaves_the_run(s, 226, scenario,
                                      net::episode_start(s.id, scenario_to_json(scenario).dump(), false));
}

}  // namespace
}  // namespace pma::system_test
