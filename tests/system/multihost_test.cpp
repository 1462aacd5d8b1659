// Participants on different hosts of a network where multicast does not pass, each host a network namespace
// (netns_support.hpp): discovery through one or two `fastdds discovery` servers, or through initial peers; lockstep
// runs on services bit-identical to `pma simulate`, a runtime disturbance at exactly its steps, a tuning campaign
// over remote workers equal to a local one, and bounded waits when nothing is reachable (docs/dds.md, "Across
// hosts"). Every participant uses UDP only: /dev/shm is shared by every namespace, and shared memory would carry
// what the network does not.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <set>

#include "campaign_support.hpp"
#include "netns_support.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 80..85 for this file; every test has its own. Inside the namespaces, a discovery server listens on the
// usual 11811: no other test can reach it there.

const fs::path kScenario = source_dir() / "scenarios" / "03_pma_reference_1.yaml";
const std::string kServerPort = "11811";
constexpr auto kPromise = 2s;  // every participant leaves within 2 s of SIGTERM

std::string udp_only() { return (source_dir() / "profiles" / "udp_only.xml").string(); }
std::string discovery_client() { return (source_dir() / "profiles" / "discovery_client.xml").string(); }

std::string seconds_text(std::chrono::steady_clock::duration d) {
  return std::to_string(std::chrono::duration<double>(d).count()) + " s";
}

#define PMA_SKIP_WITHOUT_NAMESPACES()                                                                \
  do {                                                                                               \
    if (const std::string why = NetnsHosts::unavailable_reason(); !why.empty()) GTEST_SKIP() << why; \
  } while (false)

/// The server `fastdds discovery -i ID -l IP -p PORT` starts, started directly: stopping that wrapper by PID would
/// leave the server running.
ChildProcess& start_server(NetnsHosts& hosts, int host, int id, const TestDir& dir) {
  return hosts.start(host, "/usr/bin/fast-discovery-server",
                     {"-i", std::to_string(id), "-l", hosts.address(host), "-p", kServerPort},
                     dir.path() / ("server" + std::to_string(id) + ".log"));
}

/// A trajectory and ISE of `pma simulate`, the witness of a lockstep run.
struct Simulated {
  std::string csv;
  double ise = 0.0;
};

Simulated simulate(const TestDir& dir, const std::string& name, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"simulate", kScenario.string(),          "--no-plots", "-q",
                                "--out",    (dir.path() / name).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  EXPECT_EQ(run_pma(args, dir.path() / (name + ".log")), 0) << slurp(dir.path() / (name + ".log"));
  const fs::path run = dir.path() / name / kScenario.stem();
  Simulated s{slurp(run / "trajectory.csv"), 0.0};
  if (fs::exists(run / "summary.json")) s.ise = read_json(run / "summary.json")["metrics"]["ise"].get<double>();
  EXPECT_FALSE(s.csv.empty());
  return s;
}

/// The monitor's record of run `id` in `out` equals the simulation, bit for bit, and the run ended ok.
void expect_recorded_as_simulated(const fs::path& out, const std::string& id, const Simulated& sim) {
  ASSERT_TRUE(fs::exists(out / id / "summary.json")) << id;
  EXPECT_TRUE(slurp(out / id / "trajectory.csv") == sim.csv) << id << ": differs from the in-process run";
  const auto summary = read_json(out / id / "summary.json");
  EXPECT_EQ(summary["metrics"]["ise"].get<double>(), sim.ise) << id;
  EXPECT_EQ(summary["plant_summary"]["ise"].get<double>(), sim.ise) << id;
  EXPECT_EQ(summary["plant_summary"]["status"], "ok") << id;
}

/// The plant, controller and monitor services, one host each, with the same DDS options and environment.
struct Services {
  ChildProcess* plant = nullptr;
  ChildProcess* controller = nullptr;
  ChildProcess* monitor = nullptr;
};

/// The DDS options of the processes on a host.
using DdsOfHost = std::function<std::vector<std::string>(int host)>;

