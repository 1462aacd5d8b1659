#include "optimizer/node/worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "transport/messages.hpp"

namespace pma::optimizer {

using namespace std::chrono_literals;

void validate(const PoolOptions& o) {
  try {
    net::validate_run_id(o.session);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("session: ") + e.what());
  }
  if (!(o.request_timeout_s > 0.0) || !std::isfinite(o.request_timeout_s)) {
    throw std::invalid_argument("request_timeout: expected a number of seconds > 0");
  }
  if (!(o.worker_timeout_s > 0.0) || !std::isfinite(o.worker_timeout_s)) {
    throw std::invalid_argument("worker_timeout: expected a number of seconds > 0");
  }
  if (o.capacity < 1 || o.capacity > 16) throw std::invalid_argument("capacity: expected an integer in 1..16");
  if (o.max_attempts < 1) throw std::invalid_argument("max_attempts: expected an integer >= 1");
}

WorkerPool::WorkerPool(PoolOptions options) : options_(std::move(options)) {
  validate(options_);
  node_ = std::make_unique<net::DdsNode>(options_.domain, "pma-optimizer-" + options_.session, options_.transport);
  spec_writer_ = &node_->make_writer(net::topics::kStudy);
  request_writer_ =
      &node_->make_writer(net::topics::kEvaluationRequest);
  node_->make_reader(net::topics::kWorkerStatus, [this](const msg::WorkerStatus& s) { on_status(s); });
  node_->make_reader(net::topics::kEvaluationResult, [this](const msg::EvaluationResult& r) { on_result(r); });
  thread_ = std::thread([this] { run(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  node_.reset();  // no callback after this point
  const auto error = std::make_exception_ptr(EvaluationError("the worker pool shut down before the answer came"));
  for (auto& [key, flight] : flights_) flight.done(error, {});
}

void WorkerPool::publish_study(const std::string& study, const std::string& backend,
                               const std::vector<std::string>& parameters, const std::string& scenario_json) {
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
  spec.backend(backend);
  for (const auto& p : parameters) spec.parameters().push_back(net::bounded(p, 16));
  spec.scenario_json(scenario_json);
  {
    std::lock_guard lock(mutex_);
    study_backend_[study] = backend;
  }
  if (!spec_writer_->write(spec)) throw net::DdsError("cannot publish the spec of study " + study);
}

void WorkerPool::retire_study(const std::string& study) {
  msg::StudySpec key;
  key.campaign(options_.session);
  key.study(study);
  spec_writer_->unregister(key);
}

void WorkerPool::cancel(const std::string& reason) {
  std::map<Key, Flight> flights;
  {
    std::lock_guard lock(mutex_);
    cancelled_ = reason.empty() ? "cancelled" : reason;
    flights.swap(flights_);
    pending_.clear();
    for (auto& [name, w] : workers_) w.holding.clear();
  }
  const auto error = std::make_exception_ptr(EvaluationError(reason));
  for (auto& [key, flight] : flights) flight.done(error, {});
}

bool WorkerPool::cancelled() const {
  std::lock_guard lock(mutex_);
  return !cancelled_.empty();
}

void WorkerPool::submit(const std::string& study, std::int64_t evaluation, std::vector<double> x, Done done) {
  if (x.size() > msg::MAX_PARAMETERS) throw std::invalid_argument("evaluation: too many parameters");
  {
    std::unique_lock lock(mutex_);
    if (!cancelled_.empty()) {
      lock.unlock();
      done(std::make_exception_ptr(EvaluationError(cancelled_)), {});
      return;
    }
    if (study_backend_.count(study) == 0) throw std::logic_error("study " + study + " was not published");
    Key key{study, evaluation};
    auto [it, inserted] = flights_.try_emplace(key);
    if (!inserted) throw std::logic_error("evaluation " + std::to_string(evaluation) + " of " + study + " submitted twice");
    it->second.x = std::move(x);
    it->second.done = std::move(done);
    requeue(key, it->second, false);
  }
  wake_.notify_all();
}

PoolStats WorkerPool::stats() const {
  std::lock_guard lock(mutex_);
  PoolStats s = stats_;
  s.workers = 0;
  for (const auto& [name, w] : workers_) s.workers += w.status.state().to_string() == "ready" ? 1 : 0;
  s.pending = static_cast<std::int64_t>(pending_.size());
  s.in_flight = 0;
  for (const auto& [key, f] : flights_) s.in_flight += f.assignments.empty() ? 0 : 1;
  return s;
}

std::vector<WorkerView> WorkerPool::workers() const {
  std::lock_guard lock(mutex_);
  std::vector<WorkerView> out;
  for (const auto& [name, w] : workers_) {
    out.push_back({name, w.status.host().to_string(), static_cast<long>(w.status.pid()), w.status.state().to_string(),
                   static_cast<int>(w.status.capacity()), static_cast<int>(w.holding.size()), w.answered});
  }
  return out;
}

void WorkerPool::on_status(const msg::WorkerStatus& s) {
  {
    std::lock_guard lock(mutex_);
    const std::string name = s.worker().to_string();
    auto [it, inserted] = workers_.try_emplace(name);
    it->second.status = s;
    it->second.seen = Clock::now();
    if (inserted) {
      spdlog::info("worker {} joined (host {}, pid {}, capacity {}, backends {})", name, s.host().to_string(), s.pid(),
                   s.capacity(), s.backends().to_string());
    }
  }
  wake_.notify_all();
}

void WorkerPool::on_result(const msg::EvaluationResult& r) {
  if (r.campaign().to_string() != options_.session) return;
  {
    std::lock_guard lock(mutex_);
    results_.push_back(r);
  }
  wake_.notify_all();
}

bool WorkerPool::usable(const Worker& w, const std::string& backend) const {
  if (w.status.state().to_string() != "ready") return false;
  const int capacity = std::min<int>(options_.capacity, static_cast<int>(w.status.capacity()));
  if (static_cast<int>(w.holding.size()) >= capacity) return false;
  const std::string backends = "," + w.status.backends().to_string() + ",";
  return backends.find("," + backend + ",") != std::string::npos;
}

void WorkerPool::requeue(const Key& key, Flight& flight, bool front) {
  if (flight.queued) return;
  flight.queued = true;
  if (front) {
    pending_.push_front(key);
  } else {
    pending_.push_back(key);
  }
}

void WorkerPool::handle_result(const msg::EvaluationResult& r, std::vector<std::function<void()>>& calls) {
  const Key key{r.study().to_string(), r.evaluation()};
  const std::string worker = r.worker().to_string();
  const auto w = workers_.find(worker);
  if (w != workers_.end()) w->second.holding.erase(key);
  const auto it = flights_.find(key);
  if (it == flights_.end()) {
    ++stats_.duplicates;  // answered before (a re-sent copy, or a worker that came back)
    spdlog::debug("ignored a late result of {} #{} from {}", key.first, key.second, worker);
    return;
  }
  Flight& f = it->second;
  auto a = std::find_if(f.assignments.begin(), f.assignments.end(),
                        [&](const Assignment& x) { return x.worker == worker && x.attempt == r.attempt(); });
  if (a == f.assignments.end() || r.x() != f.x) {
    ++stats_.duplicates;  // not a copy we sent (an older attempt of a worker that was declared gone, or garbage)
    return;
  }
  f.assignments.erase(a);
  const std::string status = r.status().to_string();
  if (status == "ok" || status == "diverged") {
    EvaluationOutcome out;
    out.failed = status != "ok" || !std::isfinite(r.ise());
    out.ise = out.failed ? std::numeric_limits<double>::infinity() : r.ise();
    out.worker = worker;
    out.attempt = r.attempt();
    out.seconds = r.seconds();
    if (w != workers_.end()) ++w->second.answered;
    ++stats_.accepted;
    if (f.queued) pending_.erase(std::find(pending_.begin(), pending_.end(), key));
    calls.push_back([done = std::move(f.done), out] { done(nullptr, out); });
    flights_.erase(it);
    return;
  }
  ++f.errors;
  f.last_error = worker + ": " + std::string(r.message().to_string());
  spdlog::warn("worker {} could not evaluate {} #{}: {}", worker, key.first, key.second, r.message().to_string());
  if (f.errors >= options_.max_attempts) {
    if (f.queued) pending_.erase(std::find(pending_.begin(), pending_.end(), key));
    auto error = std::make_exception_ptr(EvaluationError(
        key.first + " evaluation " + std::to_string(key.second) + " failed on " + std::to_string(f.errors) +
        " attempts; last: " + f.last_error));
    calls.push_back([done = std::move(f.done), error] { done(error, {}); });
    flights_.erase(it);
    return;
  }
  if (f.assignments.empty()) {
    ++stats_.resent;
    requeue(key, f, true);
  }
}

void WorkerPool::expire_workers(Clock::time_point now) {
  const auto timeout = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.worker_timeout_s));
  for (auto w = workers_.begin(); w != workers_.end();) {
    if (now - w->second.seen <= timeout) {
      ++w;
      continue;
    }
    spdlog::warn("worker {} is gone (silent for {:.1f} s); re-sending its {} request(s)", w->first,
                 options_.worker_timeout_s, w->second.holding.size());
    ++stats_.lost_workers;
    for (const Key& key : w->second.holding) {
      const auto f = flights_.find(key);
      if (f == flights_.end()) continue;
      auto& as = f->second.assignments;
      as.erase(std::remove_if(as.begin(), as.end(), [&](const Assignment& a) { return a.worker == w->first; }),
               as.end());
      if (as.empty()) {
        ++stats_.resent;
        requeue(key, f->second, true);
      }
    }
    w = workers_.erase(w);
  }
}

void WorkerPool::resend_overdue(Clock::time_point now) {
  const auto timeout =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.request_timeout_s));
  for (auto& [key, f] : flights_) {
    if (f.queued || f.assignments.empty()) continue;
    if (now - f.assignments.back().sent <= timeout) continue;
    spdlog::warn("{} evaluation {} unanswered by {} for {:.0f} s: re-sending", key.first, key.second,
                 f.assignments.back().worker, options_.request_timeout_s);
    ++stats_.resent;
    requeue(key, f, true);
  }
}

