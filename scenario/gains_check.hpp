#pragma once
/// @file
/// The check of PMA gains that replace a run's gains at run time (`pma gains`, pma/gains): the checks a scenario
/// file's gains pass, from the same table (scenario/controller_schema.cpp), so that a gain refused in a file is
/// refused live with the same words.

#include <vector>

#include "controller/core/pma.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// Throws std::invalid_argument unless `gains` may replace the gains of the PMA run of `scenario` (docs/math.md §2):
/// one set or d sets, finite (as PmaController::set_gains checks them), and every gain within its range of the
/// scenario table, e.g. "controller.k_beta: expected a number > 0, got -0.1" (one set) or
/// "controller.per_axis.1.kp: ..." (one set per axis). Also throws when the scenario's controller is not pma.
void check_pma_gains(const Scenario& scenario, const std::vector<PmaGains>& gains);

}  // namespace pma
