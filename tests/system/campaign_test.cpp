// Tuning campaigns end to end: `pma optimize CAMPAIGN.yaml` with `pma worker` processes, one of them killed; the
// optimizer itself killed with SIGKILL and resumed; the dds backend against inproc. The database is the witness:
// every evaluation of every study exactly once (ids 0..N-1), with the same gains and ISE, bit for bit, as a run on
// one worker that nothing disturbed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <map>
#include <regex>

#include "campaign_support.hpp"
#include "optimizer/output/campaign_store.hpp"
#include "system_support.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 160..169 for this file; every test has its own.
using optimizer::CampaignStore;
using optimizer::StoredEvaluation;

std::int64_t count_in(const fs::path& db) {
  if (!fs::exists(db)) return 0;
  try {
    return CampaignStore::open(db).evaluation_count();
  } catch (const std::exception&) {
    return 0;  // being created
  }
}

/// Every study has exactly the evaluations 0..n-1 of the reference (n = the budget, or fewer for a solver that
/// converged), with the same gains and values, bit for bit.
void expect_complete_and_equal(const std::map<std::string, std::vector<StoredEvaluation>>& run,
                               const std::map<std::string, std::vector<StoredEvaluation>>& reference,
                               std::int64_t budget) {
  ASSERT_EQ(run.size(), reference.size());
  for (const auto& [study, evaluations] : run) {
    const auto& ref = reference.at(study);
    ASSERT_EQ(evaluations.size(), ref.size()) << study;
    ASSERT_LE(static_cast<std::int64_t>(ref.size()), budget) << study;
    ASSERT_GE(static_cast<std::int64_t>(ref.size()), budget * 3 / 4) << study;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      ASSERT_EQ(evaluations[i].id, static_cast<std::int64_t>(i)) << study;
      ASSERT_EQ(evaluations[i].x, ref[i].x) << study << " evaluation " << i;
      ASSERT_EQ(evaluations[i].f, ref[i].f) << study << " evaluation " << i;  // exact: the ISE to the last bit
      ASSERT_EQ(evaluations[i].failed, ref[i].failed) << study << " evaluation " << i;
    }
  }
}

TEST(Campaign, ThreeWorkersOneKilledEveryEvaluationExactlyOnceAndAsOnOneWorker) {
  TestDir dir;
  constexpr int kEvaluations = 300;
  const fs::path file = write_campaign(dir.path(), "killed", 0, kEvaluations, "inproc", "0.0001");
  const std::string domain = "160";

  std::vector<std::unique_ptr<ChildProcess>> workers;
  for (const char* name : {"wa", "wb", "wc"}) {
    workers.push_back(start_pma({"worker", "--domain", domain, "--name", name, "--backends", "inproc"},
                                dir.path() / (std::string(name) + ".log")));
  }
  auto optimizer = start_pma(
      {"optimize", file.string(), "--domain", domain, "--out", (dir.path() / "out").string(), "--no-plots", "-q"},
      dir.path() / "optimizer.log");
  const fs::path db = dir.path() / "out" / "killed_campaign" / "campaign.sqlite";
  auto answered_by = [&](const std::string& worker) {
    std::int64_t n = 0;
    if (count_in(db) == 0) return n;
    for (const auto& [study, evaluations] : read_all(db)) {
      for (const auto& e : evaluations) n += e.worker == worker ? 1 : 0;
    }
    return n;
  };
  // Kill wb (SIGKILL: no goodbye) once it has taken part.
  ASSERT_TRUE(eventually([&] { return answered_by("wb") >= 10 || !optimizer->running(); }, 120s))
      << slurp(dir.path() / "optimizer.log");
  ASSERT_TRUE(optimizer->running()) << "the campaign ended before a worker could be killed";
  workers[1]->kill();
  const std::int64_t wb_at_kill = answered_by("wb");
  ASSERT_EQ(wait_exit(*optimizer, 180s), 0) << slurp(dir.path() / "optimizer.log");
  const std::string log = slurp(dir.path() / "optimizer.log");
  EXPECT_NE(log.find("workers lost 1"), std::string::npos) << log;
  for (std::size_t i : {0u, 2u}) workers[i]->stop(5s);

  const auto run = read_all(db);
  std::int64_t by_wb = 0;
  std::int64_t by_others = 0;
  for (const auto& [study, evaluations] : run) {
    for (const auto& e : evaluations) (e.worker == "wb" ? by_wb : by_others) += 1;
  }
  EXPECT_GT(by_wb, 0);               // wb took part before it died...
  EXPECT_LE(by_wb, wb_at_kill + 2);  // ...and nothing after (at most its 2 answers already on their way)
  EXPECT_GT(by_others, 0);

  // The same campaign on one local worker, nothing disturbed.
  const fs::path reference_file = write_campaign(dir.path() / "ref", "killed", 1, kEvaluations, "inproc", "0.0001");
  ASSERT_EQ(run_pma({"optimize", reference_file.string(), "--domain", "161", "--out", (dir.path() / "ref_out").string(),
                     "--no-plots", "-q"},
                    dir.path() / "reference.log", 180s),
            0)
      << slurp(dir.path() / "reference.log");
  expect_complete_and_equal(run, read_all(dir.path() / "ref_out" / "killed_campaign" / "campaign.sqlite"),
                            kEvaluations);
}

