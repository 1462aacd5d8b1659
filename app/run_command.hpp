#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// `pma run`: starts plant, controller and monitor as child processes, runs one episode over DDS, stops them.
void add_run_command(CLI::App& app);

}  // namespace pma
