// Worker identities on the domain (README.md, "Tuning workers"): a second worker with a live worker's name is
// refused with exit status 2 and the first keeps serving; workers with default names get names of their own.
#include <gtest/gtest.h>

#include <fstream>
#include <mutex>
#include <set>

#include "idl/pmaPubSubTypes.h"
#include "optimizer/output/campaign_store.hpp"
#include "system_support.hpp"
#include "transport/dds_node.hpp"

namespace pma::system_test {
namespace {

// Domain ids: 210 and 211 for this file.

fs::path write_small_campaign(const fs::path& dir, const std::string& name) {
  const fs::path file = dir / (name + ".yaml");
  std::ofstream out(file);
  out << "campaign: {name: " << name << ", workers: 0, worker_timeout: 2.0, request_timeout: 20, capacity: 1}\n"
      << "defaults:\n"
      << "  scenario: " << (source_dir() / "scenarios" / "03_pma_reference_1.yaml").string() << "\n"
      << "  backend: inproc\n"
      << "  optimizer: {max_evaluations: 3}\n"
      << "studies:\n"
      << "  - name: sbplx\n"
      << "    algorithm: LN_SBPLX\n";
  return file;
}

TEST(WorkerIdentity, ASecondWorkerWithALiveNameIsRefusedAndTheFirstKeepsServing) {
  TestDir dir;
  auto first =
      start_pma({"worker", "--domain", "210", "--name", "dup", "--backends", "inproc"}, dir.path() / "first.log");
  ASSERT_TRUE(eventually([&] { return slurp(first->log()).find("worker dup: domain 210") != std::string::npos; }, 30s))
      << slurp(first->log());
  const fs::path second_log = dir.path() / "second.log";
  EXPECT_EQ(run_pma({"worker", "--domain", "210", "--name", "dup", "--backends", "inproc", "--name-check", "5"},
                    second_log, 30s),
            2)
      << slurp(second_log);
  const std::string second = slurp(second_log);
  EXPECT_NE(second.find("error: --name: a worker named 'dup' is already live on domain 210 (host "), std::string::npos)
      << second;
  EXPECT_EQ(second.find("worker dup: domain 210"), std::string::npos) << "the second one served:\n" << second;
  ASSERT_TRUE(first->running()) << slurp(first->log());

  // The first still answers: a campaign with no local worker completes on it alone.
  const fs::path out = dir.path() / "out";
  const fs::path campaign_log = dir.path() / "campaign.log";
  ASSERT_EQ(run_pma({"optimize", write_small_campaign(dir.path(), "dup_check").string(), "--workers", "0", "--domain",
                     "210", "--out", out.string(), "--no-plots", "-q", "--worker-wait", "30"},
                    campaign_log, 120s),
            0)
      << slurp(campaign_log);
  const auto store = optimizer::CampaignStore::open(out / "dup_check_campaign" / "campaign.sqlite");
  EXPECT_EQ(store.evaluation_count(), 3);
  EXPECT_TRUE(first->running()) << slurp(first->log());
  first->stop(5s);
}

TEST(WorkerIdentity, WorkersWithDefaultNamesGetNamesOfTheirOwn) {
  TestDir dir;
  // Declared before the node, so that they outlive its callbacks.
  std::mutex mutex;
  std::set<std::string> names;
  net::DdsNode observer(211, "test-worker-observer", net::Transport::shm);
  observer.make_reader(net::topics::kWorkerStatus, [&](const msg::WorkerStatus& s) {
    std::lock_guard lock(mutex);
    names.insert(s.worker().to_string());
  });
  auto a = start_pma({"worker", "--domain", "211", "--backends", "inproc"}, dir.path() / "a.log");
  auto b = start_pma({"worker", "--domain", "211", "--backends", "inproc"}, dir.path() / "b.log");
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(mutex);
        return names.size() == 2;
      },
      30s))
      << slurp(a->log()) << slurp(b->log());
  EXPECT_TRUE(a->running()) << slurp(a->log());
  EXPECT_TRUE(b->running()) << slurp(b->log());
  std::lock_guard lock(mutex);
  for (const std::string& name : names) {
    // <host>-<16 hexadecimal digits>
    ASSERT_GT(name.size(), 17u) << name;
    EXPECT_EQ(name[name.size() - 17], '-') << name;
    EXPECT_EQ(name.substr(name.size() - 16).find_first_not_of("0123456789abcdef"), std::string::npos) << name;
  }
  a->stop(5s);
  b->stop(5s);
}

}  // namespace
}  // namespace pma::system_test
