#include "optimizer/node/worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <string_view>
#include <thread>

#include "idl/pmaPubSubTypes.h"
#include "optimizer/node/tuning_messages.hpp"
#include "transport/dds_node.hpp"
#include "transport/messages.hpp"

namespace pma::optimizer {

using namespace std::chrono_literals;

namespace {

std::vector<std::string> split_backends(std::string_view list) {
  std::vector<std::string> out;
  for (std::size_t begin = 0; begin <= list.size();) {
    const std::size_t end = std::min(list.find(',', begin), list.size());
    if (end > begin) out.emplace_back(list.substr(begin, end - begin));
    begin = end + 1;
  }
  return out;
}

WorkerHeartbeat heartbeat_of(const msg::WorkerStatus& s) {
  WorkerHeartbeat beat;
  beat.name = s.worker().to_string();
  beat.state = from_msg(s.state());
  beat.capacity = static_cast<int>(std::min<std::uint32_t>(s.capacity(), std::numeric_limits<int>::max()));
  beat.backends = split_backends(s.backends().to_string());
  return beat;
}

WorkerResult result_of(const msg::EvaluationResult& r) {
  WorkerResult out;
  out.worker = r.worker().to_string();
  out.request = {r.study().to_string(), r.evaluation()};
  out.attempt = r.attempt();
  out.x = r.x();
  out.status = from_msg(r.status());
  out.ise = r.ise();
  out.seconds = r.seconds();
  out.message = r.message().to_string();
  return out;
}

SchedulerOptions scheduler_options(const PoolOptions& o) {
  return {o.request_timeout_s, o.worker_timeout_s, o.capacity, o.max_attempts};
}

}  // namespace

void validate(const PoolOptions& o) {
  try {
    net::validate_run_id(o.session);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("session: ") + e.what());
  }
  if (o.capacity < 1 || o.capacity > 16) throw std::invalid_argument("capacity: expected an integer in 1..16");
  validate(scheduler_options(o));
}

/// The participant: its DDS entities, and under `mutex` the scheduler with what only the node needs (the callbacks,
/// the workers' host and pid, the results not applied yet). Its thread applies results and ticks the scheduler; the
/// DDS callbacks only queue and wake it.
struct WorkerPool::Impl {
  struct WorkerInfo {
    std::string host;
    long pid = 0;
  };

  explicit Impl(const PoolOptions& o) : options(o), scheduler(scheduler_options(o)) {}

  void on_status(const msg::WorkerStatus& s);
  void on_result(const msg::EvaluationResult& r);
  void run();
  /// Applies one result under the lock; the callback it completes, if any, is appended to `calls`.
  void apply(const WorkerResult& r, std::vector<std::function<void()>>& calls);

  const PoolOptions options;
  std::unique_ptr<net::DdsNode> node;
  net::Writer<msg::StudySpec>* spec_writer = nullptr;
  net::Writer<msg::EvaluationRequest>* request_writer = nullptr;

  mutable std::mutex mutex;
  std::condition_variable wake;
  bool stopping = false;
  std::string cancelled;  ///< non-empty once cancel() was called: the reason
  Scheduler scheduler;
  std::map<RequestId, Done> done;  ///< one per request the scheduler has not completed
  std::map<std::string, WorkerInfo> info;
  std::deque<WorkerResult> results;
  std::thread thread;
};

WorkerPool::WorkerPool(PoolOptions options) : options_(std::move(options)) {
  validate(options_);
  impl_ = std::make_unique<Impl>(options_);
  Impl& p = *impl_;
  p.node = std::make_unique<net::DdsNode>(options_.domain, "pma-optimizer-" + options_.session, options_.transport);
  p.spec_writer = &p.node->make_writer(net::topics::kStudy);
  p.request_writer = &p.node->make_writer(net::topics::kEvaluationRequest);
  p.node->make_reader(net::topics::kWorkerStatus, [&p](const msg::WorkerStatus& s) { p.on_status(s); });
  p.node->make_reader(net::topics::kEvaluationResult, [&p](const msg::EvaluationResult& r) { p.on_result(r); });
  p.thread = std::thread([&p] { p.run(); });
}

