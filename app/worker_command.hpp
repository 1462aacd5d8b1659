#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// Registers `pma worker`: evaluates tuning episodes for any campaign on the domain (optimizer/node/worker_node.hpp).
void add_worker_command(CLI::App& app);

}  // namespace pma
