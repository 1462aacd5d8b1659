#include "runtime/run_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "runtime/sample_check.hpp"

namespace pma {
namespace {

std::string check_step(std::int64_t k, std::int64_t steps) {
  if (k < 0) return "step " + std::to_string(k) + " is negative";
  if (k > steps) return "step " + std::to_string(k) + " is past the run's last step " + std::to_string(steps);
  return {};
}

/// The setup, checked before any member is built from it.
const RunRecorderSetup& validated(const RunRecorderSetup& s, const RunRecorderEvents& events) {
  if (s.dim < 1) throw std::invalid_argument("run recorder: the dimension must be >= 1");
  if (!(std::isfinite(s.h) && s.h > 0.0)) throw std::invalid_argument("run recorder: h must be finite and > 0");
  if (s.steps < 0) throw std::invalid_argument("run recorder: the number of steps N must be >= 0");
  if (static_cast<std::size_t>(s.target.size()) != s.dim || !s.target.allFinite()) {
    throw std::invalid_argument("run recorder: the target must have " + std::to_string(s.dim) +
                                " finite entries, got " + std::to_string(s.target.size()));
  }
  if (s.reference.size() != 0 && (static_cast<std::size_t>(s.reference.rows()) != s.dim ||
                                  s.reference.cols() != s.steps + 1 || !s.reference.allFinite())) {
    throw std::invalid_argument("run recorder: the reference must be a finite " + std::to_string(s.dim) + " x " +
                                std::to_string(s.steps + 1) + " matrix, got " + std::to_string(s.reference.rows()) +
                                " x " + std::to_string(s.reference.cols()));
  }
  if (s.summary_grace < RunRecorder::Clock::duration::zero()) {
    throw std::invalid_argument("run recorder: the summary grace must be >= 0");
  }
  if (!events.on_row || !events.on_closed) {
    throw std::invalid_argument("run recorder: on_row and on_closed must be set");
  }
  return s;
}

}  // namespace

const char* to_string(SampleKind kind) { return kind == SampleKind::state ? "state" : "reference"; }

const char* to_string(RunEnd end) {
  switch (end) {
    case RunEnd::complete: return "complete";
    case RunEnd::grace_expired: return "grace expired";
    case RunEnd::closed_early: return "closed early";
    case RunEnd::plant_lost: return "plant lost";
  }
  return "?";
}

RunRecorder::RunRecorder(RunRecorderSetup setup, RunRecorderEvents events, std::function<Clock::time_point()> clock)
    : dim_(validated(setup, events).dim),
      h_(setup.h),
      steps_(setup.steps),
      setup_reference_(std::move(setup.reference)),
      grace_(setup.summary_grace),
      events_(std::move(events)),
      clock_(std::move(clock)),
      metrics_(setup.h, std::move(setup.target)),
      zeros_(dim_, 0.0) {
  if (!clock_) throw std::invalid_argument("run recorder: the clock must be set");
}

void RunRecorder::reject(SampleKind kind, std::int64_t k, std::string reason) {
  ++rejected_;
  if (events_.on_rejected) events_.on_rejected(RejectedSample{kind, k, std::move(reason)});
}

SampleOutcome RunRecorder::add_state(ObservedState state) {
  const std::int64_t k = state.k;
  if (closed_) return SampleOutcome::ignored;
  if ((k >= 0 && k < next_row_) || states_.count(k) != 0) return SampleOutcome::duplicate;
  std::string bad = check_step(k, steps_);
  if (bad.empty()) bad = check_sample(state.xi, dim_, "state xi");
  if (bad.empty() && k > 0) bad = check_sample(state.u, dim_, "u_applied");
  if (bad.empty() && k > 0) bad = check_sample(state.d, dim_, "d_applied");
  if (!bad.empty()) {
    reject(SampleKind::state, k, std::move(bad));
    return SampleOutcome::rejected;
  }
  states_.emplace(k, StateValues{std::move(state.xi), std::move(state.u), std::move(state.d)});
  advance();
  return SampleOutcome::accepted;
}

SampleOutcome RunRecorder::add_reference(ObservedReference reference) {
  const std::int64_t k = reference.k;
  if (closed_ || setup_reference_.size() != 0) return SampleOutcome::ignored;
  if ((k >= 0 && k < next_row_) || references_.count(k) != 0) return SampleOutcome::duplicate;
  std::string bad = check_step(k, steps_);
  if (bad.empty()) bad = check_sample(reference.xi_ref, dim_, "reference");
  if (!bad.empty()) {
    reject(SampleKind::reference, k, std::move(bad));
    return SampleOutcome::rejected;
  }
  references_.emplace(k, std::move(reference.xi_ref));
  advance();
  return SampleOutcome::accepted;
}

void RunRecorder::add_summary(std::int64_t reported_steps) {
  if (closed_ || reported_steps_) return;
  reported_steps_ = reported_steps;
  summary_arrival_ = clock_();
  advance();
}

void RunRecorder::check_grace() {
  if (closed_ || !reported_steps_ || clock_() - summary_arrival_ < grace_) return;
  finish(RunEnd::grace_expired);
}

void RunRecorder::close_now() {
  if (!closed_) finish(RunEnd::closed_early);
}

void RunRecorder::close_plant_lost() {
  if (!closed_ && !reported_steps_) finish(RunEnd::plant_lost);
}

std::optional<std::span<const double>> RunRecorder::reference_at(std::int64_t k) const {
  if (setup_reference_.size() != 0) {
    if (k < 0 || k > steps_) return std::nullopt;
    return std::span<const double>(setup_reference_.col(k).data(), dim_);
  }
  const auto it = references_.find(k);
  if (it == references_.end()) return std::nullopt;
  return std::span<const double>(it->second);
}

std::int64_t RunRecorder::last_step() const {
  return reported_steps_ ? std::clamp<std::int64_t>(*reported_steps_, 0, steps_) : steps_;
}

void RunRecorder::emit(std::int64_t k, std::span<const double> xi, std::span<const double> reference,
                       std::span<const double> u, std::span<const double> d) {
  events_.on_row(RecordedRow{k, static_cast<double>(k) * h_, xi, reference, u, d});
  metrics_.add(k, xi, reference);
  ++rows_;
  last_row_ = k;
}

void RunRecorder::advance() {
  // Row N has no successor state: it is the last row, emitted only once the summary says the run is over.
  while (next_row_ < steps_) {
    const std::int64_t k = next_row_;
    const auto state = states_.find(k);
    const auto next = states_.find(k + 1);
    const auto reference = reference_at(k);
    if (state == states_.end() || next == states_.end() || !reference) break;
    emit(k, state->second.xi, *reference, next->second.u, next->second.d);
    ++next_row_;
    states_.erase(state);
    references_.erase(k);
  }
  if (!reported_steps_) return;
  const std::int64_t last = last_step();
  if (next_row_ == last && states_.count(last) != 0 && reference_at(last)) finish(RunEnd::complete);
}

void RunRecorder::finish(RunEnd end) {
  RunClosed result;
  result.end = end;
  result.reported_steps = reported_steps_;
  // A lost plant's run ends where its latest state left it; a run closed early (no summary) at N, as far as known.
  if (end == RunEnd::plant_lost) {
    result.last_step = states_.empty() ? std::max<std::int64_t>(next_row_ - 1, 0) : states_.rbegin()->first;
  } else {
    result.last_step = last_step();
  }
  for (std::int64_t k = next_row_; k <= result.last_step; ++k) {
    if (states_.count(k) == 0) result.missing_states.push_back(k);
    if (!reference_at(k)) result.missing_references.push_back(k);
  }
  // The rows after the first gap that are still whole, in step order; the last row of a run whose end is known
  // (its summary, or its plant gone) with u = d = 0, as u_N is never applied.
  const bool end_known = reported_steps_ || end == RunEnd::plant_lost;
  for (std::int64_t k = next_row_; k <= result.last_step; ++k) {
    const auto state = states_.find(k);
    const auto reference = reference_at(k);
    if (state == states_.end() || !reference) {
      result.missing_rows.push_back(k);
      continue;
    }
    if (k == result.last_step && end_known) {
      emit(k, state->second.xi, *reference, zeros_, zeros_);
      continue;
    }
    const auto next = states_.find(k + 1);
    if (next == states_.end()) {
      result.missing_rows.push_back(k);
      continue;
    }
    emit(k, state->second.xi, *reference, next->second.u, next->second.d);
  }
  result.rows = rows_;
  result.last_row = last_row_;
  result.metrics = metrics_.result();
  result.rejected_samples = rejected_;
  closed_ = true;
  // A closed record keeps only its counters.
  states_.clear();
  references_.clear();
  setup_reference_.resize(0, 0);
  events_.on_closed(result);
}

bool EarlySamples::add_state(ObservedState state) {
  if (states_.size() >= kMaxPerTopic) return false;
  const std::int64_t k = state.k;
  states_.emplace(k, std::move(state));
  return true;
}

bool EarlySamples::add_reference(ObservedReference reference) {
  if (references_.size() >= kMaxPerTopic) return false;
  const std::int64_t k = reference.k;
  references_.emplace(k, std::move(reference));
  return true;
}

void EarlySamples::replay_into(RunRecorder& recorder) {
  auto states = std::move(states_);
  auto references = std::move(references_);
  states_.clear();
  references_.clear();
  for (auto& [k, state] : states) recorder.add_state(std::move(state));
  for (auto& [k, reference] : references) recorder.add_reference(std::move(reference));
}

}  // namespace pma
