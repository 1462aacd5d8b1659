#pragma once
/// @file
/// What a participant reports of itself on pma/health (ParticipantHealth.state), and the one spelling of each state
/// for the logs. The run protocol (orchestrator.hpp) waits for `ready` before START and for `done` after the summary.

#include <stdexcept>
#include <string>
#include <string_view>

namespace pma::runtime {

enum class ParticipantState {
  ready,     ///< up and listening (reported once, at start)
  running,   ///< serving the run named beside it
  done,      ///< the run named beside it is over (the monitor: its files are written)
  failed,    ///< the run named beside it failed here
  stopping,  ///< leaving the domain
  /// Idle (its last report was ready, done or failed) and no longer hearing a peer: the detail beside it names the
  /// peers lost (runtime/peer_watch.hpp).
  degraded,
};

/// "ready", "running", "done", "failed", "stopping", "degraded" ("?" for a value outside the enum).
constexpr std::string_view to_string(ParticipantState state) {
  switch (state) {
    case ParticipantState::ready: return "ready";
    case ParticipantState::running: return "running";
    case ParticipantState::done: return "done";
    case ParticipantState::failed: return "failed";
    case ParticipantState::stopping: return "stopping";
    case ParticipantState::degraded: return "degraded";
  }
  return "?";
}

/// The state `name` spells; throws std::invalid_argument for any other text.
inline ParticipantState participant_state_from_string(std::string_view name) {
  for (const ParticipantState s : {ParticipantState::ready, ParticipantState::running, ParticipantState::done,
                                   ParticipantState::failed, ParticipantState::stopping, ParticipantState::degraded}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument(
      "participant state: expected ready | running | done | failed | stopping | degraded, got '" + std::string(name) +
      "'");
}

}  // namespace pma::runtime
