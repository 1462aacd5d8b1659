#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace pma {

/// Registers `pma params [SECTION] [--markdown]`: every key of a scenario file, of the optimizer section and of a
/// campaign file, from their parameter tables; and the scenario's keys as the footer of `pma simulate --help`.
/// Register it after `simulate`.
void add_params_command(CLI::App& app);

/// docs/parameters.md, as the tables generate it (`pma params --markdown`).
std::string parameters_markdown();

}  // namespace pma