WorkerPool::~WorkerPool() {
  Impl& p = *impl_;
  {
    std::lock_guard lock(p.mutex);
    p.stopping = true;
  }
  p.wake.notify_all();
  if (p.thread.joinable()) p.thread.join();
  p.node.reset();  // no callback after this point
  const auto error = std::make_exception_ptr(EvaluationError("the worker pool shut down before the answer came"));
  for (auto& [id, done] : p.done) done(error, {});
}

void WorkerPool::publish_study(const std::string& study, Backend backend, const std::vector<std::string>& parameters,
                               const std::string& scenario_json) {
  if (parameters.size() > msg::MAX_PARAMETERS) {
    throw std::invalid_argument("study " + study + ": at most " + std::to_string(msg::MAX_PARAMETERS) +
                                " parameters can be tuned over DDS");
  }
  if (scenario_json.size() >= msg::MAX_SCENARIO_BYTES) {
    throw std::invalid_argument("study " + study + ": the resolved scenario has " +
                                std::to_string(scenario_json.size()) + " bytes, expected fewer than " +
                                std::to_string(msg::MAX_SCENARIO_BYTES));
  }
  net::validate_run_id(study);
  msg::StudySpec spec;
  spec.campaign(options_.session);
  spec.study(study);
  spec.backend(to_msg(backend));
  for (const auto& p : parameters) spec.parameters().push_back(net::bounded(p, 16));
  spec.scenario_json(scenario_json);
  {
    std::lock_guard lock(impl_->mutex);
    // The scheduler matches it against the names the workers list in WorkerStatus.backends.
    impl_->scheduler.add_study(study, std::string(to_string(backend)));
  }
  if (!impl_->spec_writer->write(spec)) throw net::DdsError("cannot publish the spec of study " + study);
}

void WorkerPool::retire_study(const std::string& study) {
  msg::StudySpec key;
  key.campaign(options_.session);
  key.study(study);
  impl_->spec_writer->unregister(key);
}

void WorkerPool::cancel(const std::string& reason) {
  std::map<RequestId, Done> done;
  {
    std::lock_guard lock(impl_->mutex);
    impl_->cancelled = reason.empty() ? "cancelled" : reason;
    impl_->scheduler.cancel_all();
    done.swap(impl_->done);
  }
  const auto error = std::make_exception_ptr(EvaluationError(reason));
  for (auto& [id, call] : done) call(error, {});
}

bool WorkerPool::cancelled() const {
  std::lock_guard lock(impl_->mutex);
  return !impl_->cancelled.empty();
}

void WorkerPool::submit(const std::string& study, std::int64_t evaluation, std::vector<double> x, Done done) {
  if (x.size() > msg::MAX_PARAMETERS) throw std::invalid_argument("evaluation: too many parameters");
  {
    std::unique_lock lock(impl_->mutex);
    if (!impl_->cancelled.empty()) {
      const std::string reason = impl_->cancelled;
      lock.unlock();
      done(std::make_exception_ptr(EvaluationError(reason)), {});
      return;
    }
    const RequestId id{study, evaluation};
    impl_->scheduler.submit(id, std::move(x));  // throws for an unpublished study or a second submit
    impl_->done.emplace(id, std::move(done));
  }
  impl_->wake.notify_all();
}

PoolStats WorkerPool::stats() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->scheduler.stats();
}

std::vector<WorkerView> WorkerPool::workers() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<WorkerView> out;
  for (const WorkerSummary& w : impl_->scheduler.workers()) {
    const Impl::WorkerInfo& i = impl_->info.at(w.name);
    out.push_back({w.name, i.host, i.pid, w.state, w.capacity, w.in_flight, w.answered});
  }
  return out;
}

