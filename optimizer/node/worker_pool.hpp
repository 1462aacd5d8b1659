#pragma once
/// @file
/// The optimizer's side of the distributed evaluations: one DDS participant that publishes each study's StudySpec,
/// spreads evaluation requests over the live `pma worker` processes, and hands every accepted result back exactly
/// once. The protocol (topics in transport/topics.hpp, types in idl/pma.idl):
///
///   pma/worker_status       worker -> all    latest, keyed by worker: a heartbeat every 0.2 s (state ready or
///                                            leaving, capacity, queue length, backends). A worker silent for
///                                            worker_timeout is gone; one that says `leaving` gets no new work;
///                                            `leaving` with queued 0 is a goodbye: the worker abandoned what it
///                                            held, and is gone at once.
///   pma/study               optimizer -> all latest, keyed by (session, study), TRANSIENT_LOCAL: what a study
///                                            evaluates (scenario JSON, tuned gains, backend); a late worker still
///                                            gets it; unregistered when the study ends.
///   pma/evaluation_request  optimizer -> one queue, keyed by the worker it is addressed to: (session, study,
///                                            evaluation) is the request id, `attempt` counts re-sends.
///   pma/evaluation_result   worker -> all    queue, keyed by the worker: the answer, x echoed.
///
/// Rules: at most `capacity` requests in flight per worker (one running, the rest queued there); a request
/// unanswered for request_timeout is re-sent to another worker (the first one keeps it counted against its capacity
/// until it answers or is gone); a gone worker's requests are re-sent at once; the first valid result of a request is
/// accepted and every later one (a re-sent copy, a worker that came back) is ignored and counted as a duplicate. A
/// worker that answers `error` (it could not run the episode) has the request re-sent; after max_attempts errors the
/// request fails. Which worker answers never changes a value: the episode is deterministic.
///
/// The rules are decided by the pure Scheduler (optimizer/core/scheduler.hpp); this participant turns samples into
/// its calls and its actions into writes. One mutex guards the scheduler; one thread applies results, ticks it, and
/// makes every write and callback outside the lock.

#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimizer/core/scheduler.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "transport/transport_options.hpp"

namespace pma::optimizer {

struct PoolOptions {
  int domain = 0;
  net::Transport transport = net::Transport::shm;
  std::string session;  ///< unique on the domain (1..64 of [A-Za-z0-9_.-]): results of others are ignored
  double request_timeout_s = 30.0;
  double worker_timeout_s = 3.0;
  int capacity = 2;      ///< requests in flight per worker, at most (also bounded by the worker's own)
  int max_attempts = 5;  ///< worker errors after which a request fails
};

/// Throws std::invalid_argument naming the field.
void validate(const PoolOptions& options);

/// A request no worker could evaluate (max_attempts errors), or the pool shut down before it was answered.
class EvaluationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WorkerView {
  std::string name;
  std::string host;
  long pid = 0;
  WorkerState state = WorkerState::ready;
  int capacity = 0;
  int in_flight = 0;  ///< our requests it holds
  std::int64_t answered = 0;
};

/// The pool's counters (SchedulerStats: workers ready, pending, in flight, accepted, re-sent, duplicates, lost).
using PoolStats = SchedulerStats;

class WorkerPool {
 public:
  /// Called once per request, on the pool's thread: with the accepted outcome, or with an EvaluationError.
  using Done = std::function<void(std::exception_ptr error, const EvaluationOutcome& outcome)>;

  /// Throws std::invalid_argument for invalid options, net::DdsError when the participant cannot be created.
  explicit WorkerPool(PoolOptions options);
  /// Fails every unanswered request with EvaluationError, then leaves the domain.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Publishes what a study evaluates; must precede its requests.
  void publish_study(const std::string& study, Backend backend, const std::vector<std::string>& parameters,
                     const std::string& scenario_json);
  /// The study is over: its spec is unregistered (workers forget it).
  void retire_study(const std::string& study);

  /// Queues one evaluation (x: the gains in the study's parameter order). `done` runs exactly once.
  void submit(const std::string& study, std::int64_t evaluation, std::vector<double> x, Done done);

  /// Fails every unanswered request, and every later submit, with EvaluationError(reason) (e.g. on SIGINT).
  void cancel(const std::string& reason);
  [[nodiscard]] bool cancelled() const;

  [[nodiscard]] PoolStats stats() const;
  [[nodiscard]] std::vector<WorkerView> workers() const;
  [[nodiscard]] const PoolOptions& options() const { return options_; }

 private:
  struct Impl;
  PoolOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pma::optimizer