TEST(Campaign, ResumeAfterKill9OfTheOptimizerRedoesNothingAndLosesNothing) {
  TestDir dir;
  constexpr int kEvaluations = 200;
  const fs::path file = write_campaign(dir.path(), "resumed", 2, kEvaluations);
  const fs::path out = dir.path() / "out";
  const fs::path db = out / "resumed_campaign" / "campaign.sqlite";
  auto optimizer = start_pma({"optimize", file.string(), "--domain", "162", "--out", out.string(), "--no-plots", "-q"},
                             dir.path() / "first.log");
  ASSERT_TRUE(eventually([&] { return count_in(db) >= kEvaluations || !optimizer->running(); }, 120s));
  ASSERT_TRUE(optimizer->running()) << "the campaign ended before it could be killed";
  optimizer->kill();  // SIGKILL: no cleanup at all
  const auto before = read_all(db);
  std::int64_t stored = 0;
  for (const auto& [study, evaluations] : before) stored += static_cast<std::int64_t>(evaluations.size());
  ASSERT_GT(stored, 0);
  ASSERT_LT(stored, 3 * kEvaluations);

  // Without --resume the stored campaign is refused (exit code 2), and nothing is touched.
  EXPECT_EQ(run_pma({"optimize", file.string(), "--domain", "162", "--out", out.string(), "-q"},
                    dir.path() / "refused.log", 60s),
            2);
  EXPECT_NE(slurp(dir.path() / "refused.log").find("--resume"), std::string::npos);

  ASSERT_EQ(
      run_pma({"optimize", "--resume", (out / "resumed_campaign").string(), "--domain", "162", "--no-plots", "-q"},
              dir.path() / "resume.log", 180s),
      0)
      << slurp(dir.path() / "resume.log");
  const std::string log = slurp(dir.path() / "resume.log");
  // Every stored evaluation answered from the database, none asked again.
  EXPECT_NE(log.find(std::to_string(stored) + " replayed from the database"), std::string::npos) << log;
  const auto after = read_all(db);
  for (const auto& [study, evaluations] : before) {
    for (const auto& e : evaluations) {
      const auto& now = after.at(study).at(static_cast<std::size_t>(e.id));
      EXPECT_EQ(now, e) << study << " evaluation " << e.id << " changed";  // the same row: not redone
    }
  }
  ASSERT_EQ(run_pma({"optimize", write_campaign(dir.path() / "ref", "resumed", 2, kEvaluations).string(), "--domain",
                     "163", "--out", (dir.path() / "ref_out").string(), "--no-plots", "-q"},
                    dir.path() / "reference.log", 180s),
            0);
  expect_complete_and_equal(after, read_all(dir.path() / "ref_out" / "resumed_campaign" / "campaign.sqlite"),
                            kEvaluations);
  // The report reads the resumed campaign: every study done.
  CampaignStore store = CampaignStore::open(db);
  for (const auto& s : store.studies()) EXPECT_EQ(s.status, optimizer::StudyStatus::done) << s.id;
}

TEST(Campaign, DdsBackendGivesTheInprocIseToTheLastBit) {
  TestDir dir;
  // The shipped check: one study per backend, same algorithm, seed and budget.
  const fs::path out = dir.path() / "out";
  ASSERT_EQ(run_pma({"optimize", (source_dir() / "scenarios" / "campaigns" / "dds_check.yaml").string(), "--domain",
                     "164", "--out", out.string(), "--no-plots", "-q"},
                    dir.path() / "optimizer.log", 300s),
            0)
      << slurp(dir.path() / "optimizer.log");
  const auto all = read_all(out / "dds_check_campaign" / "campaign.sqlite");
  ASSERT_EQ(all.size(), 2u);
  const auto& inproc = all.at("check-inproc");
  const auto& dds = all.at("check-dds");
  ASSERT_EQ(inproc.size(), dds.size());
  ASSERT_GE(inproc.size(), 30u);
  std::int64_t diverged = 0;
  for (std::size_t i = 0; i < inproc.size(); ++i) {
    ASSERT_EQ(dds[i].x, inproc[i].x) << i;
    ASSERT_EQ(dds[i].f, inproc[i].f) << "evaluation " << i;  // bit for bit
    ASSERT_EQ(dds[i].failed, inproc[i].failed) << i;
    diverged += dds[i].failed ? 1 : 0;
  }
  // The exploration reaches diverging gains too: both backends mark the same ones failed.
  EXPECT_GT(diverged, 0);
}

}  // namespace
}  // namespace pma::system_test
