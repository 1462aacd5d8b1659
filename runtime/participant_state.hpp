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
};

/// "ready", "running", "done", "failed", "stopping" ("?" for a value outside the enum).
constexpr std::string_view to_string(ParticipantState state) {
  switch (state) {
    case ParticipantState::ready: return "ready";
    case ParticipantState::running: return "running";
    case ParticipantState::done: return "done";
    case ParticipantState::failed: return "failed";
    case ParticipantState::stopping: return "stopping";
  }
  return "?";
}

/// The state `name` spells; throws std::invalid_argument for any other text.
inline ParticipantState participant_state_from_string(std::string_view name) {
  for (const ParticipantState s : {ParticipantState::ready, ParticipantState::running, ParticipantState::done,
                                   ParticipantState::failed, ParticipantState::stopping}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("participant state: expected ready | running | done | failed | stopping, got '" +
                              std::string(name) + "'");
}

}  // namespace pma::runtime
