// A `pma worker` leaves within 2 s of SIGTERM whatever it holds (README.md, "Tuning"; docs/tuning.md): it abandons
// its requests, stops its dds backend's plant and controller, and says what it abandoned; the campaign then finishes
// on another worker with every evaluation exactly once and the values of a one-worker campaign, bit for bit. And
// `pma optimize --dds-profile` hands its profile to the local workers it starts.
#include <gtest/gtest.h>
#include <signal.h>

#include <map>
#include <regex>
#include <set>

#include "campaign_support.hpp"
#include "optimizer/output/campaign_store.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 70..76 for this file; every test has its own.
using optimizer::CampaignStore;
using optimizer::StoredEvaluation;

constexpr auto kPromise = 2s;

std::int64_t answered_by(const fs::path& db, const std::string& worker) {
  if (!fs::exists(db)) return 0;
  try {
    std::int64_t n = 0;
    for (const auto& [study, evaluations] : read_all(db)) {
      for (const auto& e : evaluations) n += e.worker == worker ? 1 : 0;
    }
    return n;
  } catch (const std::exception&) {
    return 0;  // being created
  }
}

/// Every study holds exactly the reference's evaluations, ids 0..n-1, with the same gains and values bit for bit.
void expect_same_evaluations(const std::map<std::string, std::vector<StoredEvaluation>>& run,
                             const std::map<std::string, std::vector<StoredEvaluation>>& reference) {
  ASSERT_EQ(run.size(), reference.size());
  for (const auto& [study, evaluations] : run) {
    const auto& ref = reference.at(study);
    ASSERT_FALSE(ref.empty()) << study;
    ASSERT_EQ(evaluations.size(), ref.size()) << study;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      ASSERT_EQ(evaluations[i].id, static_cast<std::int64_t>(i)) << study;
      ASSERT_EQ(evaluations[i].x, ref[i].x) << study << " evaluation " << i;
      ASSERT_EQ(evaluations[i].f, ref[i].f) << study << " evaluation " << i;
      ASSERT_EQ(evaluations[i].failed, ref[i].failed) << study << " evaluation " << i;
    }
  }
}

/// The number in the worker's "abandoned N request(s)" line; -1 without one.
int abandoned_in(const std::string& log) {
  std::smatch m;
  static const std::regex line("abandoned ([0-9]+) request\\(s\\)");
  return std::regex_search(log, m, line) ? std::stoi(m[1].str()) : -1;
}

/// Worker wa serves the campaign alone; once it answered one request (it then holds more: three studies run at
/// once), it gets SIGTERM and must be gone within 2 s; wb then finishes the campaign. Returns wa's log.
std::string sigterm_a_busy_worker_then_finish_elsewhere(const TestDir& dir, const std::string& domain,
                                                        const std::string& backend, const fs::path& campaign,
                                                        const std::string& name, int capacity) {
  const std::vector<std::string> common{"--domain",   domain,
                                        "--backends", backend,
                                        "--capacity", std::to_string(capacity),
                                        "--log-dir",  (dir.path() / "episodes").string()};
  auto worker = [&](const std::string& worker_name) {
    std::vector<std::string> args{"worker", "--name", worker_name};
    args.insert(args.end(), common.begin(), common.end());
    return start_pma(args, dir.path() / (worker_name + ".log"));
  };
  auto wa = worker("wa");
  auto optimizer = start_pma(
      {"optimize", campaign.string(), "--domain", domain, "--out", (dir.path() / "out").string(), "--no-plots", "-q"},
      dir.path() / "optimizer.log");
  const fs::path db = dir.path() / "out" / (name + "_campaign") / "campaign.sqlite";
  EXPECT_TRUE(eventually([&] { return answered_by(db, "wa") >= 1 || !optimizer->running(); }, 180s))
      << slurp(dir.path() / "optimizer.log");
  EXPECT_TRUE(optimizer->running()) << "the campaign ended before the worker could be stopped";
  const auto took = time_to_leave(*wa);
  EXPECT_LE(took, kPromise) << std::chrono::duration<double>(took).count() << " s\n" << slurp(wa->log());
  EXPECT_EQ(wa->exit_status(), 0) << wa->describe_exit();
  const std::string wa_log = slurp(wa->log());
  EXPECT_GE(abandoned_in(wa_log), 1) << wa_log;  // it held work when it left

  auto wb = worker("wb");
  EXPECT_EQ(wait_exit(*optimizer, 300s), 0) << slurp(dir.path() / "optimizer.log");
  wb->stop(5s);
  // The abandoned requests were re-sent on wa's goodbye, not after its silence.
  const std::string log = slurp(dir.path() / "optimizer.log");
  EXPECT_NE(log.find("worker wa left; re-sending the"), std::string::npos) << log;
  EXPECT_NE(log.find("workers lost 0"), std::string::npos) << log;
  EXPECT_GT(answered_by(db, "wb"), 0);
  return wa_log;
}

