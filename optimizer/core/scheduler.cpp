#include "optimizer/core/scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace pma::optimizer {
namespace {

Scheduler::Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Scheduler::Clock::duration>(std::chrono::duration<double>(s));
}

std::string describe(const RequestId& id) { return id.study + " evaluation " + std::to_string(id.evaluation); }

}  // namespace

void validate(const SchedulerOptions& o) {
  if (!(o.request_timeout_s > 0.0) || !std::isfinite(o.request_timeout_s)) {
    throw std::invalid_argument("request_timeout: expected a number of seconds > 0");
  }
  if (!(o.worker_timeout_s > 0.0) || !std::isfinite(o.worker_timeout_s)) {
    throw std::invalid_argument("worker_timeout: expected a number of seconds > 0");
  }
  if (o.capacity < 1) throw std::invalid_argument("capacity: expected an integer >= 1");
  if (o.max_attempts < 1) throw std::invalid_argument("max_attempts: expected an integer >= 1");
}

Scheduler::Scheduler(SchedulerOptions options) : options_(options) {
  validate(options_);
  request_timeout_ = seconds(options_.request_timeout_s);
  worker_timeout_ = seconds(options_.worker_timeout_s);
}

bool Scheduler::heartbeat(const WorkerHeartbeat& beat, TimePoint now) {
  auto [it, inserted] = workers_.try_emplace(beat.name);
  it->second.beat = beat;
  it->second.seen = now;
  return inserted;
}

void Scheduler::add_study(const std::string& study, const std::string& backend) { study_backend_[study] = backend; }

bool Scheduler::has_study(const std::string& study) const { return study_backend_.count(study) != 0; }

void Scheduler::submit(const RequestId& id, std::vector<double> x) {
  if (!has_study(id.study)) throw std::logic_error("study " + id.study + " was not published");
  auto [it, inserted] = requests_.try_emplace(id);
  if (!inserted) {
    throw std::logic_error("evaluation " + std::to_string(id.evaluation) + " of " + id.study + " submitted twice");
  }
  it->second.x = std::move(x);
  requeue(id, it->second, false);
}

ResultVerdict Scheduler::on_result(const WorkerResult& r) {
  const auto w = workers_.find(r.worker);
  if (w != workers_.end()) w->second.holding.erase(r.request);
  const auto it = requests_.find(r.request);
  if (it == requests_.end()) {
    ++stats_.duplicates;  // answered before (a re-sent copy, or a worker that came back)
    return {};
  }
  Request& q = it->second;
  const auto copy = std::find_if(q.copies.begin(), q.copies.end(),
                                 [&](const Copy& c) { return c.worker == r.worker && c.attempt == r.attempt; });
  if (copy == q.copies.end() || r.x != q.x) {
    ++stats_.duplicates;  // not a copy we sent (an older attempt of a worker that was declared gone, or garbage)
    return {};
  }
  q.copies.erase(copy);
  ResultVerdict verdict;
  if (r.status != ResultStatus::error) {
    verdict.kind = ResultVerdict::Kind::accepted;
    verdict.outcome.failed = r.status != ResultStatus::ok || !std::isfinite(r.ise);
    verdict.outcome.ise = verdict.outcome.failed ? std::numeric_limits<double>::infinity() : r.ise;
    verdict.outcome.worker = r.worker;
    verdict.outcome.attempt = r.attempt;
    verdict.outcome.seconds = r.seconds;
    if (w != workers_.end()) ++w->second.answered;
    ++stats_.accepted;
    unqueue(r.request, q);
    requests_.erase(it);
    return verdict;
  }
  ++q.errors;
  q.last_error = r.worker + ": " + r.message;
  if (q.errors >= options_.max_attempts) {
    verdict.kind = ResultVerdict::Kind::failed;
    verdict.error = describe(r.request) + " failed on " + std::to_string(q.errors) + " attempts; last: " + q.last_error;
    unqueue(r.request, q);
    requests_.erase(it);
    return verdict;
  }
  verdict.kind = ResultVerdict::Kind::retry;
  if (q.copies.empty()) {
    ++stats_.resent;
    requeue(r.request, q, true);
  }
  return verdict;
}

TickActions Scheduler::tick(TimePoint now) {
  TickActions actions;
  expire_workers(now, actions);
  resend_overdue(now, actions);
  assign(now, actions);
  return actions;
}