void WorkerPool::Impl::on_status(const msg::WorkerStatus& s) {
  const WorkerHeartbeat beat = heartbeat_of(s);
  {
    std::lock_guard lock(mutex);
    if (beat.state == WorkerState::leaving && s.queued() == 0) {
      // Its goodbye: it abandoned what it held, which is re-sent now rather than after worker_timeout.
      if (const auto held = scheduler.forget(beat.name)) {
        spdlog::info("worker {} left; re-sending the {} request(s) it abandoned", beat.name, *held);
        info.erase(beat.name);
      }
      wake.notify_all();
      return;
    }
    info[beat.name] = {s.host().to_string(), static_cast<long>(s.pid())};
    if (scheduler.heartbeat(beat, Scheduler::Clock::now())) {
      spdlog::info("worker {} joined (host {}, pid {}, capacity {}, backends {})", beat.name, s.host().to_string(),
                   s.pid(), s.capacity(), s.backends().to_string());
    }
  }
  wake.notify_all();
}

void WorkerPool::Impl::on_result(const msg::EvaluationResult& r) {
  if (r.campaign().to_string() != options.session) return;
  WorkerResult result = result_of(r);
  {
    std::lock_guard lock(mutex);
    results.push_back(std::move(result));
  }
  wake.notify_all();
}

void WorkerPool::Impl::apply(const WorkerResult& r, std::vector<std::function<void()>>& calls) {
  const ResultVerdict v = scheduler.on_result(r);
  switch (v.kind) {
    case ResultVerdict::Kind::duplicate:
      spdlog::debug("ignored a result of {} #{} from {} (attempt {})", r.request.study, r.request.evaluation, r.worker,
                    r.attempt);
      return;
    case ResultVerdict::Kind::accepted: {
      auto it = done.find(r.request);
      calls.push_back([call = std::move(it->second), out = v.outcome] { call(nullptr, out); });
      done.erase(it);
      return;
    }
    case ResultVerdict::Kind::retry:
    case ResultVerdict::Kind::failed: break;
  }
  spdlog::warn("worker {} could not evaluate {} #{}: {}", r.worker, r.request.study, r.request.evaluation, r.message);
  if (v.kind == ResultVerdict::Kind::failed) {
    auto it = done.find(r.request);
    calls.push_back(
        [call = std::move(it->second), error = std::make_exception_ptr(EvaluationError(v.error))] { call(error, {}); });
    done.erase(it);
  }
}

void WorkerPool::Impl::run() {
  std::unique_lock lock(mutex);
  while (!stopping) {
    std::vector<std::function<void()>> calls;
    while (!results.empty()) {
      apply(results.front(), calls);
      results.pop_front();
    }
    const TickActions actions = scheduler.tick(Scheduler::Clock::now());
    for (const LostWorker& w : actions.lost) {
      spdlog::warn("worker {} is gone (silent for {:.1f} s); re-sending its {} request(s)", w.name,
                   options.worker_timeout_s, w.requests);
      info.erase(w.name);
    }
    for (const OverdueRequest& o : actions.overdue) {
      spdlog::warn("{} evaluation {} unanswered by {} for {:.0f} s: re-sending", o.request.study, o.request.evaluation,
                   o.worker, options.request_timeout_s);
    }
    if (!calls.empty() || !actions.sends.empty()) {
      std::vector<msg::EvaluationRequest> requests;
      requests.reserve(actions.sends.size());
      for (const RequestSend& s : actions.sends) {
        msg::EvaluationRequest req;
        req.worker(s.worker);
        req.campaign(options.session);
        req.study(s.request.study);
        req.evaluation(s.request.evaluation);
        req.attempt(s.attempt);
        req.x(s.x);
        requests.push_back(std::move(req));
      }
      // Outside the lock: a worker in this process may answer from inside write() (intraprocess delivery).
      lock.unlock();
      for (const auto& r : requests) {
        if (!request_writer->write(r)) {
          spdlog::error("cannot publish a request to worker {} (it is re-sent after the request timeout)",
                        r.worker().to_string());
        }
      }
      for (auto& call : calls) call();
      lock.lock();
      continue;
    }
    wake.wait_for(lock, 50ms);
  }
}

}  // namespace pma::optimizer