void WorkerPool::assign(Clock::time_point now, std::vector<msg::EvaluationRequest>& out) {
  for (auto k = pending_.begin(); k != pending_.end();) {
    Flight& f = flights_.at(*k);
    const std::string& backend = study_backend_.at(k->first);
    Worker* best = nullptr;
    bool best_fresh = false;
    int best_free = 0;
    for (auto& [name, w] : workers_) {
      if (!usable(w, backend)) continue;
      const bool fresh = std::none_of(f.assignments.begin(), f.assignments.end(),
                                      [&](const Assignment& a) { return a.worker == name; });
      const int free = std::min<int>(options_.capacity, static_cast<int>(w.status.capacity())) -
                       static_cast<int>(w.holding.size());
      if (best == nullptr || (fresh && !best_fresh) || (fresh == best_fresh && free > best_free)) {
        best = &w;
        best_fresh = fresh;
        best_free = free;
      }
    }
    if (best == nullptr) {
      ++k;
      continue;
    }
    msg::EvaluationRequest req;
    req.worker(best->status.worker().to_string());
    req.campaign(options_.session);
    req.study(k->first);
    req.evaluation(k->second);
    req.attempt(f.next_attempt);
    req.x(f.x);
    out.push_back(std::move(req));
    f.assignments.push_back({best->status.worker().to_string(), f.next_attempt, now});
    ++f.next_attempt;
    best->holding.insert(*k);
    f.queued = false;
    k = pending_.erase(k);
  }
}

void WorkerPool::run() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    std::vector<std::function<void()>> calls;
    while (!results_.empty()) {
      handle_result(results_.front(), calls);
      results_.pop_front();
    }
    const auto now = Clock::now();
    expire_workers(now);
    resend_overdue(now);
    std::vector<msg::EvaluationRequest> requests;
    assign(now, requests);
    if (!calls.empty() || !requests.empty()) {
      // Outside the lock: a worker in this process may answer from inside write() (intraprocess delivery).
      lock.unlock();
      for (const auto& r : requests) {
        if (!request_writer_->write(r)) {
          spdlog::error("cannot publish a request to worker {} (it is re-sent after the request timeout)",
                        r.worker().to_string());
        }
      }
      for (auto& call : calls) call();
      lock.lock();
      continue;
    }
    wake_.wait_for(lock, 50ms);
  }
}

}  // namespace pma::optimizer
