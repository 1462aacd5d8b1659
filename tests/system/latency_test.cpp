// --emulate-latency (PMA_EMULATED_LATENCY_US): every received DDS message is handed on that late, in the process
// and in the ones it starts; lockstep numbers do not change, a real-time loop sees its commands late.
#include <gtest/gtest.h>

#include <cstdlib>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 180..189 for this file; every test has its own. Loopback UDP only (127.0.0.1).
const fs::path kPma1 = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

nlohmann::json run_summary(const TestDir& dir, const std::string& tag, std::vector<std::string> extra) {
  std::vector<std::string> args{"run",
                                kPma1.string(),
                                "--set",
                                "t_final=0.5",
                                "--transport",
                                "loopback",
                                "--no-plots",
                                "--run-id",
                                tag,
                                "--out",
                                (dir.path() / "out").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const fs::path log = dir.path() / (tag + ".log");
  EXPECT_EQ(run_pma(args, log), 0) << slurp(log);
  return read_json(dir.path() / "out" / tag / "summary.json");
}

TEST(EmulatedLatency, LockstepStepsTakeTwoLatenciesAndGiveTheSameNumbers) {
  TestDir dir;
  const auto plain = run_summary(dir, "plain", {"--domain", "180"});
  // 3 ms on every message: a lockstep step is a state to the controller and a command back, >= 6 ms. `pma run`
  // hands the setting to the plant and controller it starts through the environment only, so the step time also
  // shows that they inherited it.
  const auto delayed = run_summary(dir, "delayed", {"--domain", "181", "--emulate-latency", "3000"});
  const auto& p = plain["plant_summary"];
  const auto& d = delayed["plant_summary"];
  ASSERT_EQ(p["status"], "ok");
  ASSERT_EQ(d["status"], "ok");
  EXPECT_EQ(p["steps"].get<int>(), 50);
  EXPECT_EQ(d["steps"].get<int>(), 50);
  EXPECT_EQ(p["ise"].get<double>(), d["ise"].get<double>());  // to the last bit
  EXPECT_EQ(plain["metrics"]["ise"].get<double>(), delayed["metrics"]["ise"].get<double>());
  EXPECT_TRUE(slurp(dir.path() / "out" / "plain" / "trajectory.csv") ==
              slurp(dir.path() / "out" / "delayed" / "trajectory.csv"));
  EXPECT_GE(d["loop"]["period_p50_us"].get<double>(), 6000.0);
  EXPECT_GE(d["wall_time_s"].get<double>(), 50 * 0.006);
  // Without it a step is a fraction of that (~0.2 ms over loopback UDP on an idle machine).
  EXPECT_LT(p["loop"]["period_p50_us"].get<double>(), 6000.0);
}

TEST(EmulatedLatency, RealTimeCommandsArriveLateOnceTheRoundTripPassesTheDeadline) {
  TestDir dir;
  // Period 10 ms, deadline 5 ms; a round trip >= 6 ms: every command is late, none missing (it still arrives
  // within the period).
  const auto s = run_summary(
      dir, "realtime", {"--domain", "182", "--mode", "realtime", "--deadline", "0.5", "--emulate-latency", "3000"});
  const auto& loop = s["plant_summary"]["loop"];
  EXPECT_GE(loop["late_commands"].get<int>(), 45) << loop.dump();
  EXPECT_LE(loop["missing_commands"].get<int>(), 5) << loop.dump();
}

TEST(EmulatedLatency, BadValuesAreRefusedWithTheReason) {
  TestDir dir;
  const fs::path shm_log = dir.path() / "shm.log";
  EXPECT_NE(run_pma({"plant", "--domain", "183", "--emulate-latency", "100"}, shm_log, 30s), 0);
  EXPECT_NE(slurp(shm_log).find("use --transport loopback or network, not shm"), std::string::npos) << slurp(shm_log);

  const fs::path range_log = dir.path() / "range.log";
  EXPECT_NE(run_pma({"plant", "--domain", "183", "--emulate-latency", "-1"}, range_log, 30s), 0);
  EXPECT_NE(slurp(range_log).find("--emulate-latency"), std::string::npos) << slurp(range_log);

  ::setenv("PMA_EMULATED_LATENCY_US", "12x", 1);  // inherited by the child started next
  const fs::path env_log = dir.path() / "env.log";
  const int code = run_pma({"plant", "--domain", "183", "--transport", "loopback"}, env_log, 30s);
  ::unsetenv("PMA_EMULATED_LATENCY_US");
  EXPECT_NE(code, 0);
  EXPECT_NE(slurp(env_log).find("PMA_EMULATED_LATENCY_US: expected microseconds, an integer from 0 to 1000000, "
                                "got '12x'"),
            std::string::npos)
      << slurp(env_log);
}

}  // namespace
}  // namespace pma::system_test
