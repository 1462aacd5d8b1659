#pragma once
/// @file
/// How a run ended (pma/summary's EpisodeSummary.status), and the one spelling of each status: summary.json,
/// runs.csv, the logs and the terminal all write these names.

#include <stdexcept>
#include <string>
#include <string_view>

namespace pma::runtime {

enum class RunStatus {
  ok,           ///< ran to its last step
  diverged,     ///< the state left the divergence bound or stopped being finite
  failed,       ///< could not go on: no controller, a command that never came, a state not written, an invalid scenario
  stopped,      ///< STOP ended it before its last step
  aborted,      ///< a safety rule ended it: the plant went to its safe command (the summary says when and why)
  interrupted,  ///< its orchestrator (`pma run`) was interrupted by a signal and stopped it
};

/// "ok", "diverged", "failed", "stopped", "aborted", "interrupted" ("?" for a value outside the enum).
constexpr std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::ok: return "ok";
    case RunStatus::diverged: return "diverged";
    case RunStatus::failed: return "failed";
    case RunStatus::stopped: return "stopped";
    case RunStatus::aborted: return "aborted";
    case RunStatus::interrupted: return "interrupted";
  }
  return "?";
}

/// The status `name` spells; throws std::invalid_argument for any other text.
inline RunStatus run_status_from_string(std::string_view name) {
  for (const RunStatus s : {RunStatus::ok, RunStatus::diverged, RunStatus::failed, RunStatus::stopped,
                            RunStatus::aborted, RunStatus::interrupted}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("run status: expected ok | diverged | failed | stopped | aborted | interrupted, got '" +
                              std::string(name) + "'");
}

}  // namespace pma::runtime
