#pragma once
/// @file
/// A fitted GMR model as data (docs/math.md §1): the joint mixture over (xi, xi_dot) that GmrDs regresses on, as a
/// JSON value that reads back bit for bit. A self-contained START carries it as `plant.fitted` (docs/dds.md,
/// "START"), so a participant builds the plant model without the demonstrations; a model file can hold the same.
///
///     {"dim": d, "components": [{"prior": pi_k, "mean": [2d numbers], "covariance": [2d rows of 2d numbers]}, ...]}

#include <nlohmann/json.hpp>

#include <cstddef>

#include "config/config_reader.hpp"
#include "plant/core/gmr_ds.hpp"

namespace pma {

/// The model's joint mixture as data. Numbers are written as their shortest decimal form that reads back to the
/// same double, so gmr_model_from_config(gmr_model_to_json(m)) evaluates bit for bit as m.
[[nodiscard]] nlohmann::json gmr_model_to_json(const GmrDs& model);

/// Reads the mapping gmr_model_to_json writes and builds the model. `dim` must equal d (the scenario's dimension);
/// every refusal (a missing key, a mean or covariance of the wrong size, a non-finite number, a mixture GmrDs
/// rejects) throws ConfigError naming the key and what was expected.
[[nodiscard]] GmrDs gmr_model_from_config(ConfigMap& m, std::size_t d);

}  // namespace pma
