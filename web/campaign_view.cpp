#include "web/campaign_view.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <system_error>

#include "optimizer/output/campaign_store.hpp"

namespace pma::web {
namespace {

namespace fs = std::filesystem;

/// A worker's throughput is counted over this window of wall time.
constexpr double kThroughputWindowS = 60.0;
/// A worker that stored an evaluation this recently is shown busy.
constexpr double kBusyWithinS = 10.0;

double now_unix() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

}  // namespace

std::vector<fs::path> find_campaigns(const fs::path& out, const std::vector<fs::path>& extra) {
  std::vector<fs::path> found;
  std::error_code ec;
  if (!out.empty()) {
    for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const fs::path db = it->path() / "campaign.sqlite";
      if (name.size() > 9 && name.ends_with("_campaign") && fs::is_regular_file(db, ec)) found.push_back(db);
    }
    std::sort(found.begin(), found.end());
  }
  for (const fs::path& db : extra) {
    if (std::find_if(found.begin(), found.end(), [&](const fs::path& p) { return fs::equivalent(p, db, ec); }) ==
        found.end()) {
      found.push_back(db);
    }
  }
  return found;
}

std::string campaign_name(const fs::path& database) { return database.parent_path().filename().string(); }

nlohmann::json campaign_summary(const fs::path& database) {
  const optimizer::CampaignStore store = optimizer::CampaignStore::open(database);
  return {{"name", campaign_name(database)},
          {"file", database.string()},
          {"studies", store.studies().size()},
          {"evaluations", store.evaluation_count()}};
}

nlohmann::json campaign_detail(const fs::path& database, std::size_t max_points) {
  max_points = std::max<std::size_t>(max_points, 2);
  const optimizer::CampaignStore store = optimizer::CampaignStore::open(database);
  const double now = now_unix();
  struct Worker {
    std::int64_t evaluations = 0, failures = 0, recent = 0;
    double last = 0.0;
  };
  std::map<std::string, Worker> workers;
  bool over = true;
  nlohmann::json studies = nlohmann::json::array();
  for (const optimizer::StudyRecord& s : store.studies()) {
    const std::vector<optimizer::StoredEvaluation> evaluations = store.evaluations(s.id);
    // Best so far after each evaluation; only its improvements and the last one are points of the curve.
    std::vector<std::pair<std::int64_t, double>> best;
    std::optional<double> so_far;
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
      const optimizer::StoredEvaluation& e = evaluations[i];
      Worker& w = workers[e.worker.empty() ? "(replayed)" : e.worker];
      ++w.evaluations;
      w.failures += e.failed ? 1 : 0;
      w.last = std::max(w.last, e.finished_unix);
      if (now - e.finished_unix <= kThroughputWindowS) ++w.recent;
      if (!e.failed && (!so_far || e.f < *so_far)) {
        so_far = e.f;
        best.emplace_back(static_cast<std::int64_t>(i) + 1, e.f);
      }
    }
    if (so_far && (best.empty() || best.back().first != static_cast<std::int64_t>(evaluations.size()))) {
      best.emplace_back(static_cast<std::int64_t>(evaluations.size()), *so_far);
    }
    if (best.size() > max_points) {
      // Evenly thinned, the last (current best) kept.
      std::vector<std::pair<std::int64_t, double>> thin;
      const double stride = static_cast<double>(best.size() - 1) / static_cast<double>(max_points - 1);
      for (std::size_t j = 0; j < max_points; ++j) {
        thin.push_back(best[static_cast<std::size_t>(std::llround(static_cast<double>(j) * stride))]);
      }
      best = std::move(thin);
    }
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& [n, f] : best) curve.push_back({n, f});
    const nlohmann::json& opt = s.spec.contains("optimizer") ? s.spec["optimizer"] : nlohmann::json::object();
    over = over && (s.status == optimizer::StudyStatus::done || s.status == optimizer::StudyStatus::failed);
    studies.push_back({
        {"id", s.id},
        {"algorithm", opt.value("algorithm", std::string("?"))},
        {"seed", opt.value("seed", nlohmann::json(nullptr))},
        {"budget", opt.value("max_evaluations", nlohmann::json(nullptr))},
        {"scenario", s.spec.contains("scenario") && s.spec["scenario"].is_object()
                         ? s.spec["scenario"].value("name", std::string("?"))
                         : std::string("?")},
        {"backend", s.spec.value("backend", std::string("?"))},
        {"status", std::string(optimizer::to_string(s.status))},
        {"evaluations", static_cast<std::int64_t>(evaluations.size())},
        {"failures", s.failures},
        {"best_f", so_far ? nlohmann::json(*so_far) : nlohmann::json(nullptr)},
        {"best", std::move(curve)},
    });
  }
  nlohmann::json worker_list = nlohmann::json::array();
  for (const auto& [name, w] : workers) {
    worker_list.push_back({{"name", name},
                           {"evaluations", w.evaluations},
                           {"failures", w.failures},
                           {"last_unix", w.last},
                           {"per_minute", static_cast<double>(w.recent) * 60.0 / kThroughputWindowS},
                           {"state", !over && now - w.last <= kBusyWithinS ? "busy" : "idle"}});
  }
  return {{"name", campaign_name(database)},
          {"file", database.string()},
          {"now_unix", now},
          {"studies", std::move(studies)},
          {"workers", std::move(worker_list)}};
}

}  // namespace pma::web
