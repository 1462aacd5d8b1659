#pragma once
/// @file
/// The scheduling decisions of the worker pool (optimizer/node/worker_pool.hpp), without DDS, threads or a clock of
/// its own: which worker gets which evaluation request, when a request is re-sent, which result is accepted. The
/// caller feeds it heartbeats, submissions and results, calls tick(now) to learn what to send, and does the I/O; every
/// time is a value it passes in, so a test drives it with a fake clock.
///
/// Rules:
///   - a worker is usable for a study when its state is `ready`, it runs the study's backend, and it holds fewer than
///     min(options.capacity, its own capacity) of our requests;
///   - a pending request goes to a usable worker that does not hold a copy of it yet if there is one, else to any
///     usable one; among those, to the one with the most free places (ties: the first by name);
///   - a worker silent for more than worker_timeout is gone: it is forgotten and every request it held whose copies
///     were all on it is pending again, at the front of the queue; one that says it left (forget) is gone at once;
///   - a request whose newest copy is unanswered for more than request_timeout is pending again; the stalled worker
///     keeps its copy counted against its capacity until it answers or is gone;
///   - a result is accepted when it answers a copy still live (same worker, same attempt) with the gains sent; the
///     first accepted answer (ok or diverged) completes the request, and every later one is a duplicate;
///   - an `error` answer re-queues the request once no other copy is live; the max_attempts-th error fails it.

#include <chrono>
#include <compare>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pma::optimizer {

/// A request's identity within a session; `attempt` numbers its copies.
struct RequestId {
  std::string study;
  std::int64_t evaluation = 0;
  friend auto operator<=>(const RequestId&, const RequestId&) = default;
};

struct SchedulerOptions {
  double request_timeout_s = 30.0;  ///< > 0
  double worker_timeout_s = 3.0;    ///< > 0
  int capacity = 2;                 ///< >= 1: requests in flight per worker, at most (also bounded by its own)
  int max_attempts = 5;             ///< >= 1: worker errors after which a request fails
};

/// Throws std::invalid_argument naming the field.
void validate(const SchedulerOptions& options);

/// `ready` workers get new requests; `leaving` ones only finish what they hold.
enum class WorkerState { ready, leaving };

/// What a worker's heartbeat tells the scheduler.
struct WorkerHeartbeat {
  std::string name;
  WorkerState state = WorkerState::ready;
  int capacity = 0;                   ///< requests it accepts at once (one running, the rest queued)
  std::vector<std::string> backends;  ///< e.g. {"inproc", "dds"}
};

enum class ResultStatus { ok, diverged, error };

/// A worker's answer to one copy of a request.
struct WorkerResult {
  std::string worker;
  RequestId request;
  std::uint32_t attempt = 0;
  std::vector<double> x;  ///< echoed: must equal the gains sent
  ResultStatus status = ResultStatus::ok;
  double ise = 0.0;
  double seconds = 0.0;
  std::string message;  ///< why, for an error
};

/// An accepted answer.
struct EvaluationOutcome {
  double ise = 0.0;     ///< +infinity when the episode diverged
  bool failed = false;  ///< the episode diverged
  std::string worker;
  std::uint32_t attempt = 0;  ///< of the accepted answer
  double seconds = 0.0;       ///< the worker's time for the episode
};

/// What on_result made of a result.
struct ResultVerdict {
  enum class Kind {
    accepted,   ///< the request is complete: `outcome`
    duplicate,  ///< ignored: already answered, or not a live copy of a request (late, re-sent, foreign)
    retry,      ///< a worker error: the request is re-sent (now or when its other copies fail)
    failed,     ///< the max_attempts-th worker error: the request is complete, `error` says why
  };
  Kind kind = Kind::duplicate;
  EvaluationOutcome outcome;
  std::string error;
};

/// One copy of a request to write.
struct RequestSend {
  std::string worker;
  RequestId request;
  std::uint32_t attempt = 0;
  std::vector<double> x;
};

/// A worker declared gone, with the number of our requests it held.
struct LostWorker {
  std::string name;
  std::size_t requests = 0;
};

/// A request re-queued because its newest copy, on `worker`, was unanswered for request_timeout.
struct OverdueRequest {
  RequestId request;
  std::string worker;
};

