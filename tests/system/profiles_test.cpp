// Fast DDS XML profiles and discovery servers chosen by --dds-profile, FASTRTPS_DEFAULT_PROFILES_FILE and
// ROS_DISCOVERY_SERVER: lockstep runs through them are bit-identical to `pma simulate`, every process of a run takes
// the same choice, and a bad choice is exit status 2 before any participant starts. Loopback only.
#include <gtest/gtest.h>

#include <cstdlib>

#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 110..117 for this file; every test has its own. A discovery server listens on 6000 + its test's
// domain id: below every RTPS well-known port (7400 and up), so it meets no participant of another test.

const fs::path kScenario = source_dir() / "scenarios" / "03_pma_reference_1.yaml";

fs::path shipped_profile(const std::string& name) { return source_dir() / "profiles" / (name + ".xml"); }

/// Sets an environment variable for the processes the test starts, and restores its absence at the end.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

/// `pma run` of the scenario with `extra` options, then `pma simulate` of it: the trajectories and ISEs are equal.
void expect_run_identical_to_simulate(const TestDir& dir, const std::string& domain,
                                      const std::vector<std::string>& extra, const std::string& out = "dds") {
  const std::string name = kScenario.stem().string();
  ASSERT_EQ(run_pma({"simulate", kScenario.string(), "--no-plots", "-q", "--out", (dir.path() / "sim").string()},
                    dir.path() / "sim.log"),
            0);
  std::vector<std::string> args{"run",   kScenario.string(),         "--domain", domain, "--no-plots",
                                "--out", (dir.path() / out).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  const fs::path log = dir.path() / (out + ".log");
  ASSERT_EQ(run_pma(args, log), 0) << slurp(log);
  const std::string sim_csv = slurp(dir.path() / "sim" / name / "trajectory.csv");
  ASSERT_FALSE(sim_csv.empty());
  EXPECT_TRUE(sim_csv == slurp(dir.path() / out / name / "trajectory.csv"));
  const auto sim = read_json(dir.path() / "sim" / name / "summary.json");
  const auto dds = read_json(dir.path() / out / name / "summary.json");
  EXPECT_EQ(sim["metrics"]["ise"].get<double>(), dds["metrics"]["ise"].get<double>());
  EXPECT_EQ(sim["metrics"]["ise"].get<double>(), dds["plant_summary"]["ise"].get<double>());
}

TEST(Profiles, UdpOnlyProfileRunIsBitIdenticalToSimulate) {
  TestDir dir;
  expect_run_identical_to_simulate(dir, "110",
                                   {"--dds-profile", "pma_udp_loopback@" + shipped_profile("udp_only").string()});
}

TEST(Profiles, InitialPeersProfileWithoutMulticastRunIsBitIdenticalToSimulate) {
  TestDir dir;
  expect_run_identical_to_simulate(dir, "111", {"--dds-profile", shipped_profile("initial_peers").string()});
}

TEST(Profiles, DiscoveryServerRunIsBitIdenticalToSimulate) {
  TestDir dir;
  constexpr int kDomain = 112;
  const std::string port = std::to_string(6000 + kDomain);
  // The server `fastdds discovery` starts, started directly: stopping that wrapper by PID would leave it running.
  auto server = std::make_unique<ChildProcess>("/usr/bin/fast-discovery-server",
                                               std::vector<std::string>{"-i", "0", "-l", "127.0.0.1", "-p", port},
                                               dir.path() / "server.log");
  const ScopedEnv servers("ROS_DISCOVERY_SERVER", "127.0.0.1:" + port);
  // The built-in loopback transport, made a client of the server (the profile path is covered below and in
  // tests/transport/profiles_test.cpp, which also shows that nothing matches without the server).
  expect_run_identical_to_simulate(dir, std::to_string(kDomain), {"--transport", "loopback"});
  expect_run_identical_to_simulate(dir, std::to_string(kDomain),
                                   {"--dds-profile", "pma_udp_loopback@" + shipped_profile("udp_only").string()},
                                   "dds_profile");
  EXPECT_TRUE(server->running()) << slurp(dir.path() / "server.log");
  server->stop(2s);
}

TEST(Profiles, TheProfilesFileVariableIsHonouredByEveryProcessOfARun) {
  TestDir dir;
  write_shifted_ports_profile(dir.path() / "shifted.xml", true);
  const ScopedEnv file("FASTRTPS_DEFAULT_PROFILES_FILE", (dir.path() / "shifted.xml").string());
  expect_run_identical_to_simulate(dir, "113", {});
}

TEST(Profiles, AProfileNamedWithTheOptionReachesEveryProcessOfARun) {
  TestDir dir;
  write_shifted_ports_profile(dir.path() / "shifted.xml", false);
  expect_run_identical_to_simulate(dir, "114",
                                   {"--dds-profile", "shifted_ports@" + (dir.path() / "shifted.xml").string()});
}

/// Runs `pma args...` and expects exit status 2 with one `error:` line holding every one of `names`.
void expect_usage_error(const TestDir& dir, const std::vector<std::string>& args,
                        const std::vector<std::string>& names) {
  const fs::path log = dir.path() / "error.log";
  fs::remove(log);
  EXPECT_EQ(run_pma(args, log, 30s), 2) << slurp(log);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("error: "), std::string::npos) << text;
  for (const std::string& name : names) EXPECT_NE(text.find(name), std::string::npos) << name << " in:\n" << text;
  EXPECT_EQ(text.find("participants:"), std::string::npos) << "a participant started:\n" << text;
}

TEST(Profiles, AMissingMalformedOrUnknownProfileIsExitStatusTwoNamingIt) {
  TestDir dir;
  const fs::path missing = dir.path() / "missing.xml";
  const fs::path malformed = dir.path() / "malformed.xml";
  std::ofstream(malformed) << "<dds>\n  <profiles>\n    <participant profile_name=\"a\">\n  </profiles>\n</dds>\n";
  const fs::path refused = dir.path() / "refused.xml";
  std::ofstream(refused) << "<dds><profiles><participant profile_name=\"a\"><rtps><no_such_setting/></rtps>"
                            "</participant></profiles></dds>\n";
  const std::string udp_only = shipped_profile("udp_only").string();
  for (const std::string command : {"run", "plant", "controller", "monitor", "worker"}) {
    SCOPED_TRACE(command);
    std::vector<std::string> base{command};
    if (command == "run") base.push_back(kScenario.string());
    base.insert(base.end(), {"--domain", "115", "--dds-profile"});
    auto with = [&](const std::string& choice) {
      std::vector<std::string> args = base;
      args.push_back(choice);
      return args;
    };
    expect_usage_error(dir, with(missing.string()), {missing.string(), "no such file"});
    expect_usage_error(dir, with(malformed.string()), {malformed.string(), "not well-formed XML", "Line number=3"});
    expect_usage_error(dir, with(refused.string()), {refused.string(), "Fast DDS refused"});
    expect_usage_error(dir, with("no_such_profile@" + udp_only),
                       {udp_only, "no participant profile named 'no_such_profile'", "pma_udp_only"});
  }
  {
    const ScopedEnv file("FASTRTPS_DEFAULT_PROFILES_FILE", missing.string());
    expect_usage_error(dir, {"plant", "--domain", "115"}, {missing.string(), "FASTRTPS_DEFAULT_PROFILES_FILE"});
  }
  {
    const ScopedEnv servers("ROS_DISCOVERY_SERVER", "not a server list");
    expect_usage_error(dir, {"plant", "--domain", "115"}, {"ROS_DISCOVERY_SERVER", "not a server list"});
  }
}

}  // namespace
}  // namespace pma::system_test
