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
  {
    std::lock_guard lock(mutex_);
    for (const std::string& role : run.await_done) {
      if (pid_of_locked(role) == 0) {
        throw std::invalid_argument("run " + run.id + ": expected `done` from the " + role +
                                    ", which is not one of the participants started");
      }
    }
    // Before START: the summary of a short run may arrive before publish_start returns.
    current_run_ = run.id;
    summary_.reset();
  }
  result.started = true;
  try {
    await_run(run, result);
  } catch (...) {
    hooks_.publish_stop(run.id);
    std::lock_guard lock(mutex_);
    current_run_.clear();
    throw;
  }
  hooks_.publish_stop(run.id);
  std::lock_guard lock(mutex_);
  current_run_.clear();
  result.summary = std::move(summary_);
  summary_.reset();
  return result;
}

bool Orchestrator::bring_up(Result& result) {
  {
    std::lock_guard lock(mutex_);
    if (up_ && exited_.empty()) return true;
    participants_.clear();
    exited_.clear();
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
    std::erase_if(health_, [this](const auto& entry) { return !is_participant_locked(entry.first); });
  }
  switch (wait(waiter_.now() + options_.ready_timeout,
               [this] { return all_in_state_locked(ParticipantState::ready) && summary_writer_matched_; })) {
    case Wait::done: up_ = true; return true;
    case Wait::exited: {
      std::lock_guard lock(mutex_);
      result.outcome = Outcome::exited;
      result.participant = exited_.front();
      result.reason = "the " + result.participant + " exited";
      return false;
    }
    case Wait::interrupted:
      result.outcome = Outcome::interrupted;
      result.reason = "interrupted";
      return false;
    case Wait::timed_out: {
      std::lock_guard lock(mutex_);
      const std::vector<std::string> missing = not_in_state_locked(ParticipantState::ready);
      result.outcome = Outcome::not_ready;
      if (!missing.empty()) {
        result.participant = missing.front();
        result.reason =
            roles_text(missing) + " did not report ready within " + seconds_text(options_.ready_timeout) + " s";
      } else {
        result.participant = options_.summary_writer;
        result.reason = "the " + options_.summary_writer + "'s summary writer was not matched within " +
                        seconds_text(options_.ready_timeout) + " s";
      }
      return false;
    }
  }
  return false;
}

void Orchestrator::await_run(const Run& run, Result& result) {
  auto ended = [&](Wait why) {
    if (why == Wait::exited) {
      std::lock_guard lock(mutex_);
      result.outcome = Outcome::exited;
      result.participant = exited_.front();
      result.reason = "the " + result.participant + " exited";
    } else if (why == Wait::interrupted) {
      result.outcome = Outcome::interrupted;
      result.reason = "interrupted";
    }
  };
  if (!hooks_.publish_start(run.id)) {
    result.outcome = Outcome::start_refused;
    result.reason = "cannot publish START";
    return;
  }
  const Wait summary = wait(waiter_.now() + run.summary_timeout, [this] { return summary_.has_value(); });
  if (summary == Wait::timed_out) {
    result.outcome = Outcome::no_summary;
    result.participant = options_.summary_writer;
    result.reason = "no summary within " + seconds_text(run.summary_timeout) + " s";
    return;
  }
  if (summary != Wait::done) return ended(summary);
  for (const std::string& role : run.await_done) {
    std::int64_t pid = 0;
    {
      std::lock_guard lock(mutex_);
      pid = pid_of_locked(role);
    }
    const Wait done = wait(waiter_.now() + options_.done_timeout, [&] {
      const auto it = health_.find(pid);
      return it != health_.end() && it->second.state == ParticipantState::done && it->second.run_id == run.id;
    });
    if (done == Wait::timed_out) {
      result.outcome = Outcome::not_done;
      result.participant = role;
      result.reason = "the " + role + " did not report done within " + seconds_text(options_.done_timeout) + " s";
      return;
    }
    if (done != Wait::done) return ended(done);
  }
}

Orchestrator::Wait Orchestrator::wait(Clock::time_point deadline, const std::function<bool()>& pred) {
  for (;;) {
    const Clock::time_point now = waiter_.now();
    Clock::time_point until = deadline;
    {
      std::lock_guard lock(mutex_);
      if (pred()) return Wait::done;
      if (!exited_.empty()) return Wait::exited;
      if (interrupted_) {
        if (!interrupt_deadline_) interrupt_deadline_ = now + options_.interrupt_grace;
        if (now >= *interrupt_deadline_) return Wait::interrupted;
        until = std::min(until, *interrupt_deadline_);
      }
    }
    if (now >= deadline) return Wait::timed_out;
    waiter_.wait_until(until);
  }
}

bool Orchestrator::all_in_state_locked(ParticipantState state) const { return not_in_state_locked(state).empty(); }

std::vector<std::string> Orchestrator::not_in_state_locked(ParticipantState state) const {
  std::vector<std::string> roles;
  for (const Participant& p : participants_) {
    const auto it = health_.find(p.pid);
    if (it == health_.end() || it->second.state != state) roles.push_back(p.role);
  }
  return roles;
}

std::int64_t Orchestrator::pid_of_locked(const std::string& role) const {
  for (const Participant& p : participants_) {
    if (p.role == role) return p.pid;
  }
  return 0;
}

bool Orchestrator::is_participant_locked(std::int64_t pid) const {
  return std::any_of(participants_.begin(), participants_.end(), [&](const Participant& p) { return p.pid == pid; });
}

void Orchestrator::on_health(std::int64_t pid, ParticipantState state, const std::string& run_id) {
  std::lock_guard lock(mutex_);
  // Only the participants started are tracked; while they are being started their PIDs are not known yet.
  if (!starting_ && !is_participant_locked(pid)) return;
  Health& h = health_[pid];
  h.state = state;
  h.run_id = run_id;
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

void Orchestrator::on_exited(const std::string& role) {
  std::lock_guard lock(mutex_);
  if (pid_of_locked(role) == 0) return;
  if (std::find(exited_.begin(), exited_.end(), role) == exited_.end()) exited_.push_back(role);
}

void Orchestrator::on_interrupted() {
  std::lock_guard lock(mutex_);
  interrupted_ = true;
}

}  // namespace pma::runtime
