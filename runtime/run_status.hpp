#pragma once
/// @file
/// How a run ended (pma/summary's EpisodeSummary.status), and the one spelling of each status: summary.json,
/// runs.csv, the logs and the terminal all write these names.

#include <stdexcept>
#include <string>
#include <string_view>

namespace pma::runtime {

enum class RunStatus {
  ok,        ///< ran to its last step
  diverged,  ///< the state left the divergence bound or stopped being finite
  failed,    ///< could not go on: no controller, a command that never came, a state not written, an invalid scenario
  stopped,   ///< STOP ended it before its last step
};

/// "ok", "diverged", "failed", "stopped" ("?" for a value outside the enum).
constexpr std::string_view to_string(RunStatus status) {
  switch (status) {
    case RunStatus::ok: return "ok";
    case RunStatus::diverged: return "diverged";
    case RunStatus::failed: return "failed";
    case RunStatus::stopped: return "stopped";
  }
  return "?";
}

/// The status `name` spells; throws std::invalid_argument for any other text.
inline RunStatus run_status_from_string(std::string_view name) {
  for (const RunStatus s : {RunStatus::ok, RunStatus::diverged, RunStatus::failed, RunStatus::stopped}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("run status: expected ok | diverged | failed | stopped, got '" + std::string(name) + "'");
}

}  // namespace pma::runtime
