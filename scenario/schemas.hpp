#pragma once
/// @file
/// The parameter tables of a scenario (config/schema.hpp): for every key of a scenario file its type, default,
/// range, unit and description, defined once. load_scenario reads through them, scenario_to_json writes through
/// them, and `pma params` renders them as docs/parameters.md. The tables bind the cores' own Params structs, so the
/// cores stay free of YAML.

#include <vector>

#include "config/schema.hpp"
#include "scenario/scenario.hpp"

namespace pma {

/// The top level: name, description, h, t_final, target (it sets the dimension d), xi0; the sections below are
/// read by load_scenario with their own tables.
const schema::Table<Scenario>& scenario_table();
/// `plant:` the model (linear | gmr, with their keys), mu, divergence_bound; `safety` has a table of its own.
const schema::Table<PlantSpec>& plant_table();
/// `plant.safety:` its plain keys; safe_command and u_max (a name or a vector, a number or a vector) are read and
/// written by read_plant_safety and plant_safety_to_json, which also check them against d and each other.
const schema::Table<runtime::PlantSafety>& plant_safety_table();
void read_plant_safety(ConfigMap& m, runtime::PlantSafety& safety, schema::Context& ctx);
nlohmann::json plant_safety_to_json(const runtime::PlantSafety& safety);
/// `reference:` type (exact_ds | minimum_jerk | demonstration | csv) and its keys.
const schema::Table<ReferenceSpec>& reference_table();
/// `controller:` type (pma | clf | ipi | pid | open_loop) and its keys.
const schema::Table<ControllerSpec>& controller_table();
/// The PMA's own keys (the gains, per_axis, decay_clock, ...), the alternative `type: pma` of controller_table().
const schema::Table<PmaParams>& pma_table();
/// One entry of `disturbances:` profile and its keys, window, window_mode, axes.
const schema::Table<DisturbanceSpec>& disturbance_table();

/// Every table of a scenario file, in the file's order.
std::vector<schema::TableDoc> scenario_parameter_docs();

}  // namespace pma