std::vector<RequestId> Scheduler::cancel_all() {
  std::vector<RequestId> ids;
  ids.reserve(requests_.size());
  for (const auto& [id, q] : requests_) ids.push_back(id);
  requests_.clear();
  pending_.clear();
  for (auto& [name, w] : workers_) w.holding.clear();
  return ids;
}

SchedulerStats Scheduler::stats() const {
  SchedulerStats s = stats_;
  s.workers = static_cast<int>(std::count_if(workers_.begin(), workers_.end(),
                                             [](const auto& w) { return w.second.beat.state == WorkerState::ready; }));
  s.pending = static_cast<std::int64_t>(pending_.size());
  s.in_flight =
      std::count_if(requests_.begin(), requests_.end(), [](const auto& q) { return !q.second.copies.empty(); });
  return s;
}

std::vector<WorkerSummary> Scheduler::workers() const {
  std::vector<WorkerSummary> out;
  out.reserve(workers_.size());
  for (const auto& [name, w] : workers_) {
    out.push_back({name, w.beat.state, w.beat.capacity, static_cast<int>(w.holding.size()), w.answered});
  }
  return out;
}

void Scheduler::expire_workers(TimePoint now, TickActions& actions) {
  for (auto w = workers_.begin(); w != workers_.end();) {
    if (now - w->second.seen <= worker_timeout_) {
      ++w;
      continue;
    }
    actions.lost.push_back({w->first, w->second.holding.size()});
    ++stats_.lost_workers;
    w = drop(w);
  }
}

std::optional<std::size_t> Scheduler::forget(const std::string& worker) {
  const auto w = workers_.find(worker);
  if (w == workers_.end()) return std::nullopt;
  const std::size_t held = w->second.holding.size();
  drop(w);
  return held;
}

std::map<std::string, Scheduler::Worker>::iterator Scheduler::drop(std::map<std::string, Worker>::iterator w) {
  for (const RequestId& id : w->second.holding) {
    const auto q = requests_.find(id);
    if (q == requests_.end()) continue;
    auto& copies = q->second.copies;
    std::erase_if(copies, [&](const Copy& c) { return c.worker == w->first; });
    if (copies.empty()) {
      ++stats_.resent;
      requeue(id, q->second, true);
    }
  }
  return workers_.erase(w);
}

void Scheduler::resend_overdue(TimePoint now, TickActions& actions) {
  for (auto& [id, q] : requests_) {
    if (q.queued || q.copies.empty()) continue;
    if (now - q.copies.back().sent <= request_timeout_) continue;
    actions.overdue.push_back({id, q.copies.back().worker});
    ++stats_.resent;
    requeue(id, q, true);
  }
}

int Scheduler::places(const Worker& w) const { return std::min(options_.capacity, w.beat.capacity); }

bool Scheduler::usable(const Worker& w, const std::string& backend) const {
  if (w.beat.state != WorkerState::ready) return false;
  if (static_cast<int>(w.holding.size()) >= places(w)) return false;
  return std::find(w.beat.backends.begin(), w.beat.backends.end(), backend) != w.beat.backends.end();
}

void Scheduler::assign(TimePoint now, TickActions& actions) {
  for (auto k = pending_.begin(); k != pending_.end();) {
    Request& q = requests_.at(*k);
    const std::string& backend = study_backend_.at(k->study);
    Worker* best = nullptr;
    bool best_fresh = false;
    int best_free = 0;
    for (auto& [name, w] : workers_) {
      if (!usable(w, backend)) continue;
      // An init-capture: clang 14 cannot capture a structured binding (the fuzz build, scripts/fuzz.sh).
      const bool fresh = std::none_of(q.copies.begin(), q.copies.end(),
                                      [&worker = name](const Copy& c) { return c.worker == worker; });
      const int free = places(w) - static_cast<int>(w.holding.size());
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
    actions.sends.push_back({best->beat.name, *k, q.next_attempt, q.x});
    q.copies.push_back({best->beat.name, q.next_attempt, now});
    ++q.next_attempt;
    best->holding.insert(*k);
    q.queued = false;
    k = pending_.erase(k);
  }
}

void Scheduler::requeue(const RequestId& id, Request& q, bool front) {
  if (q.queued) return;
  q.queued = true;
  if (front) {
    pending_.push_front(id);
  } else {
    pending_.push_back(id);
  }
}

void Scheduler::unqueue(const RequestId& id, Request& q) {
  if (!q.queued) return;
  pending_.erase(std::find(pending_.begin(), pending_.end(), id));
  q.queued = false;
}

}  // namespace pma::optimizer
