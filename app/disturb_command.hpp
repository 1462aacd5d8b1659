#pragma once

#include <CLI/CLI.hpp>

namespace pma {

/// `pma disturb`: inject a disturbance into a running run; `pma gains`: send new PMA gains to a live controller.
void add_disturb_command(CLI::App& app);
void add_gains_command(CLI::App& app);

}  // namespace pma
