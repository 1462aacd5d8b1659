// The closed vocabularies of the topics (transport/messages.hpp, runtime/run_status.hpp,
// runtime/participant_state.hpp): every value to its name and back, every IDL enum value to the core's enum and back,
// unknown names refused naming what was expected, and what a value outside an IDL enum becomes. No DDS.
#include "transport/messages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace pma::net {
namespace {

using runtime::ParticipantState;
using runtime::RunStatus;

/// The message of the std::invalid_argument `parse` throws; "accepted" when it throws nothing.
std::string refusal(const std::function<void()>& parse) {
  try {
    parse();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

/// Names that no vocabulary spells, or that belong to another one.
const std::vector<std::string> kForeignNames{"", "OK", "Ready", " ok", "done ", "pending", "?", "inproc"};

TEST(RunStatusNames, EveryStatusRoundTripsThroughItsNameAndTheWire) {
  const std::vector<std::tuple<RunStatus, msg::RunStatus, std::string>> all{
      {RunStatus::ok, msg::RUN_OK, "ok"},
      {RunStatus::diverged, msg::RUN_DIVERGED, "diverged"},
      {RunStatus::failed, msg::RUN_FAILED, "failed"},
      {RunStatus::stopped, msg::RUN_STOPPED, "stopped"},
      {RunStatus::aborted, msg::RUN_ABORTED, "aborted"},
      {RunStatus::interrupted, msg::RUN_INTERRUPTED, "interrupted"}};
  for (const auto& [core, wire, name] : all) {
    EXPECT_EQ(runtime::to_string(core), name);
    EXPECT_EQ(runtime::run_status_from_string(name), core) << name;
    EXPECT_EQ(to_msg(core), wire) << name;
    EXPECT_EQ(from_msg(wire), core) << name;
    EXPECT_EQ(to_string(wire), name);
  }
}

TEST(RunStatusNames, AnUnknownNameIsRefusedNamingTheStatuses) {
  for (const std::string& name : kForeignNames) {
    EXPECT_EQ(refusal([&] { runtime::run_status_from_string(name); }),
              "run status: expected ok | diverged | failed | stopped | aborted | interrupted, got '" + name + "'");
  }
  EXPECT_EQ(refusal([] { runtime::run_status_from_string("running"); }),
            "run status: expected ok | diverged | failed | stopped | aborted | interrupted, got 'running'");
}

TEST(RunStatusNames, AWireValueOutsideTheEnumCountsAsFailed) {
  const auto foreign = static_cast<msg::RunStatus>(6);
  EXPECT_EQ(from_msg(foreign), RunStatus::failed);
  EXPECT_EQ(to_string(foreign), "failed");
  EXPECT_EQ(runtime::to_string(static_cast<RunStatus>(6)), "?");
}

TEST(ParticipantStateNames, EveryStateRoundTripsThroughItsNameAndTheWire) {
  const std::vector<std::tuple<ParticipantState, msg::ParticipantState, std::string>> all{
      {ParticipantState::ready, msg::PARTICIPANT_READY, "ready"},
      {ParticipantState::running, msg::PARTICIPANT_RUNNING, "running"},
      {ParticipantState::done, msg::PARTICIPANT_DONE, "done"},
      {ParticipantState::failed, msg::PARTICIPANT_FAILED, "failed"},
      {ParticipantState::stopping, msg::PARTICIPANT_STOPPING, "stopping"},
      {ParticipantState::degraded, msg::PARTICIPANT_DEGRADED, "degraded"}};
  for (const auto& [core, wire, name] : all) {
    EXPECT_EQ(runtime::to_string(core), name);
    EXPECT_EQ(runtime::participant_state_from_string(name), core) << name;
    EXPECT_EQ(to_msg(core), wire) << name;
    EXPECT_EQ(from_msg(wire), core) << name;
    EXPECT_EQ(to_string(wire), name);
  }
}

TEST(ParticipantStateNames, AnUnknownNameIsRefusedNamingTheStates) {
  for (const std::string& name : kForeignNames) {
    EXPECT_EQ(refusal([&] { runtime::participant_state_from_string(name); }),
              "participant state: expected ready | running | done | failed | stopping | degraded, got '" + name + "'");
  }
  EXPECT_EQ(refusal([] { runtime::participant_state_from_string("ok"); }),
            "participant state: expected ready | running | done | failed | stopping | degraded, got 'ok'");
}

TEST(ParticipantStateNames, AWireValueOutsideTheEnumIsNeitherReadyNorDone) {
  const auto foreign = static_cast<msg::ParticipantState>(6);
  EXPECT_EQ(from_msg(foreign), ParticipantState::failed);
  EXPECT_EQ(to_string(foreign), "failed");
  EXPECT_EQ(runtime::to_string(static_cast<ParticipantState>(6)), "?");
}

TEST(ParticipantRoleNames, EveryRoleRoundTripsThroughItsName) {
  const std::vector<std::pair<msg::ParticipantRole, std::string>> all{
      {msg::ROLE_PLANT, "plant"}, {msg::ROLE_CONTROLLER, "controller"}, {msg::ROLE_MONITOR, "monitor"}};
  for (const auto& [role, name] : all) {
    EXPECT_EQ(to_string(role), name);
    EXPECT_EQ(participant_role_from_string(name), role) << name;
  }
  for (const std::string& name : kForeignNames) {
    EXPECT_EQ(refusal([&] { participant_role_from_string(name); }),
              "participant role: expected plant | controller | monitor, got '" + name + "'");
  }
  EXPECT_EQ(refusal([] { participant_role_from_string("injector"); }),
            "participant role: expected plant | controller | monitor, got 'injector'");
  EXPECT_EQ(to_string(static_cast<msg::ParticipantRole>(3)), "?");
}

TEST(EvaluationStatusNames, EveryStatusRoundTripsThroughItsName) {
  const std::vector<std::pair<msg::EvaluationStatus, std::string>> all{
      {msg::EVALUATION_OK, "ok"}, {msg::EVALUATION_DIVERGED, "diverged"}, {msg::EVALUATION_ERROR, "error"}};
  for (const auto& [status, name] : all) {
    EXPECT_EQ(to_string(status), name);
    EXPECT_EQ(evaluation_status_from_string(name), status) << name;
  }
  for (const std::string& name : kForeignNames) {
    EXPECT_EQ(refusal([&] { evaluation_status_from_string(name); }),
              "evaluation status: expected ok | diverged | error, got '" + name + "'");
  }
  EXPECT_EQ(refusal([] { evaluation_status_from_string("failed"); }),
            "evaluation status: expected ok | diverged | error, got 'failed'");
  EXPECT_EQ(to_string(static_cast<msg::EvaluationStatus>(3)), "?");
}

TEST(WorkerStateNames, EveryStateRoundTripsThroughItsName) {
  const std::vector<std::pair<msg::WorkerState, std::string>> all{{msg::WORKER_READY, "ready"},
                                                                  {msg::WORKER_LEAVING, "leaving"}};
  for (const auto& [state, name] : all) {
    EXPECT_EQ(to_string(state), name);
    EXPECT_EQ(worker_state_from_string(name), state) << name;
  }
  for (const std::string& name : kForeignNames) {
    EXPECT_EQ(refusal([&] { worker_state_from_string(name); }),
              "worker state: expected ready | leaving, got '" + name + "'");
  }
  EXPECT_EQ(refusal([] { worker_state_from_string("stopping"); }),
            "worker state: expected ready | leaving, got 'stopping'");
  EXPECT_EQ(to_string(static_cast<msg::WorkerState>(2)), "?");
}

// XCDR1 writes an enum as its 32-bit ordinal: these numbers are what another vendor's reader decodes, so a reordered
// IDL enum would silently change the meaning of every sample on the wire.
TEST(WireEnums, KeepTheOrdinalsOfTheIdl) {
  EXPECT_EQ(std::vector<std::uint32_t>({msg::RUN_OK, msg::RUN_DIVERGED, msg::RUN_FAILED, msg::RUN_STOPPED,
                                        msg::RUN_ABORTED, msg::RUN_INTERRUPTED}),
            std::vector<std::uint32_t>({0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(std::vector<std::uint32_t>({msg::PARTICIPANT_READY, msg::PARTICIPANT_RUNNING, msg::PARTICIPANT_DONE,
                                        msg::PARTICIPANT_FAILED, msg::PARTICIPANT_STOPPING}),
            std::vector<std::uint32_t>({0, 1, 2, 3, 4}));
  EXPECT_EQ(std::vector<std::uint32_t>({msg::ROLE_PLANT, msg::ROLE_CONTROLLER, msg::ROLE_MONITOR}),
            std::vector<std::uint32_t>({0, 1, 2}));
  EXPECT_EQ(std::vector<std::uint32_t>({msg::BACKEND_INPROC, msg::BACKEND_DDS}), std::vector<std::uint32_t>({0, 1}));
  EXPECT_EQ(std::vector<std::uint32_t>({msg::EVALUATION_OK, msg::EVALUATION_DIVERGED, msg::EVALUATION_ERROR}),
            std::vector<std::uint32_t>({0, 1, 2}));
  EXPECT_EQ(std::vector<std::uint32_t>({msg::WORKER_READY, msg::WORKER_LEAVING}), std::vector<std::uint32_t>({0, 1}));
}

// The one conversion of a run's summary: every field carried, distinct values so that a swap shows, and the
// message cut to its bound.
TEST(SummaryConversion, EveryFieldRoundTripsThroughTheMessage) {
  runtime::RunSummary s;
  s.run_id = "r-1";
  s.status = RunStatus::aborted;
  s.message = std::string(300, 'x');
  s.steps = 412;
  s.metrics.ise = 0.1 + 1e-17;
  s.metrics.ise_axis = {0.25, 0.5};
  s.metrics.iae = 2.0;
  s.metrics.itae = 3.0;
  s.metrics.final_error = 4.0;
  s.metrics.max_error = 5.0;
  s.period = {11.0, 12.0, 13.0, 14.0, 0};
  s.jitter = {15.0, 0.0, 16.0, 17.0, 0};
  s.exec = {18.0, 0.0, 19.0, 20.0, 0};
  s.late_commands = 21;
  s.missing_commands = 22;
  s.rejected_samples = 23;
  s.rejected_injections = 24;
  s.controller_faults = 25;
  s.wall_time_s = 26.0;
  s.abort_step = 412;
  s.abort_time_s = 4.12;
  s.degraded_steps = 29;
  s.clipped_commands = 30;
  s.handovers = 31;
  s.rejected = {32, 33, 34, 35, 36, 37, 38, 39};
  const msg::EpisodeSummary m = to_msg(s);
  EXPECT_EQ(m.message().size(), 256u);
  EXPECT_EQ(m.status(), msg::RUN_ABORTED);
  EXPECT_EQ(m.rejected().unknown_run(), 39u);
  const runtime::RunSummary back = from_msg(m);
  EXPECT_EQ(back.message, std::string(256, 'x'));
  s.message = back.message;
  EXPECT_EQ(back.run_id, s.run_id);
  EXPECT_EQ(back.status, s.status);
  EXPECT_EQ(back.steps, s.steps);
  EXPECT_EQ(back.metrics.ise, s.metrics.ise);
  EXPECT_EQ(back.metrics.ise_axis, s.metrics.ise_axis);
  EXPECT_EQ(back.metrics.iae, s.metrics.iae);
  EXPECT_EQ(back.metrics.itae, s.metrics.itae);
  EXPECT_EQ(back.metrics.final_error, s.metrics.final_error);
  EXPECT_EQ(back.metrics.max_error, s.metrics.max_error);
  for (const auto& [got, want] :
       {std::pair{back.period, s.period}, std::pair{back.jitter, s.jitter}, std::pair{back.exec, s.exec}}) {
    EXPECT_EQ(got.mean, want.mean);
    EXPECT_EQ(got.p50, want.p50);
    EXPECT_EQ(got.p99, want.p99);
    EXPECT_EQ(got.max, want.max);
  }
  EXPECT_EQ(back.late_commands, 21u);
  EXPECT_EQ(back.missing_commands, 22u);
  EXPECT_EQ(back.rejected_samples, 23u);
  EXPECT_EQ(back.rejected_injections, 24u);
  EXPECT_EQ(back.controller_faults, 25u);
  EXPECT_EQ(back.wall_time_s, 26.0);
  EXPECT_EQ(back.abort_step, 412);
  EXPECT_EQ(back.abort_time_s, 4.12);
  EXPECT_EQ(back.degraded_steps, 29u);
  EXPECT_EQ(back.clipped_commands, 30u);
  EXPECT_EQ(back.handovers, 31u);
  EXPECT_EQ(back.rejected, s.rejected);
}

TEST(RunClaims, AClaimAndAStartCarryWhatTheyAreGiven) {
  const msg::RunClaim c = run_claim("r-1", msg::ROLE_CONTROLLER, "0a0b0c0d0e0f101112131415", 42, 7, true);
  EXPECT_EQ(c.run_id().to_string(), "r-1");
  EXPECT_EQ(c.participant().to_string(), "0a0b0c0d0e0f101112131415");
  EXPECT_EQ(c.role(), msg::ROLE_CONTROLLER);
  EXPECT_EQ(c.pid(), 42);
  EXPECT_EQ(c.token(), 7u);
  EXPECT_TRUE(c.take_over());
  EXPECT_FALSE(episode_start("r-1", "{}").require_monitor());
  EXPECT_TRUE(episode_start("r-1", "{}", false, 1.0, 1.0, 0.0, true).require_monitor());
}

}  // namespace
}  // namespace pma::net
