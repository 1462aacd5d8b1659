#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// Registers `pma monitor`: the monitor participant, recording every run it observes on the bus into the same
/// per-run output as `pma simulate`, until SIGINT/SIGTERM.
void add_monitor_command(CLI::App& app);

}  // namespace pma