Services start_services(NetnsHosts& hosts, const TestDir& dir, int first_host, const std::string& domain,
                        const DdsOfHost& dds, const std::vector<std::string>& env, const fs::path& out,
                        const std::string& log_prefix = "") {
  auto start = [&](int host, const std::string& role, std::vector<std::string> extra) {
    std::vector<std::string> a{role, "--domain", domain};
    const auto options = dds(host);
    a.insert(a.end(), options.begin(), options.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return &hosts.start_pma(host, a, dir.path() / (log_prefix + role + ".log"), env);
  };
  Services s;
  s.plant = start(first_host, "plant", {});
  s.controller = start(first_host + 1, "controller", {});
  s.monitor = start(first_host + 2, "monitor", {"--out", out.string(), "--no-plots", "--no-status"});
  return s;
}

Services start_services(NetnsHosts& hosts, const TestDir& dir, int first_host, const std::string& domain,
                        const std::vector<std::string>& dds, const std::vector<std::string>& env, const fs::path& out,
                        const std::string& log_prefix = "") {
  return start_services(
      hosts, dir, first_host, domain, [&](int) { return dds; }, env, out, log_prefix);
}

/// `pma start` of the scenario on `domain` from `host`; its exit code.
int start_run(NetnsHosts& hosts, int host, const TestDir& dir, const std::string& domain, const std::string& id,
              const std::vector<std::string>& dds, const std::vector<std::string>& env,
              const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args{"start", kScenario.string(), "--domain", domain, "--run-id", id};
  args.insert(args.end(), dds.begin(), dds.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return hosts.run_pma(host, args, dir.path() / (id + ".log"), env);
}

void expect_services_leave_on_sigterm(const Services& s) {
  for (ChildProcess* p : {s.monitor, s.controller, s.plant}) {
    const auto took = time_to_leave(*p);
    EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(p->log());
  }
}

// Hosts: 0 the discovery server, 1 plant, 2 controller, 3 monitor, 4 `pma start`, 5 `pma disturb`.
TEST(Multihost, DiscoveryServerRunsOnServicesAreBitIdenticalAndADisturbanceLandsAtItsSteps) {
  PMA_SKIP_WITHOUT_NAMESPACES();
  TestDir dir;
  NetnsHosts hosts(6, dir.path());
  const std::string domain = "80";
  const fs::path out = dir.path() / "out";
  const std::vector<std::string> dds{"--dds-profile", udp_only()};
  const std::vector<std::string> env{"ROS_DISCOVERY_SERVER=" + hosts.address(0) + ":" + kServerPort};
  const Services services = start_services(hosts, dir, 1, domain, dds, env, out);

  // Before the server: nothing matches, so neither multicast nor shared memory reaches across the hosts.
  EXPECT_EQ(start_run(hosts, 4, dir, domain, "mh_before_server", dds, env, {"--discovery", "2"}), 2);
  EXPECT_NE(slurp(dir.path() / "mh_before_server.log").find("no plant on domain 80"), std::string::npos)
      << slurp(dir.path() / "mh_before_server.log");

  ChildProcess& server = start_server(hosts, 0, 0, dir);
  const Simulated sim = simulate(dir, "sim");
  const std::uint64_t plant_sent = hosts.packets(1, "tx");
  const std::uint64_t controller_sent = hosts.packets(2, "tx");
  const std::uint64_t monitor_received = hosts.packets(3, "rx");
  ASSERT_EQ(start_run(hosts, 4, dir, domain, "mh_lockstep", dds, env, {"--discovery", "3"}), 0)
      << slurp(dir.path() / "mh_lockstep.log");
  // The 300 steps crossed the bridge: a state to the controller and one to the monitor, a command back, each step.
  std::cerr << "packets: plant sent " << hosts.packets(1, "tx") - plant_sent << ", controller sent "
            << hosts.packets(2, "tx") - controller_sent << ", monitor received "
            << hosts.packets(3, "rx") - monitor_received << "\n";
  EXPECT_GE(hosts.packets(1, "tx") - plant_sent, 600u);
  EXPECT_GE(hosts.packets(2, "tx") - controller_sent, 300u);
  EXPECT_GE(hosts.packets(3, "rx") - monitor_received, 300u);
  EXPECT_NE(slurp(dir.path() / "mh_lockstep.log").find("(pid " + std::to_string(services.plant->pid()) + ")"),
            std::string::npos)
      << slurp(dir.path() / "mh_lockstep.log");
  expect_recorded_as_simulated(out, "mh_lockstep", sim);

  // Paced at 50 steps/s (6 s). `pma disturb` starts with the run, on another host, and waits for it: it has the
  // discovery window and 5.4 s of steps to join through the server before step 270.
  const std::string id = "mh_disturbed";
  ChildProcess& run = hosts.start_pma(4,
                                      {"start", kScenario.string(), "--domain", domain, "--run-id", id, "--discovery",
                                       "3", "--pace", "50", "--dds-profile", udp_only()},
                                      dir.path() / (id + ".log"), env);
  ASSERT_EQ(hosts.run_pma(5,
                          {"disturb", "--domain", domain, "--run", id, "--profile", "log", "--window", "2.7:2.8",
                           "--axes", "0,1", "--timeout-ms", "30000", "--dds-profile", udp_only()},
                          dir.path() / "disturb.log", env, 40s),
            0)
      << slurp(dir.path() / "disturb.log") << slurp(run.log());
  ASSERT_EQ(wait_exit(run, 60s), 0) << slurp(dir.path() / (id + ".log"));
  const Simulated disturbed = simulate(dir, "sim_disturbed",
                                       {"--set",
                                        "disturbances=[{profile: log, window: [2.7, "
                                        "2.8], axes: [0, 1]}]"});
  ASSERT_NE(disturbed.csv, sim.csv);
  expect_recorded_as_simulated(out, id, disturbed);
  EXPECT_NE(disturbed.csv.find(",1.1,1.1\n"), std::string::npos);  // d_0 = 1.1 on both axes at the first window step

  EXPECT_TRUE(server.running()) << slurp(server.log());
  expect_services_leave_on_sigterm(services);
}

// Hosts: 0 and 1 the discovery servers 0 and 1, 2 plant, 3 controller, 4 monitor, 5 `pma start`. Every participant
// takes the shipped discovery_client.xml, its server list replaced by ROS_DISCOVERY_SERVER.
TEST(Multihost, WithTwoServersOneKilledMidRunTheRunAndTheNextOneAreServed) {
  PMA_SKIP_WITHOUT_NAMESPACES();
  TestDir dir;
  NetnsHosts hosts(6, dir.path());
  const std::string domain = "81";
  const fs::path out = dir.path() / "out";
  const std::vector<std::string> dds{"--dds-profile", discovery_client()};
  const std::vector<std::string> env{"ROS_DISCOVERY_SERVER=" + hosts.address(0) + ":" + kServerPort + ";" +
                                     hosts.address(1) + ":" + kServerPort};
  ChildProcess& first = start_server(hosts, 0, 0, dir);
  ChildProcess& second = start_server(hosts, 1, 1, dir);
  const Services services = start_services(hosts, dir, 2, domain, dds, env, out);
  const Simulated sim = simulate(dir, "sim");

  // Paced at 100 steps/s (3 s): the first server is killed (SIGKILL) while the run steps.
  ChildProcess& run = hosts.start_pma(5,
                                      {"start", kScenario.string(), "--domain", domain, "--run-id", "mh_killed_server",
                                       "--discovery", "3", "--pace", "100", "--dds-profile", discovery_client()},
                                      dir.path() / "mh_killed_server.log", env);
  ASSERT_TRUE(eventually(
      [&] { return slurp(services.plant->log()).find("stepping from step 0") != std::string::npos || !run.running(); },
      30s))
      << slurp(services.plant->log());
  ASSERT_TRUE(run.running()) << slurp(run.log());
  first.kill();
  ASSERT_EQ(wait_exit(run, 60s), 0) << slurp(run.log());
  expect_recorded_as_simulated(out, "mh_killed_server", sim);

  // A new `pma start` after the kill finds the services through the second server alone.
  ASSERT_EQ(start_run(hosts, 5, dir, domain, "mh_after_kill", dds, env, {"--discovery", "3"}), 0)
      << slurp(dir.path() / "mh_after_kill.log");
  expect_recorded_as_simulated(out, "mh_after_kill", sim);
  EXPECT_TRUE(second.running()) << slurp(second.log());
  expect_services_leave_on_sigterm(services);
}

/// The shipped initial_peers.xml edited for one host of `hosts` as its header says: a locator per host in
/// initialPeersList, this host's address in metatrafficUnicastLocatorList, the interface whitelist removed.
fs::path write_initial_peers_profile(const fs::path& dir, const NetnsHosts& hosts, int host) {
  std::string xml = slurp(source_dir() / "profiles" / "initial_peers.xml");
  auto replace_element = [&](const std::string& element, const std::string& inner) {
    const std::string open = "<" + element + ">";
    const std::string close = "</" + element + ">";
    const auto from = xml.find(open);
    const auto to = xml.find(close, from);
    if (from == std::string::npos || to == std::string::npos) {
      throw std::runtime_error("profiles/initial_peers.xml has no <" + element + ">");
    }
    xml.replace(from, to + close.size() - from, inner.empty() ? "" : open + inner + close);
  };
  auto locator = [](const std::string& address) {
    return "<locator><udpv4><address>" + address + "</address></udpv4></locator>";
  };
  std::string peers;
  for (int n = 0; n < hosts.size(); ++n) peers += locator(hosts.address(n));
  replace_element("initialPeersList", peers);
  replace_element("metatrafficUnicastLocatorList", locator(hosts.address(host)));
  replace_element("interfaceWhiteList", "");
  const fs::path file = dir / ("peers_" + std::to_string(host) + ".xml");
  std::ofstream(file) << xml;
  return file;
}

// Hosts: 0 plant, 1 controller, 2 monitor, 3 `pma start`; no server.
TEST(Multihost, InitialPeersWithoutMulticastServeLockstepRunsBitIdenticalToSimulate) {
  PMA_SKIP_WITHOUT_NAMESPACES();
  TestDir dir;
  NetnsHosts hosts(4, dir.path());
  const std::string domain = "82";
  const fs::path out = dir.path() / "out";
  const std::vector<std::string> multicast{"--dds-profile", udp_only()};

  // Multicast discovery (udp_only.xml) finds nobody across the bridge.
  {
    const Services s = start_services(hosts, dir, 0, domain, multicast, {}, out, "multicast_off_");
    EXPECT_EQ(start_run(hosts, 3, dir, domain, "mh_multicast_off", multicast, {}), 2);
    EXPECT_NE(slurp(dir.path() / "mh_multicast_off.log").find("no plant on domain 82"), std::string::npos)
        << slurp(dir.path() / "mh_multicast_off.log");
    expect_services_leave_on_sigterm(s);
  }
  // The control: with multicast let through, the same services are found (the failure above was the bridge's).
  {
    hosts.flood_multicast(true);
    const Services s = start_services(hosts, dir, 0, domain, multicast, {}, out, "multicast_on_");
    EXPECT_EQ(start_run(hosts, 3, dir, domain, "mh_multicast_on", multicast, {}), 0)
        << slurp(dir.path() / "mh_multicast_on.log");
    expect_services_leave_on_sigterm(s);
    hosts.flood_multicast(false);
  }

  // Multicast blocked again; every host its own edit of the shipped file. Two runs in the default discovery window
  // (2 s): a newcomer hears the services within it (with Fast DDS's default announcements, one run in three did not).
  const DdsOfHost peers = [&](int host) {
    return std::vector<std::string>{"--dds-profile", write_initial_peers_profile(dir.path(), hosts, host).string()};
  };
  const Services s = start_services(hosts, dir, 0, domain, peers, {}, out, "peers_");
  const Simulated sim = simulate(dir, "sim");
  for (const std::string id : {"mh_peers_a", "mh_peers_b"}) {
    ASSERT_EQ(start_run(hosts, 3, dir, domain, id, peers(3), {}), 0) << slurp(dir.path() / (id + ".log"));
    expect_recorded_as_simulated(out, id, sim);
  }
  expect_services_leave_on_sigterm(s);
}

/// One study on both backends (studies mh-inproc and mh-dds: the same algorithm, seed and budget), `workers` local
/// workers. A worker offering one backend only can take only its study.
fs::path write_two_backend_campaign(const fs::path& dir, int workers, int evaluations) {
  fs::create_directories(dir);
  const fs::path file = dir / "mh_campaign.yaml";
  std::ofstream(file) << "campaign: {name: mh_campaign, workers: " << workers
                      << ", worker_timeout: 1.0, request_timeout: 60, capacity: 2}\n"
                      << "defaults:\n"
                      << "  scenario: " << kScenario.string() << "\n"
                      << "  set: [\"h=0.001\"]\n"
                      << "  algorithm: multistart_bfo\n"
                      << "  seed: 1\n"
                      << "  optimizer: {max_evaluations: " << evaluations << "}\n"
                      << "studies:\n"
                      << "  - name: mh\n"
                      << "    backend: [inproc, dds]\n";
  return file;
}

// Hosts: 0 the discovery server, 1 `pma optimize --workers 0`, 2 a `pma worker` of the inproc backend, 3 one of the
// dds backend (its private plant and controller in its host). Each study can only go to its worker, so both take
// part. The reference: the same campaign with one local worker of both backends, in host 1 on another domain.
TEST(Multihost, ACampaignOverRemoteWorkersGivesTheEvaluationsOfALocalOne) {
  PMA_SKIP_WITHOUT_NAMESPACES();
  TestDir dir;
  NetnsHosts hosts(4, dir.path());
  const std::vector<std::string> env{"ROS_DISCOVERY_SERVER=" + hosts.address(0) + ":" + kServerPort};
  ChildProcess& server = start_server(hosts, 0, 0, dir);
  constexpr int kEvaluations = 4;
  const std::map<std::string, std::string> worker_of_study{{"mh-inproc", "mh-inproc-worker"},
                                                           {"mh-dds", "mh-dds-worker"}};
  std::vector<ChildProcess*> workers;
  for (const auto& [host, backend] : std::vector<std::pair<int, std::string>>{{2, "inproc"}, {3, "dds"}}) {
    const std::string name = "mh-" + backend + "-worker";
    workers.push_back(&hosts.start_pma(
        host, {"worker", "--domain", "83", "--name", name, "--backends", backend, "--dds-profile", udp_only()},
        dir.path() / (name + ".log"), env));
  }
  const fs::path log = dir.path() / "optimizer.log";
  ASSERT_EQ(hosts.run_pma(1,
                          {"optimize", write_two_backend_campaign(dir.path() / "remote", 0, kEvaluations).string(),
                           "--workers", "0", "--worker-wait", "30", "--domain", "83", "--dds-profile", udp_only(),
                           "--out", (dir.path() / "out").string(), "--no-plots", "-q"},
                          log, env, 180s),
            0)
      << slurp(log);
  const auto remote = read_all(dir.path() / "out" / "mh_campaign_campaign" / "campaign.sqlite");

  const fs::path ref_log = dir.path() / "reference.log";
  ASSERT_EQ(
      hosts.run_pma(1,
                    {"optimize", write_two_backend_campaign(dir.path() / "local", 1, kEvaluations).string(), "--domain",
                     "84", "--dds-profile", udp_only(), "--out", (dir.path() / "ref_out").string(), "--no-plots", "-q"},
                    ref_log, {}, 180s),
      0)
      << slurp(ref_log);
  const auto local = read_all(dir.path() / "ref_out" / "mh_campaign_campaign" / "campaign.sqlite");
  ASSERT_EQ(remote.size(), 2u);
  ASSERT_EQ(local.size(), 2u);
  for (const auto& [study, evaluations] : remote) {
    ASSERT_EQ(worker_of_study.count(study), 1u) << study;
    const auto& ref = local.at(study);
    const auto& other_backend = remote.at(study == "mh-dds" ? "mh-inproc" : "mh-dds");
    ASSERT_EQ(evaluations.size(), static_cast<std::size_t>(kEvaluations)) << study;
    ASSERT_EQ(ref.size(), evaluations.size()) << study;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      EXPECT_EQ(evaluations[i].id, static_cast<std::int64_t>(i)) << study;
      EXPECT_EQ(evaluations[i].worker, worker_of_study.at(study)) << study << " evaluation " << i;
      EXPECT_EQ(evaluations[i].x, ref[i].x) << study << " evaluation " << i;
      EXPECT_EQ(evaluations[i].f, ref[i].f) << study << " evaluation " << i;  // the ISE to the last bit
      EXPECT_EQ(evaluations[i].failed, ref[i].failed) << study << " evaluation " << i;
      EXPECT_EQ(evaluations[i].f, other_backend[i].f) << study << " evaluation " << i;  // dds = inproc
    }
  }
  for (ChildProcess* w : workers) {
    const auto took = time_to_leave(*w);
    EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(w->log());
  }
  EXPECT_TRUE(server.running()) << slurp(server.log());
}

// Hosts: 0 the discovery server, 1 `pma optimize`, 2 a worker that only announces itself by multicast (unreachable),
// 3 to 5 plant, controller and monitor services waiting for a run, 6 a `pma disturb` waiting for its run.
TEST(Multihost, WithNoWorkerReachableOptimizeGivesUpAfterItsWaitAndEveryParticipantLeavesOnSigterm) {
  PMA_SKIP_WITHOUT_NAMESPACES();
  TestDir dir;
  NetnsHosts hosts(7, dir.path());
  const std::string domain = "85";
  const std::vector<std::string> env{"ROS_DISCOVERY_SERVER=" + hosts.address(0) + ":" + kServerPort};
  start_server(hosts, 0, 0, dir);
  ChildProcess& stranger = hosts.start_pma(
      2,
      {"worker", "--domain", domain, "--name", "mh-unreachable", "--backends", "inproc", "--dds-profile", udp_only()},
      dir.path() / "stranger.log");
  const Services services =
      start_services(hosts, dir, 3, domain, {"--dds-profile", udp_only()}, env, dir.path() / "out");
  ChildProcess& disturb = hosts.start_pma(6,
                                          {"disturb", "--domain", domain, "--run", "mh_nobody", "--profile", "step",
                                           "--window", "1:2", "--dds-profile", udp_only()},
                                          dir.path() / "disturb.log", env);

  const fs::path file = write_campaign(dir.path(), "mh_lonely", 0, 2, "inproc", "0.001", 2, 30);
  auto optimize = [&](const std::string& out, const std::string& wait) {
    return std::vector<std::string>{"optimize",      file.string(),
                                    "--workers",     "0",
                                    "--domain",      domain,
                                    "--dds-profile", udp_only(),
                                    "--out",         (dir.path() / out).string(),
                                    "--worker-wait", wait,
                                    "--no-plots",    "-q"};
  };
  const fs::path log = dir.path() / "gives_up.log";
  const auto started = std::chrono::steady_clock::now();
  EXPECT_EQ(hosts.run_pma(1, optimize("out_gives_up", "3"), log, env, 60s), 1) << slurp(log);
  EXPECT_GE(std::chrono::steady_clock::now() - started, 3s);
  // Not even the stranger on host 2: its multicast announcements do not cross the bridge.
  EXPECT_NE(slurp(log).find("no worker joined domain 85 within 3 s"), std::string::npos) << slurp(log);
  // What to start on another host is a worker of the same profile and servers, which would meet it.
  const std::string worker = "`ROS_DISCOVERY_SERVER=\"" + hosts.address(0) + ":" + kServerPort +
                             "\" pma worker --domain 85 --dds-profile " + udp_only() + "`";
  EXPECT_NE(slurp(log).find("waiting for workers (up to 3 s): start " + worker), std::string::npos) << slurp(log);
  EXPECT_NE(slurp(log).find("(--worker-wait): start " + worker), std::string::npos) << slurp(log);

  // SIGTERM to each, while it waits for peers across the network.
  ChildProcess& waiting = hosts.start_pma(1, optimize("out_waiting", "60"), dir.path() / "waiting.log", env);
  ASSERT_TRUE(eventually([&] { return slurp(waiting.log()).find("waiting for workers") != std::string::npos; }, 20s))
      << slurp(waiting.log());
  for (ChildProcess* p : {&waiting, &disturb, &stranger, services.monitor, services.controller, services.plant}) {
    ASSERT_TRUE(p->running()) << slurp(p->log());
    const auto took = time_to_leave(*p);
    EXPECT_LE(took, kPromise) << seconds_text(took) << "\n" << slurp(p->log());
  }
}

}  // namespace
}  // namespace pma::system_test
