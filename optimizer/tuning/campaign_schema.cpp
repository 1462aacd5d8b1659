// A campaign file's tables: its `campaign:` settings, `defaults:` and a study entry, most of whose keys take one
// value or a list of values (expanded into studies by campaign_config.cpp), and the file itself.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

using schema::Access;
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

/// The `campaign:` mapping of a file: the name, then the settings.
schema::Table<CampaignSettings> campaign_section_table() {
  schema::Table<CampaignSettings> t("campaign", "The `campaign:` settings of a campaign file (`pma optimize FILE`).");
  t.string("name", &CampaignSettings::name)
      .describe("the campaign's name (1..48 of [A-Za-z0-9_.-], not starting with '.')")
      .default_text("the file's stem")
      .check([](const CampaignSettings& s) { return is_valid_id(s.name); },
             "a campaign name of " + std::string(kIdRule));
  t.embed(campaign_settings_table(), schema::itself<CampaignSettings>());
  return t;
}

std::optional<Algorithm> algorithm_named(const std::string& text) {
  try {
    return parse_algorithm(text);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

std::string algorithm_names() {
  std::string names;
  for (const Algorithm a : all_algorithms()) names += (names.empty() ? "" : ", ") + std::string(to_string(a));
  return names;
}

std::optional<std::uint64_t> seed_of(const std::string& text) {
  long long seed = 0;
  if (!YAML::convert<long long>::decode(YAML::Node(text), seed) || seed < 0) return std::nullopt;
  return static_cast<std::uint64_t>(seed);
}

std::optional<std::string> path_text(const std::string& text) {
  if (text.empty()) return std::nullopt;
  return text;
}

std::optional<std::string> override_text(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return std::nullopt;
  return text;
}

template <class V>
Access<StudyEntry, schema::OneOrList<V>> given(schema::OneOrList<V> StudyEntry::*member) {
  return member;
}

/// A study entry (`named`) or `defaults:`, which has the same keys but `name`.
schema::Table<StudyEntry> make_entry_table(bool named) {
  schema::Table<StudyEntry> t(
      named ? "studies[i]" : "defaults",
      named ? "One entry of `studies:` (required, non-empty; at most 256 studies once expanded). An entry is the "
              "cartesian product of its list-valued scenario x algorithm x seed x backend; a key it leaves out "
              "takes the value of `defaults:`."
            : "What every study entry starts from: the keys of a study entry but `name`.");
  t.origin("", &StudyEntry::origin);
  if (named) {
    t.origin("name", &StudyEntry::name_origin);
    t.parsed<std::optional<std::string>>(
         "name", &StudyEntry::name,
         [](const std::string& text) -> std::optional<std::optional<std::string>> {
           if (!is_valid_id(text)) return std::nullopt;
           return std::optional<std::string>(text);
         },
         [](const std::optional<std::string>& name) { return name.value_or(""); }, {})
        .type("string")
        .describe("the study id (1..48 of [A-Za-z0-9_.-], not starting with '.'), suffixed for each list")
        .default_text("the algorithm's name")
        .expected("a study name of " + std::string(kIdRule))
        .written_when([](const StudyEntry& e) { return e.name.has_value(); });
  }
  t.one_or_list<std::string>("scenario", "path", "", given(&StudyEntry::scenario), path_text,
                             [](const std::string& path) { return nlohmann::json(path); })
      .describe("scenario files, relative to the campaign file's folder; their controller is the PMA")
      .default_text(named ? "defaults.scenario" : "none: every study gives one")
      .expected("a scenario file path");
  t.one_or_list<Algorithm>("algorithm", "name", algorithm_names(), given(&StudyEntry::algorithm), algorithm_named,
                           [](const Algorithm& a) { return nlohmann::json(std::string(to_string(a))); })
      .describe("shorthand for optimizer.algorithm")
      .default_text(named ? "defaults.algorithm, else optimizer.algorithm" : "optimizer.algorithm")
      .expected("one of " + algorithm_list());
  t.one_or_list<std::uint64_t>("seed", "integer", ">= 0", given(&StudyEntry::seed), seed_of,
                               [](const std::uint64_t& seed) { return nlohmann::json(seed); })
      .describe("shorthand for optimizer.seed")
      .default_text(named ? "defaults.seed, else optimizer.seed" : "optimizer.seed")
      .expected("an integer seed >= 0");
  t.one_or_list<Backend>(
       "backend", "choice", "inproc, dds", given(&StudyEntry::backend),
       [](const std::string& text) { return parse_backend(text); },
       [](const Backend& b) { return nlohmann::json(std::string(to_string(b))); })
      .describe("inproc: the episode runs in the worker; dds: plant and controller participants (lockstep)")
      .default_text(named ? "defaults.backend, else inproc" : "inproc")
      .expected("one of inproc | dds");
  t.one_or_list<std::string>(
       "set", "string", "key=value", given(&StudyEntry::set), override_text,
       [](const std::string& text) { return nlohmann::json(text); }, /*empty_ok=*/true)
      .describe("scenario overrides key=value, as `pma simulate --set`; a study's list replaces the defaults'")
      .default_text(named ? "defaults.set, else none" : "none")
      .expected("an override key=value, e.g. controller.kp=2");
  // One entry, one way of saying it: which of algorithm and optimizer.algorithm would win is not obvious.
  const auto gives = [](const StudyEntry& e, const std::string& key) {
    return std::find(e.optimizer_keys.begin(), e.optimizer_keys.end(), key) != e.optimizer_keys.end();
  };
  t.mapping("optimizer", tuning_table(), &StudyEntry::tuning)
      .describe(named ? "the optimizer section above, its keys applied over defaults.optimizer's"
                      : "the optimizer section above, its keys applied over its defaults")
      .default_text(named ? "defaults.optimizer" : "the optimizer section's defaults")
      .keys_given([](StudyEntry& e, std::vector<std::string> keys) { e.optimizer_keys = std::move(keys); })
      .check([gives](const StudyEntry& e) { return !(e.algorithm.given() && gives(e, "algorithm")); },
             "either algorithm or optimizer.algorithm in one entry, not both", "algorithm")
      .check([gives](const StudyEntry& e) { return !(e.seed.given() && gives(e, "seed")); },
             "either seed or optimizer.seed in one entry, not both", "seed");
  return t;
}

const schema::Table<StudyEntry>& study_entry_table() {
  static const schema::Table<StudyEntry> table = make_entry_table(true);
  return table;
}

const schema::Table<StudyEntry>& defaults_entry_table() {
  static const schema::Table<StudyEntry> table = make_entry_table(false);
  return table;
}

schema::Table<CampaignFile> make_campaign_file_table() {
  schema::Table<CampaignFile> t("campaign file", "`pma optimize FILE`: a campaign of tuning studies.");
  t.mapping("campaign", campaign_section_table(), &CampaignFile::settings)
      .describe("the campaign's name and settings")
      // Absent, or without a name: the name is the file's stem, which must be an id too.
      .check(
          [](const CampaignFile& f) -> std::optional<std::string> {
            if (is_valid_id(f.settings.name)) return std::nullopt;
            return "a campaign name of " + std::string(kIdRule) + " (the file's stem '" + f.settings.name +
                   "' is not one: give campaign.name)";
          },
          "campaign.name");
  t.mapping("defaults", defaults_entry_table(), &CampaignFile::defaults).describe("what every study entry starts from");
  schema::ListOptions<CampaignFile, StudyEntry> entries;
  entries.prototype = [](const CampaignFile& f) {
    StudyEntry e;
    e.tuning = f.defaults.tuning;
    return e;
  };
  t.list("studies", study_entry_table(), &CampaignFile::studies, entries)
      .describe("the study entries")
      .required()
      .expected("a non-empty list of study entries");
  return t;
}

/// A study entry's documentation, without the optimizer section it embeds (documented on its own).
schema::TableDoc entry_doc(const schema::Table<StudyEntry>& table, const std::string& prefix) {
  schema::TableDoc d = table.doc(prefix);
  d.sections.clear();
  return d;
}

}  // namespace

const schema::Table<CampaignSettings>& campaign_settings_table() {
  static const schema::Table<CampaignSettings> table = make_campaign_settings_table();
  return table;
}

const schema::Table<CampaignFile>& campaign_file_table() {
  static const schema::Table<CampaignFile> table = make_campaign_file_table();
  return table;
}

std::vector<schema::TableDoc> tuning_parameter_docs() {
  schema::TableDoc campaign = campaign_section_table().doc("campaign.");
  return {tuning_table().doc("optimizer."), campaign, entry_doc(defaults_entry_table(), "defaults."),
          entry_doc(study_entry_table(), "studies[i].")};
}

}  // namespace pma::optimizer
