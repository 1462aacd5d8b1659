#pragma once
/// @file
/// The parameter tables of `pma optimize` (config/schema.hpp): the `optimizer:` section (algorithm, budget, the gains
/// tuned and their bounds, the solvers' options) and the `campaign:` settings of a campaign file. read_tuning_section,
/// to_json(TuningConfig) and the campaign's settings read and write through them; `pma params` renders them.

#include <vector>

#include "config/schema.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "optimizer/tuning/tuning_config.hpp"

namespace pma::optimizer {

/// The `optimizer:` section; its defaults are default_tuning_config().
const schema::Table<TuningConfig>& tuning_table();
/// The `campaign:` settings but `name` (a campaign's JSON holds the name apart from its settings).
const schema::Table<CampaignSettings>& campaign_settings_table();

/// The optimizer section, then the campaign file (its settings, and the keys of a study entry, which campaign_config
/// reads by hand: most of them take a value or a list of values).
std::vector<schema::TableDoc> tuning_parameter_docs();

}  // namespace pma::optimizer
