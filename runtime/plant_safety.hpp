#pragma once
/// @file
/// The plant's safety rules for one run (scenario key `plant.safety`, docs/parameters.md; their effect in
/// docs/dds.md, "Watchdog and safe command"): how long a real-time plant goes without a command before it applies its
/// safe command, what the safe command is, whether the run then ends or goes on degraded, and the bound on u.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace pma::runtime {

/// What the plant applies once the watchdog fires: u = 0, the last command applied, or a fixed vector.
enum class SafeCommandKind { zero, hold, value };
/// What a real-time run does once the watchdog fires: end `aborted`, or go on under the safe command until commands
/// return.
enum class CommandLoss { abort, degrade };
/// What a command beyond u_max becomes: clipped to the bound (and counted), or rejected like any invalid command.
enum class CommandLimit { clip, refuse };

struct PlantSafety {
  std::int64_t command_timeout_periods = 3;  ///< real time: consecutive ticks without a command, >= 1
  SafeCommandKind safe_command = SafeCommandKind::zero;
  Eigen::VectorXd safe_value;  ///< safe_command value: d entries, within u_max
  CommandLoss on_command_loss = CommandLoss::abort;
  Eigen::VectorXd u_max;  ///< |u_i| <= u_max_i, each > 0; one entry: every axis; empty: no bound
  CommandLimit u_limit = CommandLimit::clip;
};

/// "zero", "hold", "value"; "abort", "degrade"; "clip", "refuse": the scenario file's names.
constexpr std::string_view to_string(SafeCommandKind k) {
  switch (k) {
    case SafeCommandKind::zero: return "zero";
    case SafeCommandKind::hold: return "hold";
    case SafeCommandKind::value: return "value";
  }
  return "?";
}
constexpr std::string_view to_string(CommandLoss l) { return l == CommandLoss::abort ? "abort" : "degrade"; }
constexpr std::string_view to_string(CommandLimit l) { return l == CommandLimit::clip ? "clip" : "refuse"; }

}  // namespace pma::runtime
