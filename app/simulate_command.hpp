#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// Registers `pma simulate`: in-process runs of scenario files, with their CSV, JSON summary and plots.
void add_simulate_command(CLI::App& app);

}  // namespace pma
