#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// Registers `pma optimize`: tunes a PMA scenario's gains for the lowest ISE (docs/math.md §6) in-process, and writes
/// the evaluation history, the best gains and their re-run.
void add_optimize_command(CLI::App& app);

}  // namespace pma
