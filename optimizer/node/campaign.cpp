#include "optimizer/node/campaign.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

#include "optimizer/core/optimize.hpp"
#include "optimizer/tuning/pma_objective.hpp"

namespace pma::optimizer {
namespace {

/// Thrown out of a study when its stored evaluations are not the ones this run asks for.
class ReplayMismatch : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Counters {
  std::atomic<std::int64_t> evaluated{0};
  std::atomic<std::int64_t> replayed{0};
  std::atomic<bool> interrupted{false};
};

/// One batch in flight: the values arrive on the pool's thread, the study thread waits for all of them.
struct BatchWait {
  std::mutex mutex;
  std::condition_variable done;
  std::size_t left = 0;
  std::exception_ptr error;
};

StudyRecord run_study(const StudyConfig& study, CampaignStore& store, WorkerPool& pool,
                      const CampaignObserver& observer, Counters& counters) {
  StudyRecord record = store.study(study.id).value();
  std::map<std::int64_t, StoredEvaluation> stored;
  for (auto& e : store.evaluations(study.id)) stored.emplace(e.id, std::move(e));
  store.mark_running(study.id);
  if (observer.study_started) observer.study_started(study, static_cast<std::int64_t>(stored.size()));

  const std::vector<PmaGain> gains = tuned_gains(study.tuning.parameters, study.id);
  const PmaTuningObjective objective(study.scenario, gains);
  std::vector<std::string> names;
  for (const Parameter& p : study.tuning.parameters) names.push_back(p.name);
  pool.publish_study(study.id, study.backend, names, scenario_to_json(study.scenario).dump());

  const double penalty = study.tuning.options.failure_penalty;
  const BatchObjective batch = [&](std::int64_t first_id, const std::vector<std::vector<double>>& xs) {
    std::vector<double> values(xs.size());
    // Replayed first, all of them, so that nothing is in flight if the stored run turns out to be another one.
    std::vector<std::size_t> asked;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const std::int64_t id = first_id + static_cast<std::int64_t>(i);
      const auto s = stored.find(id);
      if (s == stored.end()) {
        asked.push_back(i);
        continue;
      }
      if (s->second.x != xs[i]) {
        throw ReplayMismatch("evaluation " + std::to_string(id) +
                             " is stored with other gains than this run asks for: the stored run was made with "
                             "another configuration (or a max_time budget); start a new campaign");
      }
      values[i] = s->second.failed ? std::numeric_limits<double>::infinity() : s->second.f;
      counters.replayed.fetch_add(1);
    }
    BatchWait wait;
    wait.left = asked.size();
    for (const std::size_t i : asked) {
      const std::int64_t id = first_id + static_cast<std::int64_t>(i);
      pool.submit(study.id, id, xs[i], [&, i, id](std::exception_ptr error, const EvaluationOutcome& out) {
        if (!error) {
          try {
            StoredEvaluation e;
            e.study = study.id;
            e.id = id;
            e.x = xs[i];
            e.failed = out.failed;
            e.f = out.failed ? penalty : out.ise;
            e.worker = out.worker;
            e.attempt = out.attempt;
            e.seconds = out.seconds;
            if (!store.record_evaluation(e)) spdlog::warn("{} evaluation {} was already stored", study.id, id);
            values[i] = out.ise;
            counters.evaluated.fetch_add(1);
          } catch (...) {
            error = std::current_exception();
          }
        }
        std::lock_guard lock(wait.mutex);
        if (error && !wait.error) wait.error = error;
        --wait.left;
        wait.done.notify_all();
      });
    }
    std::unique_lock lock(wait.mutex);
    wait.done.wait(lock, [&] { return wait.left == 0; });
    if (wait.error) std::rethrow_exception(wait.error);
    return values;
  };

  const Evaluator::Observer on_record = [&](const EvaluationRecord& r) {
    if (observer.evaluation) observer.evaluation(study.id, r);
  };
  try {
    const OptimizationResult r = optimize(SearchSpace(study.tuning.parameters), batch, study.tuning.options,
                                          objective.scenario_values(), on_record);
    record.status = StudyStatus::done;
    record.evaluations = r.evaluations;
    record.failures = r.failures;
    record.best_f = r.best_f;
    record.best_x = r.best_x;
    record.wall_time_s = r.wall_time_s;
    record.stop_reason = std::string(to_string(r.stop_reason));
    record.message.clear();
  } catch (const EvaluationError& e) {
    if (pool.cancelled()) {
      record.status = StudyStatus::running;  // resumable: nothing of it is lost
      record.message = e.what();
      pool.retire_study(study.id);
      if (observer.study_finished) observer.study_finished(record);
      return record;
    }
    record.status = StudyStatus::failed;
    record.message = e.what();
  } catch (const std::exception& e) {
    record.status = StudyStatus::failed;
    record.message = e.what();
  }
  if (record.status == StudyStatus::failed) spdlog::error("study {} failed: {}", study.id, record.message);
  store.finish_study(record);
  pool.retire_study(study.id);
  if (observer.study_finished) observer.study_finished(record);
  return record;
}

}  // namespace

bool CampaignOutcome::ok() const {
  if (interrupted) return false;
  for (const StudyRecord& s : studies) {
    if (s.status != StudyStatus::done) return false;
  }
  return true;
}

CampaignOutcome run_campaign(const CampaignConfig& config, CampaignStore& store, WorkerPool& pool,
                             const CampaignObserver& observer) {
  for (const StudyConfig& s : config.studies) store.add_study(s.id, to_json(s));
  std::vector<const StudyConfig*> todo;
  for (const StudyConfig& s : config.studies) {
    const auto stored = store.study(s.id);
    if (stored && stored->status == StudyStatus::done) {
      if (observer.study_finished) observer.study_finished(*stored);
      continue;
    }
    todo.push_back(&s);
  }

  Counters counters;
  std::atomic<std::size_t> next{0};
  const std::size_t limit = config.settings.concurrent_studies > 0
                                ? static_cast<std::size_t>(config.settings.concurrent_studies)
                                : todo.size();
  const std::size_t threads = std::min(limit, todo.size());
  std::vector<std::thread> pool_threads;
  std::mutex error_mutex;
  std::string first_error;
  for (std::size_t t = 0; t < threads; ++t) {
    pool_threads.emplace_back([&] {
      for (std::size_t i = next.fetch_add(1); i < todo.size(); i = next.fetch_add(1)) {
        if (counters.interrupted.load()) return;
        try {
          const StudyRecord r = run_study(*todo[i], store, pool, observer, counters);
          if (r.status == StudyStatus::running) counters.interrupted.store(true);
        } catch (const std::exception& e) {
          // Only the store can fail here (run_study catches the study's own errors): stop, keep what is stored.
          std::lock_guard lock(error_mutex);
          if (first_error.empty()) first_error = todo[i]->id + ": " + e.what();
          counters.interrupted.store(true);
          pool.cancel("campaign stopped: " + first_error);
        }
      }
    });
  }
  for (auto& t : pool_threads) t.join();
  if (!first_error.empty()) throw StoreError(first_error);

  CampaignOutcome out;
  for (const StudyConfig& s : config.studies) out.studies.push_back(store.study(s.id).value());
  out.evaluated = counters.evaluated.load();
  out.replayed = counters.replayed.load();
  out.interrupted = counters.interrupted.load();
  return out;
}

}  // namespace pma::optimizer
