#pragma once
/// @file
/// Runs a tuning campaign: its studies concurrently (each in its own thread, `concurrent_studies` at once), every
/// evaluation through the worker pool, every answer stored in the campaign's SQLite database as it comes.
///
/// Reproducible whatever the number of workers: a study's solver is deterministic given its seed and the values it
/// receives; independent points go to the pool as one batch and are recorded in id order; an episode's ISE does not
/// depend on the worker that ran it. (A `max_time` budget is the exception: it depends on the machine.)
///
/// Resumable: a study marked done is not run again; any other study is run from its start, and each evaluation
/// whose id is already stored is answered from the database instead of the pool (its gains must equal the stored
/// ones bit for bit, or the study fails: the stored run was not this one). A request in flight when the optimizer
/// died was never stored, so it is simply asked again: nothing stored is redone, nothing answered is lost.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "optimizer/core/evaluator.hpp"
#include "optimizer/node/worker_pool.hpp"
#include "optimizer/output/campaign_store.hpp"
#include "optimizer/tuning/campaign_config.hpp"

namespace pma::optimizer {

/// What the runner reports while it runs (the progress display). Called from the study threads, concurrently.
struct CampaignObserver {
  std::function<void(const StudyConfig&, std::int64_t stored)> study_started;
  std::function<void(const std::string& study, const EvaluationRecord&)> evaluation;
  std::function<void(const StudyRecord&)> study_finished;
};

struct CampaignOutcome {
  std::vector<StudyRecord> studies;  ///< in campaign order, as stored at the end
  std::int64_t evaluated = 0;        ///< answered by the pool in this session
  std::int64_t replayed = 0;         ///< answered from the database (resume)
  bool interrupted = false;          ///< the pool was cancelled: unfinished studies stay `running`
  [[nodiscard]] bool ok() const;     ///< every study done
};

/// Adds the campaign's studies to the store (those already there are kept) and runs every study not done yet.
/// A study that fails (an evaluation no worker could run, a mismatch with the stored evaluations) is stored as
/// failed with the reason; the others go on.
CampaignOutcome run_campaign(const CampaignConfig& config, CampaignStore& store, WorkerPool& pool,
                             const CampaignObserver& observer = {});

}  // namespace pma::optimizer