TEST(WorkerExit, AnInprocWorkerHoldingRequestsLeavesWithinTwoSecondsAndTheCampaignFinishesExactlyOnce) {
  TestDir dir;
  // h = 1e-6: 3 million steps, about a second an episode; a worker holding 4 of them used to finish them first.
  const std::string h = "0.000001";
  const fs::path file = write_campaign(dir.path(), "wexit_inproc", 0, 4, "inproc", h, 4, 60);
  sigterm_a_busy_worker_then_finish_elsewhere(dir, "70", "inproc", file, "wexit_inproc", 4);

  const fs::path reference = write_campaign(dir.path() / "ref", "wexit_inproc", 1, 4, "inproc", h, 4, 60);
  ASSERT_EQ(run_pma({"optimize", reference.string(), "--domain", "71", "--out", (dir.path() / "ref_out").string(),
                     "--no-plots", "-q"},
                    dir.path() / "reference.log", 300s),
            0)
      << slurp(dir.path() / "reference.log");
  expect_same_evaluations(read_all(dir.path() / "out" / "wexit_inproc_campaign" / "campaign.sqlite"),
                          read_all(dir.path() / "ref_out" / "wexit_inproc_campaign" / "campaign.sqlite"));
}

TEST(WorkerExit, ADdsWorkerInAnEpisodeLeavesWithinTwoSecondsStopsItsPlantAndControllerAndTheCampaignFinishes) {
  TestDir dir;
  // h = 7.5e-4: 4 000 lockstep steps an episode, within the 4096 samples a run's stream holds (docs/dds.md).
  const std::string h = "0.00075";
  const fs::path file = write_campaign(dir.path(), "wexit_dds", 0, 3, "dds", h, 2, 60);
  const std::string wa_log = sigterm_a_busy_worker_then_finish_elsewhere(dir, "72", "dds", file, "wexit_dds", 2);
  // Its plant and controller went with it (they are its children: reaped before it exited, so no pid reuse yet).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(wa_log, m, std::regex("plant pid ([0-9]+), controller pid ([0-9]+)"))) << wa_log;
  for (const std::string& pid : {m[1].str(), m[2].str()}) {
    EXPECT_NE(::kill(static_cast<pid_t>(std::stol(pid)), 0), 0) << "pid " << pid << " still runs";
  }

  // A one-worker campaign on the inproc backend: the dds backend gives its ISEs to the last bit.
  const fs::path reference = write_campaign(dir.path() / "ref", "wexit_dds", 1, 3, "inproc", h, 2, 60);
  ASSERT_EQ(run_pma({"optimize", reference.string(), "--domain", "73", "--out", (dir.path() / "ref_out").string(),
                     "--no-plots", "-q"},
                    dir.path() / "reference.log", 300s),
            0)
      << slurp(dir.path() / "reference.log");
  expect_same_evaluations(read_all(dir.path() / "out" / "wexit_dds_campaign" / "campaign.sqlite"),
                          read_all(dir.path() / "ref_out" / "wexit_dds_campaign" / "campaign.sqlite"));
}

TEST(WorkerExit, OptimizeHandsItsDdsProfileToTheLocalWorkers) {
  TestDir dir;
  write_shifted_ports_profile(dir.path() / "shifted.xml", false);
  const fs::path file = write_campaign(dir.path(), "wexit_profile", 2, 4, "inproc", "0.001", 2, 60);
  // Local workers that did not take the profile would never meet this optimizer: the campaign would not end.
  const fs::path log = dir.path() / "optimizer.log";
  ASSERT_EQ(run_pma({"optimize", file.string(), "--workers", "2", "--domain", "74", "--dds-profile",
                     "shifted_ports@" + (dir.path() / "shifted.xml").string(), "--out", (dir.path() / "out").string(),
                     "--no-plots", "-q"},
                    log, 180s),
            0)
      << slurp(log);
  const auto run = read_all(dir.path() / "out" / "wexit_profile_campaign" / "campaign.sqlite");
  ASSERT_EQ(run.size(), 3u);
  std::set<std::string> workers;
  for (const auto& [study, evaluations] : run) {
    ASSERT_FALSE(evaluations.empty()) << study;
    for (const auto& e : evaluations) workers.insert(e.worker);
  }
  for (const std::string& w : workers) EXPECT_NE(w.find("-w"), std::string::npos) << w;  // local workers only

  // Without the profile, a worker on the same domain meets nobody of the campaign: a campaign with no local worker
  // and the profile gives up after --worker-wait while such a worker runs.
  auto stranger = start_pma({"worker", "--domain", "74", "--name", "wexit-stranger", "--backends", "inproc"},
                            dir.path() / "stranger.log");
  const fs::path lonely = write_campaign(dir.path() / "lonely", "wexit_lonely", 0, 2, "inproc", "0.001", 2, 60);
  const fs::path lonely_log = dir.path() / "lonely.log";
  EXPECT_EQ(run_pma({"optimize", lonely.string(), "--worker-wait", "4", "--domain", "74", "--dds-profile",
                     "shifted_ports@" + (dir.path() / "shifted.xml").string(), "--out",
                     (dir.path() / "lonely_out").string(), "--no-plots", "-q"},
                    lonely_log, 60s),
            1)
      << slurp(lonely_log);
  EXPECT_NE(slurp(lonely_log).find("no worker joined domain 74"), std::string::npos) << slurp(lonely_log);
  stranger->stop(5s);
}

}  // namespace
}  // namespace pma::system_test
