#pragma once
// Tuning campaigns for the system tests: a campaign file of three studies and the evaluations a store holds.

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "optimizer/output/campaign_store.hpp"
#include "system_support.hpp"

namespace pma::system_test {

/// Three studies at once (two multistart seeds and a simplex) of `evaluations` each on the paper's PMA scenario
/// with step h (5e-4 by default: 6 000 steps an episode, long enough to kill something in the middle), `capacity`
/// requests in flight per worker, `workers` local ones.
inline std::filesystem::path write_campaign(const std::filesystem::path& dir, const std::string& name, int workers,
                                            int evaluations, const std::string& backend = "inproc",
                                            const std::string& h = "0.0005", int capacity = 2,
                                            int request_timeout = 20) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / (name + ".yaml");
  std::ofstream out(file);
  out << "campaign: {name: " << name << ", workers: " << workers
      << ", worker_timeout: 1.0, request_timeout: " << request_timeout << ", capacity: " << capacity << "}\n"
      << "defaults:\n"
      << "  scenario: " << (source_dir() / "scenarios" / "03_pma_reference_1.yaml").string() << "\n"
      << "  backend: " << backend << "\n"
      << "  set: [\"h=" << h << "\"]\n"
      << "  optimizer: {max_evaluations: " << evaluations << "}\n"
      << "studies:\n"
      << "  - name: ms\n"
      << "    algorithm: multistart_bfo\n"
      << "    seed: [1, 2]\n"
      << "  - name: sbplx\n"
      << "    algorithm: LN_SBPLX\n";
  return file;
}

/// Every study's stored evaluations, by study id.
inline std::map<std::string, std::vector<optimizer::StoredEvaluation>> read_all(const std::filesystem::path& db) {
  optimizer::CampaignStore store = optimizer::CampaignStore::open(db);
  std::map<std::string, std::vector<optimizer::StoredEvaluation>> all;
  for (const auto& s : store.studies()) all[s.id] = store.evaluations(s.id);
  return all;
}

}  // namespace pma::system_test
