#include "runtime/orchestrator.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace pma::runtime {
namespace {

/// "30", "0.5", "66.25": seconds rounded to the millisecond, as the shortest decimal that reads back the same.
std::string seconds_text(Orchestrator::Duration d) {
  const double ms = std::round(std::chrono::duration<double, std::milli>(d).count());
  char text[32];
  const auto [end, error] = std::to_chars(text, text + sizeof text, ms / 1000.0);
  return error == std::errc{} ? std::string(text, end) : std::string("?");
}

/// "the plant", "the plant and the monitor", "the plant, the controller and the monitor".
std::string roles_text(const std::vector<std::string>& roles) {
  std::string text;
  for (std::size_t i = 0; i < roles.size(); ++i) {
    if (i > 0) text += i + 1 == roles.size() ? " and " : ", ";
    text += "the " + roles[i];
  }
  return text;
}

}  // namespace

Orchestrator::Orchestrator(Options options, Hooks hooks, Waiter& waiter)
    : options_(std::move(options)), hooks_(std::move(hooks)), waiter_(waiter) {
  if (!hooks_.start_participants || !hooks_.publish_start || !hooks_.publish_stop) {
    throw std::invalid_argument(
        "Orchestrator: expected the three hooks start_participants, publish_start and "
        "publish_stop");
  }
}

Orchestrator::Result Orchestrator::run(const Run& run) {
  Result result;
  if (!bring_up(result)) return result;
  if (hooks_.vet_start) {
    if (std::string refusal = hooks_.vet_start(run.id); !refusal.empty()) {
      result.outcome = Outcome::start_refused;
      result.reason = std::move(refusal);
      return result;
    }
  }
  {
    std::lock_guard lock(mutex_);
    for (const std::string& role : run.await_done) {
      if (participant_of_locked(role) == nullptr) {
        throw std::invalid_argument("run " + run.id + ": expected `done` from the " + role +
                                    ", which is not one of the participants started");
      }
    }
    // A service may have reported done for a run of this id before: only a report after START counts.
    for (auto& [id, h] : health_) {
      if (h.run_id == run.id && h.state != ParticipantState::running) h.run_id.clear();
    }
    // Before START: the summary of a short run may arrive before publish_start returns.
    current_run_ = run.id;
    summary_.reset();
  }
  result.started = true;
  stop_sent_ = false;
  try {
    await_run(run, result);
    if (result.outcome != Outcome::completed) {
      if (hooks_.on_failure) hooks_.on_failure(result);
      // A lost participant aborts the run (the plant ends at once, its record says so); a signal interrupts it.
      send_stop(run.id, result.outcome == Outcome::interrupted ? RunStatus::interrupted
                        : result.outcome == Outcome::exited    ? RunStatus::aborted
                                                               : RunStatus::stopped);
      if (result.outcome != Outcome::start_refused) wind_down(run, result);
    }
  } catch (...) {
    if (!stop_sent_) hooks_.publish_stop(run.id, RunStatus::stopped);
    std::lock_guard lock(mutex_);
    current_run_.clear();
    throw;
  }
  if (!stop_sent_) send_stop(run.id, RunStatus::stopped);
  std::lock_guard lock(mutex_);
  current_run_.clear();
  result.summary = std::move(summary_);
  summary_.reset();
  return result;
}

void Orchestrator::send_stop(const std::string& run_id, RunStatus status) {
  stop_sent_ = true;
  hooks_.publish_stop(run_id, status);
}

