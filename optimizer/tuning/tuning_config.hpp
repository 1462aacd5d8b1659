#pragma once
/// @file
/// The configuration of `pma optimize`, resolved in one place: defaults, then the `optimizer:` section of a --config
/// YAML file (strict: unknown keys and bad values are errors naming file:line and key), then the command line
/// (--param NAME:MIN:MAX[:log], --algorithm, ...). Only parsing and validation: no optimisation, no output.
///
/// The YAML section, every key optional (the defaults shown):
///
///     optimizer:
///       algorithm: multistart_bfo      # or bfo, LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, GN_DIRECT_L, ...
///       seed: 1
///       max_evaluations: 1000
///       max_time: 0                    # seconds, 0: no limit
///       f_rel_tol: 0                   # progress below f_rel_tol |f| does not count
///       x_rel_tol: 1.0e-4              # smallest step, fraction of each parameter's (log) range
///       failure_penalty: 1.0e6         # the value of a diverging episode (recorded as failed)
///       parameters:                    # the gains tuned; the others keep the scenario's values
///         - {name: kp, min: 0.01, max: 100, log: true}
///         - {name: ki, min: 0.1, max: 2000, log: true}
///         - {name: k_alpha, min: 1, max: 1.0e4, log: true}
///         - {name: k_beta, min: 1.0e-3, max: 10, log: true}
///       multistart: {starts: 2, samples: 0, min_distance: 0.1, round_evaluations: 0}
///       bfo: {initial_step: 0.25, expand: 1.42, shrink: 0.2, max_step: 0.5, inertia: 6, stall_bases: 3}
///       nlopt: {initial_step: 0.1, local_algorithm: LN_SBPLX, local_max_evaluations: 0, population: 0}
///
/// `bfo` applies to the BFO-style search wherever it runs (algorithm bfo, and multistart_bfo's searches).

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "config/config_reader.hpp"
#include "optimizer/core/optimize.hpp"
#include "optimizer/core/search_space.hpp"
#include "optimizer/tuning/pma_objective.hpp"

namespace pma::optimizer {

struct TuningConfig {
  OptimizerOptions options;
  std::vector<Parameter> parameters;
};

/// All four gains, log-scaled: kp [0.01, 100], ki [0.1, 2000], k_alpha [1, 1e4], k_beta [1e-3, 10]; 1000 evaluations.
TuningConfig default_tuning_config();

/// Applies the `optimizer:` section of `file` (the file's only top-level key) to `config`; keys absent keep their
/// value, `parameters` replaces the list. Throws ConfigError "<file>:<line>: optimizer.<key>: expected ..." for the
/// first problem: an unknown key, a wrong type, MIN >= MAX, a log-scaled MIN <= 0, an unknown or repeated gain, an
/// unknown algorithm.
void read_tuning_config(const std::filesystem::path& file, TuningConfig& config);

/// Applies the keys of an `optimizer:` mapping (the schema above) to `config`, then finishes `section` (an unknown
/// key is an error); keys absent keep their value, `parameters` replaces the list. Errors name the section's source
/// (file:line) and its dotted keys (`<section path>.<key>`). Checks every value it reads, not the combination
/// (call validate() once every section is applied). Used for a file's section and for a campaign's `optimizer:` keys.
void read_tuning_section(ConfigMap& section, TuningConfig& config);

/// The inverse of to_json(TuningConfig): every key of the section schema (absent ones keep their default), read as
/// strictly as a file and validated. `label` names the source in messages ("<label>:1: optimizer.seed: ...").
TuningConfig tuning_from_json(const nlohmann::json& j, const std::string& label);

/// Parses `--param NAME:MIN:MAX[:log|:linear]` (e.g. kp:0.01:100:log). Throws ConfigError "--param <text>: ...".
Parameter parse_parameter_option(const std::string& text);

/// Parses --algorithm / --local-algorithm values. Throws ConfigError "<option> <text>: unknown algorithm ...".
Algorithm parse_algorithm_option(const std::string& option, const std::string& text);

/// The gains named by the parameters, in order. Throws ConfigError for a name that is not a PMA gain or repeats,
/// naming `source` (e.g. "--param").
std::vector<PmaGain> tuned_gains(const std::vector<Parameter>& parameters, const std::string& source);

/// Checks what read_tuning_config and the options cannot check alone (the search space, the option ranges).
/// Throws ConfigError prefixed with `source`.
void validate(const TuningConfig& config, const std::string& source);

/// The resolved configuration, every field, in the YAML section's schema (so it can be read back).
nlohmann::json to_json(const TuningConfig& config);

}  // namespace pma::optimizer
