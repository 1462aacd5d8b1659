#pragma once
/// @file
/// The parameter tables of `pma optimize` (config/schema.hpp): the `optimizer:` section (algorithm, budget, the gains
/// tuned and their bounds, the solvers' options) and a campaign file (its `campaign:` settings, `defaults:` and its
/// study entries). read_tuning_section, to_json(TuningConfig) and read_campaign_config read and write through them;
/// `pma params` renders them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/schema.hpp"
#include "optimizer/tuning/campaign_config.hpp"
#include "optimizer/tuning/tuning_config.hpp"

namespace pma::optimizer {

/// A study entry (or `defaults:`) as written, before it is merged with the defaults and expanded into studies
/// (campaign_config.hpp); each value keeps where it was written, for the checks made then.
struct StudyEntry {
  schema::Origin origin;  ///< the entry itself ("studies.<i>" or "defaults")
  std::optional<std::string> name;
  schema::Origin name_origin;               ///< the name, or the entry when it has none
  schema::OneOrList<std::string> scenario;  ///< as written: relative to the campaign file's folder
  schema::OneOrList<Algorithm> algorithm;
  schema::OneOrList<std::uint64_t> seed;
  schema::OneOrList<Backend> backend;
  schema::OneOrList<std::string> set;  ///< scenario overrides key=value
  /// The tuning the entry starts from (a study: the defaults'), with its `optimizer:` keys applied.
  TuningConfig tuning = default_tuning_config();
  std::vector<std::string> optimizer_keys;  ///< the keys its `optimizer:` mapping gave
};

/// A campaign file as written: its settings (the name defaults to the file's stem, which the caller puts in the
/// object it reads into), `defaults:` and the study entries.
struct CampaignFile {
  CampaignSettings settings;
  StudyEntry defaults;
  std::vector<StudyEntry> studies;
};

/// The `optimizer:` section; its defaults are default_tuning_config().
const schema::Table<TuningConfig>& tuning_table();
/// The `campaign:` settings but `name` (a campaign's JSON holds the name apart from its settings).
const schema::Table<CampaignSettings>& campaign_settings_table();
/// A campaign file: `campaign:` (name and settings), `defaults:` and `studies:`, each entry read over the defaults'
/// tuning. Reads and checks every key; the expansion into studies and the checks of the scenario files are
/// read_campaign_config's.
const schema::Table<CampaignFile>& campaign_file_table();

/// The optimizer section, then the campaign file: its settings, `defaults:` and a study entry.
std::vector<schema::TableDoc> tuning_parameter_docs();

}  // namespace pma::optimizer
