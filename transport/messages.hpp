#pragma once
/// @file
/// Conversions between the IDL types and the cores, with the size checks Fast DDS does not make (a sequence
/// longer than its bound makes `write` fail silently), and the closed vocabularies of the topics (the IDL enums):
/// their conversions to the cores' enums, and the one spelling of those that have no core enum.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "idl/pma.h"
#include "runtime/participant_state.hpp"
#include "runtime/run_status.hpp"
#include "runtime/run_summary.hpp"

namespace pma::net {

inline constexpr std::size_t kMaxDim = msg::MAX_DIM;
inline constexpr std::size_t kMaxRunId = 64;

/// Throws std::invalid_argument unless the run id is 1..64 characters of [A-Za-z0-9_.-].
void validate_run_id(std::string_view run_id);

/// The START of a run: lockstep (time_scale and deadline_fraction unused) or real time; pace 0: as fast as possible;
/// require_monitor: the plant begins step 0 only once a monitor also claimed the run.
msg::EpisodeControl episode_start(const std::string& run_id, const std::string& scenario_json, bool lockstep = true,
                                  double time_scale = 1.0, double deadline_fraction = 1.0, double pace = 0.0,
                                  bool require_monitor = false);

/// A claim of run_id by this participant (`participant`: its GUID prefix, DdsNode::guid); a controller states what
/// its loop threads run under (`scheduling`, cut to 128 characters).
msg::RunClaim run_claim(const std::string& run_id, msg::ParticipantRole role, const std::string& participant, long pid,
                        std::uint64_t token = 0, bool take_over = false, std::string_view scheduling = {});

/// The one conversion of a run's summary to and from pma/summary (the message's string fields cut to their bounds;
/// the metrics' sample count and the series' counts are not carried).
msg::EpisodeSummary to_msg(const runtime::RunSummary& summary);
runtime::RunSummary from_msg(const msg::EpisodeSummary& summary);

/// Copies values into a bounded sequence; throws std::invalid_argument when there are more than `bound`.
void to_sequence(std::span<const double> values, std::vector<double>& out, std::size_t bound = kMaxDim);
inline Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

/// Copies a string into a bounded IDL string, cutting it to `bound` characters.
std::string bounded(std::string_view text, std::size_t bound);

// The IDL enums. A received value outside its enum (a writer of another version or vendor) is never an error in a
// reader's callback: from_msg maps it to the value that asks nothing of the receiver (named beside each), to_string
// names what from_msg makes of it, and a vocabulary without a core enum names it "?".

/// EpisodeSummary.status. Outside the enum: failed.
msg::RunStatus to_msg(runtime::RunStatus status);
runtime::RunStatus from_msg(msg::RunStatus status);
/// runtime::to_string of the status (summary.json, runs.csv, the logs).
std::string_view to_string(msg::RunStatus status);

/// ParticipantHealth.state. Outside the enum: failed (neither ready nor done, so the run protocol waits on).
msg::ParticipantState to_msg(runtime::ParticipantState state);
runtime::ParticipantState from_msg(msg::ParticipantState state);
std::string_view to_string(msg::ParticipantState state);

/// ParticipantHealth.role: "plant", "controller", "monitor" (the participant's subcommand; it also starts the
/// participant key). participant_role_from_string throws std::invalid_argument for any other text.
std::string_view to_string(msg::ParticipantRole role);
msg::ParticipantRole participant_role_from_string(std::string_view name);

/// EvaluationResult.status: "ok", "diverged", "error"; the parse throws std::invalid_argument for any other text.
std::string_view to_string(msg::EvaluationStatus status);
msg::EvaluationStatus evaluation_status_from_string(std::string_view name);

/// WorkerStatus.state: "ready", "leaving"; the parse throws std::invalid_argument for any other text.
std::string_view to_string(msg::WorkerState state);
msg::WorkerState worker_state_from_string(std::string_view name);

}  // namespace pma::net
