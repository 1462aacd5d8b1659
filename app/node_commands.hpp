#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// `pma plant` and `pma controller`: the long-running participants.
void add_node_commands(CLI::App& app);

}  // namespace pma