bool Orchestrator::bring_up(Result& result) {
  {
    std::lock_guard lock(mutex_);
    if (up_ && exits_.empty()) return true;
    participants_.clear();
    exits_.clear();
    health_.clear();
    starting_ = true;
  }
  up_ = false;
  std::vector<Participant> started;
  try {
    started = hooks_.start_participants();
  } catch (...) {
    std::lock_guard lock(mutex_);
    starting_ = false;
    throw;
  }
  {
    std::lock_guard lock(mutex_);
    participants_ = std::move(started);
    starting_ = false;
    std::erase_if(health_, [this](const auto& entry) {
      return !is_participant_locked(entry.second.pid, entry.first.rfind("pid:", 0) == 0 ? "" : entry.first);
    });
  }
  const Wait ready = wait(waiter_.now() + options_.ready_timeout,
                          [this] { return not_ready_locked().empty() && summary_writer_matched_; });
  if (ready == Wait::done) {
    up_ = true;
    return true;
  }
  if (ready != Wait::timed_out) {
    fail_by(ready, result);
    return false;
  }
  std::lock_guard lock(mutex_);
  const std::vector<std::string> missing = not_ready_locked();
  result.outcome = Outcome::not_ready;
  if (!missing.empty()) {
    result.participant = missing.front();
    result.pid = pid_of_locked(result.participant);
    result.reason = roles_text(missing) + " did not report ready within " + seconds_text(options_.ready_timeout) + " s";
  } else {
    result.participant = options_.summary_writer;
    result.pid = pid_of_locked(result.participant);
    result.reason = "the " + options_.summary_writer + "'s summary writer was not matched within " +
                    seconds_text(options_.ready_timeout) + " s";
  }
  return false;
}

void Orchestrator::fail_by(Wait why, Result& result) {
  if (why == Wait::exited) {
    std::lock_guard lock(mutex_);
    const Exit& first = exits_.front();
    result.outcome = Outcome::exited;
    result.participant = first.role;
    result.pid = first.pid;
    result.reason = "the " + first.role + " (pid " + std::to_string(first.pid) + ") " + first.how;
  } else if (why == Wait::interrupted) {
    result.outcome = Outcome::interrupted;
    result.reason = "interrupted";
  }
}

void Orchestrator::await_run(const Run& run, Result& result) {
  if (!hooks_.publish_start(run.id)) {
    result.outcome = Outcome::start_refused;
    result.reason = "cannot publish START";
    return;
  }
  const Wait summary = wait(waiter_.now() + run.summary_timeout, [this] { return summary_.has_value(); });
  if (summary == Wait::timed_out) {
    std::lock_guard lock(mutex_);
    result.outcome = Outcome::no_summary;
    result.participant = options_.summary_writer;
    result.pid = pid_of_locked(result.participant);
    result.reason = "no summary within " + seconds_text(run.summary_timeout) + " s";
    return;
  }
  if (summary != Wait::done) return fail_by(summary, result);
  for (const std::string& role : run.await_done) {
    const Wait done = wait(waiter_.now() + options_.done_timeout, [&] { return done_locked(role, run.id); });
    if (done == Wait::timed_out) {
      std::lock_guard lock(mutex_);
      result.outcome = Outcome::not_done;
      result.participant = role;
      result.pid = pid_of_locked(role);
      result.reason = "the " + role + " did not report done within " + seconds_text(options_.done_timeout) + " s";
      return;
    }
    if (done != Wait::done) return fail_by(done, result);
  }
}

void Orchestrator::wind_down(const Run& run, Result& result) {
  Clock::time_point deadline = waiter_.now() + options_.wind_down;
  if (result.outcome == Outcome::interrupted) {
    std::lock_guard lock(mutex_);
    if (interrupt_deadline_) deadline = *interrupt_deadline_;
  }
  // The monitor reports done for a run whose summary it has, and for a run whose plant it saw go (it records it
  // aborted at the plant's last state once the plant's liveliness lapsed): with neither, nothing is to wait for.
  const Wait summary = wait(
      deadline, [this] { return summary_.has_value(); }, Phase::wind_down, options_.summary_writer);
  if (summary != Wait::done && summary != Wait::exited) return;
  for (const std::string& role : run.await_done) {
    wait(
        deadline, [&] { return done_locked(role, run.id); }, Phase::wind_down, role);
  }
}