/// What one tick decided, in the order it decided it: lost workers, overdue requests, then the copies to send.
struct TickActions {
  std::vector<LostWorker> lost;
  std::vector<OverdueRequest> overdue;
  std::vector<RequestSend> sends;
  [[nodiscard]] bool empty() const { return lost.empty() && overdue.empty() && sends.empty(); }
};

struct SchedulerStats {
  int workers = 0;             ///< live, ready
  std::int64_t pending = 0;    ///< waiting for a worker
  std::int64_t in_flight = 0;  ///< sent, not answered
  std::int64_t accepted = 0;
  std::int64_t resent = 0;      ///< re-sends after a timeout, a lost worker or a worker error
  std::int64_t duplicates = 0;  ///< results ignored because the request was already answered
  std::int64_t lost_workers = 0;
};

struct WorkerSummary {
  std::string name;
  WorkerState state = WorkerState::ready;
  int capacity = 0;           ///< its own
  int in_flight = 0;          ///< our requests it holds
  std::int64_t answered = 0;  ///< its accepted answers
};

class Scheduler {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;

  /// Throws std::invalid_argument for invalid options.
  explicit Scheduler(SchedulerOptions options);

  /// Records a heartbeat received at `now`. Returns true when the worker is new to the scheduler (it joined, or came
  /// back after it was declared gone).
  bool heartbeat(const WorkerHeartbeat& beat, TimePoint now);

  /// The worker left and abandoned what it held: it is gone at once, as a silent one is after worker_timeout (not
  /// counted as lost). Returns how many of our requests it held, or nullopt when it is not known.
  std::optional<std::size_t> forget(const std::string& worker);

  /// Declares a study and the backend its requests need; must precede its submissions.
  void add_study(const std::string& study, const std::string& backend);
  [[nodiscard]] bool has_study(const std::string& study) const;

  /// Queues a request (x: the gains). Throws std::logic_error for an undeclared study or an id already submitted and
  /// not complete.
  void submit(const RequestId& id, std::vector<double> x);

  /// Judges one result; an accepted or failed request is complete and forgotten.
  ResultVerdict on_result(const WorkerResult& result);

  /// Declares silent workers gone, re-queues overdue requests, and places every pending request it can.
  TickActions tick(TimePoint now);

  /// Forgets every request that is not complete and returns their ids, in order; workers stay.
  std::vector<RequestId> cancel_all();

  [[nodiscard]] SchedulerStats stats() const;
  /// The live workers, by name.
  [[nodiscard]] std::vector<WorkerSummary> workers() const;
  [[nodiscard]] const SchedulerOptions& options() const { return options_; }

 private:
  struct Copy {
    std::string worker;
    std::uint32_t attempt = 0;
    TimePoint sent;
  };
  struct Request {
    std::vector<double> x;
    std::vector<Copy> copies;  // live copies, oldest first
    std::uint32_t next_attempt = 0;
    int errors = 0;
    bool queued = false;  // in pending_
    std::string last_error;
  };
  struct Worker {
    WorkerHeartbeat beat;
    TimePoint seen;
    std::set<RequestId> holding;  // our requests sent to it and not answered by it
    std::int64_t answered = 0;
  };

  void expire_workers(TimePoint now, TickActions& actions);
  /// Forgets the worker and re-queues the requests whose copies were all on it; returns the next worker.
  std::map<std::string, Worker>::iterator drop(std::map<std::string, Worker>::iterator w);
  void resend_overdue(TimePoint now, TickActions& actions);
  void assign(TimePoint now, TickActions& actions);
  void requeue(const RequestId& id, Request& request, bool front);
  void unqueue(const RequestId& id, Request& request);
  [[nodiscard]] int places(const Worker& w) const;
  [[nodiscard]] bool usable(const Worker& w, const std::string& backend) const;

  SchedulerOptions options_;
  Clock::duration request_timeout_;
  Clock::duration worker_timeout_;
  std::map<std::string, Worker> workers_;
  std::map<std::string, std::string> study_backend_;
  std::map<RequestId, Request> requests_;
  std::deque<RequestId> pending_;
  SchedulerStats stats_;
};

}  // namespace pma::optimizer
