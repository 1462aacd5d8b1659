// A campaign file's tables: its `campaign:` settings, and the keys of a study entry (documented here, read by
// campaign_config.cpp, since most of them take one value or a list of values that expand into studies).
#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

using schema::Range;

schema::Table<CampaignSettings> make_campaign_settings_table() {
  schema::Table<CampaignSettings> t("campaign", "The `campaign:` settings of a campaign file (`pma optimize FILE`).");
  t.integer("workers", &CampaignSettings::workers)
      .describe("local `pma worker` processes: -1 one per hardware core, 0 none (external workers only)")
      .range(Range::closed(-1.0, 256.0))
      .expected("an integer in [-1, 256] (-1: one per hardware core, 0: external workers only)");
  t.integer("concurrent_studies", &CampaignSettings::concurrent_studies)
      .describe("studies running at once, 0: all")
      .range(Range::closed(0.0, static_cast<double>(kMaxStudies)))
      .expected("an integer in [0, 256] (0: all)");
  t.number("request_timeout", &CampaignSettings::request_timeout_s)
      .describe("an evaluation unanswered this long is re-sent to another worker")
      .unit("s")
      .range(Range::above(0.0))
      .expected("a number of seconds > 0");
  t.number("worker_timeout", &CampaignSettings::worker_timeout_s)
      .describe("a worker silent this long is gone")
      .unit("s")
      .range(Range::above(0.0))
      .expected("a number of seconds > 0");
  t.integer("capacity", &CampaignSettings::capacity)
      .describe("requests in flight per worker")
      .range(Range::closed(1.0, 16.0))
      .expected("an integer in [1, 16] (requests per worker)");
  return t;
}

struct StudyEntry {};

schema::FieldDoc entry_key(std::string key, std::string type, std::string default_text, std::string description) {
  schema::FieldDoc d;
  d.key = std::move(key);
  d.type = std::move(type);
  d.default_text = std::move(default_text);
  d.description = std::move(description);
  return d;
}

schema::Table<StudyEntry> study_entry_table() {
  schema::Table<StudyEntry> t(
      "studies[i]",
      "One entry of `studies:` (required, non-empty; at most 256 studies once expanded). `defaults:` takes the same "
      "keys but `name`. An entry is the cartesian product of its list-valued scenario x algorithm x seed x backend.");
  t.documented(entry_key("name", "string", "the algorithm's name",
                         "the study id (1..48 of [A-Za-z0-9_.-], not starting with '.'), suffixed for each list"));
  t.documented(entry_key("scenario", "path or list of paths", "defaults.scenario",
                         "scenario files, relative to the campaign file's folder; their controller is the PMA"));
  t.documented(entry_key("algorithm", "name or list", "optimizer.algorithm", "shorthand for optimizer.algorithm"));
  t.documented(entry_key("seed", "integer or list", "optimizer.seed", "shorthand for optimizer.seed, >= 0"));
  t.documented(entry_key("backend", "choice or list", "inproc",
                         "inproc: the episode runs in the worker; dds: plant and controller participants (lockstep)"));
  t.documented(entry_key("set", "string or list", "none", "scenario overrides key=value, as `pma simulate --set`"));
  t.documented(entry_key("optimizer", "mapping", "defaults.optimizer",
                         "the optimizer section above, applied over defaults.optimizer"));
  return t;
}

}  // namespace

const schema::Table<CampaignSettings>& campaign_settings_table() {
  static const schema::Table<CampaignSettings> table = make_campaign_settings_table();
  return table;
}

std::vector<schema::TableDoc> tuning_parameter_docs() {
  schema::TableDoc campaign = campaign_settings_table().doc("campaign.");
  campaign.fields.insert(campaign.fields.begin(),
                         entry_key("name", "string", "the file's stem",
                                   "the campaign's name (1..48 of [A-Za-z0-9_.-], not starting with '.')"));
  return {tuning_table().doc("optimizer."), campaign, study_entry_table().doc("studies[i].")};
}

}  // namespace pma::optimizer