Orchestrator::Wait Orchestrator::wait(Clock::time_point deadline, const std::function<bool()>& pred, Phase phase,
                                      const std::string& role) {
  for (;;) {
    const Clock::time_point now = waiter_.now();
    Clock::time_point until = deadline;
    {
      std::lock_guard lock(mutex_);
      if (pred()) return Wait::done;
      if (phase == Phase::run ? !exits_.empty() : exited_locked(role)) return Wait::exited;
      if (interrupted_) {
        if (!interrupt_deadline_) interrupt_deadline_ = now + options_.interrupt_grace;
        if (phase == Phase::run && (options_.stop_on_interrupt || now >= *interrupt_deadline_)) {
          return Wait::interrupted;
        }
        until = std::min(until, *interrupt_deadline_);
      }
    }
    if (now >= until) return Wait::timed_out;
    waiter_.wait_until(until);
  }
}

std::vector<std::string> Orchestrator::not_ready_locked() const {
  std::vector<std::string> roles;
  for (const Participant& p : participants_) {
    const Health* h = health_of_locked(p);
    bool ready = h != nullptr && h->state == ParticipantState::ready;
    if (h != nullptr && !p.participant.empty()) {
      ready = h->state == ParticipantState::ready || h->state == ParticipantState::done ||
              h->state == ParticipantState::failed || h->state == ParticipantState::degraded;
    }
    if (!ready) roles.push_back(p.role);
  }
  return roles;
}

const Orchestrator::Health* Orchestrator::health_of_locked(const Participant& p) const {
  if (!p.participant.empty()) {
    const auto it = health_.find(p.participant);
    return it == health_.end() ? nullptr : &it->second;
  }
  const Health* latest = nullptr;
  for (const auto& [id, h] : health_) {
    if (h.pid == p.pid && (latest == nullptr || h.sequence > latest->sequence)) latest = &h;
  }
  return latest;
}

const Orchestrator::Participant* Orchestrator::participant_of_locked(const std::string& role) const {
  for (const Participant& p : participants_) {
    if (p.role == role) return &p;
  }
  return nullptr;
}

std::int64_t Orchestrator::pid_of_locked(const std::string& role) const {
  const Participant* p = participant_of_locked(role);
  return p == nullptr ? 0 : p->pid;
}

bool Orchestrator::is_participant_locked(std::int64_t pid, const std::string& participant) const {
  return std::any_of(participants_.begin(), participants_.end(), [&](const Participant& p) {
    return p.participant.empty() ? p.pid == pid : p.participant == participant;
  });
}

bool Orchestrator::exited_locked(const std::string& role) const {
  return std::any_of(exits_.begin(), exits_.end(), [&](const Exit& e) { return e.role == role; });
}

bool Orchestrator::done_locked(const std::string& role, const std::string& run_id) const {
  const Participant* p = participant_of_locked(role);
  const Health* h = p == nullptr ? nullptr : health_of_locked(*p);
  return h != nullptr && h->state == ParticipantState::done && h->run_id == run_id;
}

void Orchestrator::on_health(std::int64_t pid, ParticipantState state, const std::string& run_id,
                             const std::string& participant) {
  std::lock_guard lock(mutex_);
  // Only the participants of the runs are tracked; while they are being started their PIDs are not known yet.
  if (!starting_ && !is_participant_locked(pid, participant)) return;
  Health& h = health_[participant.empty() ? "pid:" + std::to_string(pid) : participant];
  h.pid = pid;
  h.state = state;
  h.run_id = run_id;
  h.sequence = ++health_sequence_;
}

void Orchestrator::on_summary_writer_matched(bool matched) {
  std::lock_guard lock(mutex_);
  summary_writer_matched_ = matched;
}

void Orchestrator::on_summary(Summary summary) {
  std::lock_guard lock(mutex_);
  if (current_run_.empty() || summary.run_id != current_run_ || summary_) return;
  summary_ = std::move(summary);
}

void Orchestrator::on_participant_exited(const std::string& role, std::int64_t pid, const std::string& how) {
  std::lock_guard lock(mutex_);
  const std::int64_t started = pid_of_locked(role);
  if (started == 0 || (pid != 0 && pid != started)) return;
  if (exited_locked(role)) return;
  exits_.push_back(Exit{role, started, how.empty() ? "exited" : how});
}

void Orchestrator::on_interrupted() {
  std::lock_guard lock(mutex_);
  interrupted_ = true;
}

}  // namespace pma::runtime
