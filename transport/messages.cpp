#include "transport/messages.hpp"

#include <algorithm>
#include <stdexcept>

namespace pma::net {
namespace {

/// The value of `values` that `name` spells; throws std::invalid_argument listing them all.
template <class Enum, std::size_t N>
Enum parse(std::string_view name, const Enum (&values)[N], std::string_view what) {
  std::string expected;
  for (const Enum v : values) {
    if (name == to_string(v)) return v;
    expected += (expected.empty() ? "" : " | ") + std::string(to_string(v));
  }
  throw std::invalid_argument(std::string(what) + ": expected " + expected + ", got '" + std::string(name) + "'");
}

}  // namespace

void validate_run_id(std::string_view run_id) {
  if (run_id.empty() || run_id.size() > kMaxRunId ||
      run_id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") !=
          std::string_view::npos) {
    throw std::invalid_argument("run id: expected 1 to 64 characters of letters, digits, '_', '.' and '-', got '" +
                                std::string(run_id) + "'");
  }
}

msg::EpisodeControl episode_start(const std::string& run_id, const std::string& scenario_json, bool lockstep,
                                  double time_scale, double deadline_fraction, double pace, bool require_monitor) {
  msg::EpisodeControl start;
  start.run_id(run_id);
  start.command(msg::EPISODE_START);
  start.mode(lockstep ? msg::LOOP_LOCKSTEP : msg::LOOP_REALTIME);
  start.time_scale(time_scale);
  start.deadline_fraction(deadline_fraction);
  start.pace_steps_per_s(pace);
  start.scenario_json(scenario_json);
  start.stop_status(msg::RUN_STOPPED);
  start.require_monitor(require_monitor);
  return start;
}

msg::RunClaim run_claim(const std::string& run_id, msg::ParticipantRole role, const std::string& participant, long pid,
                        std::uint64_t token, bool take_over, std::string_view scheduling) {
  msg::RunClaim claim;
  claim.run_id(run_id);
  claim.participant(bounded(participant, 32));
  claim.role(role);
  claim.pid(static_cast<int32_t>(pid));
  claim.token(token);
  claim.take_over(take_over);
  claim.scheduling(bounded(scheduling, 128));
  return claim;
}

msg::EpisodeSummary to_msg(const runtime::RunSummary& s) {
  msg::EpisodeSummary m;
  m.run_id(bounded(s.run_id, kMaxRunId));
  m.status(to_msg(s.status));
  m.message(bounded(s.message, 256));
  m.steps(static_cast<std::uint64_t>(std::max<std::int64_t>(s.steps, 0)));
  m.ise(s.metrics.ise);
  to_sequence(s.metrics.ise_axis, m.ise_axis());
  m.iae(s.metrics.iae);
  m.itae(s.metrics.itae);
  m.final_error(s.metrics.final_error);
  m.max_error(s.metrics.max_error);
  msg::LoopStatistics& loop = m.loop();
  loop.period_mean_us(s.period.mean);
  loop.period_p50_us(s.period.p50);
  loop.period_p99_us(s.period.p99);
  loop.period_max_us(s.period.max);
  loop.jitter_mean_us(s.jitter.mean);
  loop.jitter_p99_us(s.jitter.p99);
  loop.jitter_max_us(s.jitter.max);
  loop.exec_mean_us(s.exec.mean);
  loop.exec_p99_us(s.exec.p99);
  loop.exec_max_us(s.exec.max);
  loop.late_commands(s.late_commands);
  loop.missing_commands(s.missing_commands);
  m.rejected_samples(s.rejected_samples);
  m.rejected_injections(s.rejected_injections);
  m.controller_faults(s.controller_faults);
  m.wall_time_s(s.wall_time_s);
  m.abort_step(s.abort_step);
  m.abort_time_s(s.abort_time_s);
  m.degraded_steps(s.degraded_steps);
  m.clipped_commands(s.clipped_commands);
  m.handovers(s.handovers);
  m.commanded_steps(s.commanded_steps);
  m.held_steps(s.held_steps);
  m.safe_steps(s.safe_steps);
  m.plant_scheduling(bounded(s.plant_scheduling, 128));
  m.controller_scheduling(bounded(s.controller_scheduling, 128));
  msg::RejectedCommands& r = m.rejected();
  r.unauthorised(s.rejected.unauthorised);
  r.not_finite(s.rejected.not_finite);
  r.wrong_dimension(s.rejected.wrong_dimension);
  r.beyond_u_max(s.rejected.beyond_u_max);
  r.duplicate(s.rejected.duplicate);
  r.old_step(s.rejected.old_step);
  r.future_step(s.rejected.future_step);
  r.unknown_run(s.rejected.unknown_run);
  return m;
}

runtime::RunSummary from_msg(const msg::EpisodeSummary& m) {
  runtime::RunSummary s;
  s.run_id = m.run_id().to_string();
  s.status = from_msg(m.status());
  s.message = m.message().to_string();
  s.steps = static_cast<std::int64_t>(m.steps());
  s.metrics.ise = m.ise();
  s.metrics.ise_axis = m.ise_axis();
  s.metrics.iae = m.iae();
  s.metrics.itae = m.itae();
  s.metrics.final_error = m.final_error();
  s.metrics.max_error = m.max_error();
  const msg::LoopStatistics& l = m.loop();
  s.period = {l.period_mean_us(), l.period_p50_us(), l.period_p99_us(), l.period_max_us(), 0};
  s.jitter = {l.jitter_mean_us(), 0.0, l.jitter_p99_us(), l.jitter_max_us(), 0};
  s.exec = {l.exec_mean_us(), 0.0, l.exec_p99_us(), l.exec_max_us(), 0};
  s.late_commands = l.late_commands();
  s.missing_commands = l.missing_commands();
  s.rejected_samples = m.rejected_samples();
  s.rejected_injections = m.rejected_injections();
  s.controller_faults = m.controller_faults();
  s.wall_time_s = m.wall_time_s();
  s.abort_step = m.abort_step();
  s.abort_time_s = m.abort_time_s();
  s.degraded_steps = m.degraded_steps();
  s.clipped_commands = m.clipped_commands();
  s.handovers = m.handovers();
  s.commanded_steps = m.commanded_steps();
  s.held_steps = m.held_steps();
  s.safe_steps = m.safe_steps();
  s.plant_scheduling = m.plant_scheduling().to_string();
  s.controller_scheduling = m.controller_scheduling().to_string();
  const msg::RejectedCommands& r = m.rejected();
  s.rejected = {r.unauthorised(), r.not_finite(), r.wrong_dimension(), r.beyond_u_max(),
                r.duplicate(),    r.old_step(),   r.future_step(),     r.unknown_run()};
  return s;
}

void to_sequence(std::span<const double> values, std::vector<double>& out, std::size_t bound) {
  if (values.size() > bound) {
    throw std::invalid_argument("sample: " + std::to_string(values.size()) + " values exceed the bound of " +
                                std::to_string(bound));
  }
  out.assign(values.begin(), values.end());
}

std::string bounded(std::string_view text, std::size_t bound) { return std::string(text.substr(0, bound)); }

msg::RunStatus to_msg(runtime::RunStatus status) {
  switch (status) {
    case runtime::RunStatus::ok: return msg::RUN_OK;
    case runtime::RunStatus::diverged: return msg::RUN_DIVERGED;
    case runtime::RunStatus::failed: return msg::RUN_FAILED;
    case runtime::RunStatus::stopped: return msg::RUN_STOPPED;
    case runtime::RunStatus::aborted: return msg::RUN_ABORTED;
    case runtime::RunStatus::interrupted: return msg::RUN_INTERRUPTED;
  }
  return msg::RUN_FAILED;
}

runtime::RunStatus from_msg(msg::RunStatus status) {
  switch (status) {
    case msg::RUN_OK: return runtime::RunStatus::ok;
    case msg::RUN_DIVERGED: return runtime::RunStatus::diverged;
    case msg::RUN_FAILED: return runtime::RunStatus::failed;
    case msg::RUN_STOPPED: return runtime::RunStatus::stopped;
    case msg::RUN_ABORTED: return runtime::RunStatus::aborted;
    case msg::RUN_INTERRUPTED: return runtime::RunStatus::interrupted;
  }
  return runtime::RunStatus::failed;
}

std::string_view to_string(msg::RunStatus status) { return runtime::to_string(from_msg(status)); }

msg::ParticipantState to_msg(runtime::ParticipantState state) {
  switch (state) {
    case runtime::ParticipantState::ready: return msg::PARTICIPANT_READY;
    case runtime::ParticipantState::running: return msg::PARTICIPANT_RUNNING;
    case runtime::ParticipantState::done: return msg::PARTICIPANT_DONE;
    case runtime::ParticipantState::failed: return msg::PARTICIPANT_FAILED;
    case runtime::ParticipantState::stopping: return msg::PARTICIPANT_STOPPING;
    case runtime::ParticipantState::degraded: return msg::PARTICIPANT_DEGRADED;
  }
  return msg::PARTICIPANT_FAILED;
}

runtime::ParticipantState from_msg(msg::ParticipantState state) {
  switch (state) {
    case msg::PARTICIPANT_READY: return runtime::ParticipantState::ready;
    case msg::PARTICIPANT_RUNNING: return runtime::ParticipantState::running;
    case msg::PARTICIPANT_DONE: return runtime::ParticipantState::done;
    case msg::PARTICIPANT_FAILED: return runtime::ParticipantState::failed;
    case msg::PARTICIPANT_STOPPING: return runtime::ParticipantState::stopping;
    case msg::PARTICIPANT_DEGRADED: return runtime::ParticipantState::degraded;
  }
  return runtime::ParticipantState::failed;
}

std::string_view to_string(msg::ParticipantState state) { return runtime::to_string(from_msg(state)); }

std::string_view to_string(msg::ParticipantRole role) {
  switch (role) {
    case msg::ROLE_PLANT: return "plant";
    case msg::ROLE_CONTROLLER: return "controller";
    case msg::ROLE_MONITOR: return "monitor";
  }
  return "?";
}

msg::ParticipantRole participant_role_from_string(std::string_view name) {
  return parse(name, {msg::ROLE_PLANT, msg::ROLE_CONTROLLER, msg::ROLE_MONITOR}, "participant role");
}

std::string_view to_string(msg::EvaluationStatus status) {
  switch (status) {
    case msg::EVALUATION_OK: return "ok";
    case msg::EVALUATION_DIVERGED: return "diverged";
    case msg::EVALUATION_ERROR: return "error";
  }
  return "?";
}

msg::EvaluationStatus evaluation_status_from_string(std::string_view name) {
  return parse(name, {msg::EVALUATION_OK, msg::EVALUATION_DIVERGED, msg::EVALUATION_ERROR}, "evaluation status");
}

std::string_view to_string(msg::WorkerState state) {
  switch (state) {
    case msg::WORKER_READY: return "ready";
    case msg::WORKER_LEAVING: return "leaving";
  }
  return "?";
}

msg::WorkerState worker_state_from_string(std::string_view name) {
  return parse(name, {msg::WORKER_READY, msg::WORKER_LEAVING}, "worker state");
}

}  // namespace pma::net
