#include "optimizer/tuning/campaign_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kIdRule = "1..48 characters of [A-Za-z0-9_.-], not starting with '.'";

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  return "a mapping";
}

/// The ConfigMap::fail message for a node ConfigMap cannot name (a list entry, a whole study entry).
[[noreturn]] void fail_at(const ConfigSource& source, const std::string& key, const YAML::Node& node,
                          std::string_view expected, bool show_got = true) {
  std::string message = source.locate(key, node) + ": " + key + ": expected " + std::string(expected);
  if (show_got && node.IsDefined()) message += ", got " + describe(node);
  throw ConfigError(message);
}

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

/// One value of a key that takes a value or a list of values, with the key and node it came from (for messages).
template <class T>
struct Item {
  T value;
  std::string key;
  YAML::Node node;
};

template <class T>
struct Choices {
  std::vector<Item<T>> items;
  bool list = false;  ///< given as a list: the study ids name the value
};

template <class T>
Choices<T> single(T value, std::string key, YAML::Node node) {
  Choices<T> c;
  c.items.push_back({std::move(value), std::move(key), std::move(node)});
  return c;
}

/// Reads `key` of the mapping `node` (read through `m`) as one scalar or a non-empty list of scalars, each parsed by
/// parse(scalar node, dotted key) -> T. Absent: nullopt.
template <class T, class Parse>
std::optional<Choices<T>> read_choices(ConfigMap& m, const YAML::Node& node, const ConfigSource& source,
                                       std::string_view key, std::string_view expected, Parse parse) {
  m.allow(key);
  const YAML::Node v = node[std::string(key)];
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  const std::string full = child(m.path(), key);
  Choices<T> c;
  if (v.IsScalar()) {
    c.items.push_back({parse(v, full), full, v});
    return c;
  }
  if (!v.IsSequence() || v.size() == 0)
    fail_at(source, full, v, std::string(expected) + " or a non-empty list of them");
  c.list = true;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string k = full + "." + std::to_string(i);
    if (!v[i].IsScalar()) fail_at(source, k, v[i], expected);
    c.items.push_back({parse(v[i], k), k, v[i]});
  }
  return c;
}

struct ScenarioRef {
  std::string text;  ///< as written
  fs::path path;     ///< resolved against the campaign file's folder
};

/// A study entry (or `defaults`) as written: the keys it gives, not yet merged with the defaults nor expanded.
struct Entry {
  std::string path;  ///< "defaults" or "studies.<i>"
  YAML::Node node;
  std::optional<Item<std::string>> name;
  std::optional<Choices<ScenarioRef>> scenario;
  std::optional<Choices<Algorithm>> algorithm;
  std::optional<Choices<std::uint64_t>> seed;
  std::optional<Choices<Backend>> backend;
  std::optional<Item<std::vector<std::string>>> set;
  TuningConfig tuning;  ///< the base it was read over, then this entry's `optimizer:` keys
  bool optimizer_gives_algorithm = false;
  bool optimizer_gives_seed = false;
};

std::optional<Item<std::vector<std::string>>> read_set(ConfigMap& m, const YAML::Node& node,
                                                       const ConfigSource& source) {
  m.allow("set");
  const YAML::Node v = node["set"];
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  const std::string key = child(m.path(), "set");
  constexpr std::string_view expected = "scenario overrides key=value (a string or a list of them)";
  Item<std::vector<std::string>> item{{}, key, v};
  const auto add = [&](const YAML::Node& n, const std::string& k) {
    if (!n.IsScalar()) fail_at(source, k, n, expected);
    const std::string text = n.Scalar();
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) fail_at(source, k, n, "an override key=value, e.g. controller.kp=2");
    item.value.push_back(text);
  };
  if (v.IsScalar()) {
    add(v, key);
  } else if (v.IsSequence()) {
    for (std::size_t i = 0; i < v.size(); ++i) add(v[i], key + "." + std::to_string(i));
  } else {
    fail_at(source, key, v, expected);
  }
  return item;
}

Entry read_entry(ConfigMap& m, const YAML::Node& node, const ConfigSource& source, TuningConfig base,
                 bool name_allowed) {
  Entry e;
  e.path = m.path();
  e.node = node;
  e.tuning = std::move(base);
  if (name_allowed) {
    m.allow("name");
    if (m.has("name")) {
      e.name = Item<std::string>{m.string("name"), child(e.path, "name"), node["name"]};
      m.require(is_valid_id(e.name->value), "name", "a study name of " + std::string(kIdRule));
    }
  }

  const fs::path folder = fs::path(source.file).parent_path();
  e.scenario = read_choices<ScenarioRef>(m, node, source, "scenario", "a scenario file path",
                                         [&](const YAML::Node& n, const std::string& key) {
                                           const std::string text = n.Scalar();
                                           if (text.empty()) fail_at(source, key, n, "a scenario file path");
                                           fs::path p(text);
                                           if (p.is_relative()) p = folder / p;
                                           return ScenarioRef{text, p.lexically_normal()};
                                         });
  e.algorithm = read_choices<Algorithm>(m, node, source, "algorithm", "an algorithm name",
                                        [&](const YAML::Node& n, const std::string& key) {
                                          try {
                                            return parse_algorithm(n.Scalar());
                                          } catch (const std::invalid_argument&) {
                                            fail_at(source, key, n, "one of " + algorithm_list());
                                          }
                                        });
  e.seed = read_choices<std::uint64_t>(m, node, source, "seed", "an integer seed >= 0",
                                       [&](const YAML::Node& n, const std::string& key) {
                                         long long seed = 0;
                                         if (!YAML::convert<long long>::decode(n, seed) || seed < 0)
                                           fail_at(source, key, n, "an integer seed >= 0");
                                         return static_cast<std::uint64_t>(seed);
                                       });
  e.backend = read_choices<Backend>(m, node, source, "backend", "a backend (inproc | dds)",
                                    [&](const YAML::Node& n, const std::string& key) {
                                      const auto b = parse_backend(n.Scalar());
                                      if (!b) fail_at(source, key, n, "one of inproc | dds");
                                      return *b;
                                    });
  e.set = read_set(m, node, source);

  if (auto opt = m.optional_map("optimizer")) {
    e.optimizer_gives_algorithm = opt->has("algorithm");
    e.optimizer_gives_seed = opt->has("seed");
    // One entry, one way of saying it: which of the two would win is not obvious to the reader.
    if (e.algorithm && e.optimizer_gives_algorithm) {
      m.fail("algorithm", "either algorithm or optimizer.algorithm in one entry, not both");
    }
    if (e.seed && e.optimizer_gives_seed) m.fail("seed", "either seed or optimizer.seed in one entry, not both");
    read_tuning_section(*opt, e.tuning);
  }
  m.finish();
  return e;
}

void read_settings(ConfigMap& m, CampaignSettings& s) {
  schema::Context ctx;
  campaign_settings_table().read_all(m, s, ctx);
}

/// Throws ConfigError "<where>: expected ..." unless the scenario's controller is the PMA with the tuned gains.
void check_tunable(const Scenario& scenario, const TuningConfig& tuning, const std::string& study,
                   const std::function<void(const std::string&)>& fail) {
  const std::vector<PmaGain> gains = tuned_gains(tuning.parameters, "study '" + study + "'");
  try {
    (void)PmaTuningObjective(scenario, gains);
  } catch (const std::invalid_argument& e) {
    fail("a scenario whose controller is the PMA, for study '" + study + "' (" + e.what() + ")");
  }
}

/// Loads each scenario of a campaign once per `set` (GMR plants are fitted at load time).
class ScenarioCache {
 public:
  const Scenario& load(const fs::path& path, const std::vector<std::string>& overrides) {
    std::string key = path.string();
    for (const auto& o : overrides) key += '\n' + o;
    auto it = loaded_.find(key);
    if (it == loaded_.end()) it = loaded_.emplace(key, load_scenario(path, overrides)).first;
    return it->second;
  }

 private:
  std::map<std::string, Scenario> loaded_;
};

class CampaignReader {
 public:
  CampaignReader(const ConfigSource& source, std::optional<Entry> defaults, CampaignConfig& campaign)
      : source_(source), defaults_(std::move(defaults)), campaign_(campaign) {}

  /// Merges the entry with the defaults and appends its studies, checked.
  void expand(const Entry& e) {
    const Entry* d = defaults_ ? &*defaults_ : nullptr;
    const Choices<ScenarioRef>* scenarios = e.scenario ? &*e.scenario : (d && d->scenario ? &*d->scenario : nullptr);
    if (scenarios == nullptr) {
      fail_at(source_, child(e.path, "scenario"), e.node,
              "a scenario file or a list of them (required, here or in defaults.scenario)", false);
    }
    // A study's own optimizer.algorithm is more specific than an inherited defaults.algorithm (same for seed).
    const Choices<Algorithm> algorithms =
        e.algorithm ? *e.algorithm
                    : (!e.optimizer_gives_algorithm && d && d->algorithm
                           ? *d->algorithm
                           : single(e.tuning.options.algorithm, child(e.path, "optimizer.algorithm"), e.node));
    const Choices<std::uint64_t> seeds =
        e.seed ? *e.seed
               : (!e.optimizer_gives_seed && d && d->seed
                      ? *d->seed
                      : single(e.tuning.options.seed, child(e.path, "optimizer.seed"), e.node));
    const Choices<Backend> backends =
        e.backend ? *e.backend
                  : (d && d->backend ? *d->backend : single(Backend::inproc, child(e.path, "backend"), e.node));
    const std::optional<Item<std::vector<std::string>>>& set = e.set ? e.set : (d ? d->set : e.set);

    // Counted before anything is loaded: a long list fails at once, not after fitting every model.
    const double count = static_cast<double>(scenarios->items.size()) * static_cast<double>(algorithms.items.size()) *
                         static_cast<double>(seeds.items.size()) * static_cast<double>(backends.items.size());
    if (static_cast<double>(campaign_.studies.size()) + count > static_cast<double>(kMaxStudies)) {
      fail_at(source_, e.path, e.node,
              "at most " + std::to_string(kMaxStudies) + " studies in a campaign, but this entry adds " +
                  std::to_string(static_cast<long long>(count)) + " to the " +
                  std::to_string(campaign_.studies.size()) + " before it",
              false);
    }

    for (const Item<ScenarioRef>& sc : scenarios->items) {
      const Scenario& scenario = load(sc, set);
      for (const Item<Algorithm>& algorithm : algorithms.items) {
        for (const Item<std::uint64_t>& seed : seeds.items) {
          for (const Item<Backend>& backend : backends.items) {
            StudyConfig study;
            const std::string algorithm_name(to_string(algorithm.value));
            study.id = e.name ? e.name->value : algorithm_name;
            if (algorithms.list && e.name) study.id += "-" + algorithm_name;
            if (scenarios->list) study.id += "-" + scenario.name;
            if (seeds.list) study.id += "-s" + std::to_string(seed.value);
            if (backends.list) study.id += "-" + std::string(to_string(backend.value));
            add_id(e, study.id);

            study.scenario_file = sc.value.path.string();
            study.scenario = scenario;
            study.tuning = e.tuning;
            study.tuning.options.algorithm = algorithm.value;
            study.tuning.options.seed = seed.value;
            study.backend = backend.value;
            validate(study.tuning, source_.locate(e.path, e.node) + ": " + child(e.path, "optimizer"));
            check_tunable(study.scenario, study.tuning, study.id,
                          [&](const std::string& expected) { fail_at(source_, sc.key, sc.node, expected); });
            campaign_.studies.push_back(std::move(study));
          }
        }
      }
    }
  }

 private:
  const Scenario& load(const Item<ScenarioRef>& sc, const std::optional<Item<std::vector<std::string>>>& set) {
    std::error_code ec;
    if (!fs::is_regular_file(sc.value.path, ec)) {
      fail_at(source_, sc.key, sc.node, "an existing scenario file (looked for " + sc.value.path.string() + ")");
    }
    try {
      return scenarios_.load(sc.value.path, set ? set->value : std::vector<std::string>{});
    } catch (const ConfigError& error) {
      const std::string what = error.what();
      if (set && what.rfind("--set ", 0) == 0) {
        fail_at(source_, set->key, set->node, "overrides that scenario " + sc.value.text + " accepts (" + what + ")");
      }
      fail_at(source_, sc.key, sc.node, "a valid scenario file (" + what + ")");
    }
  }

  void add_id(const Entry& e, const std::string& id) {
    const std::string key = e.name ? e.name->key : e.path;
    const YAML::Node& node = e.name ? e.name->node : e.node;
    if (!is_valid_id(id)) {
      fail_at(source_, key, node, "study ids of " + std::string(kIdRule) + " (shorten the name), got '" + id + "'",
              false);
    }
    const auto [it, fresh] = owners_.emplace(id, e.path);
    if (!fresh) {
      fail_at(source_, key, node,
              "unique study ids, but '" + id + "' is already the id of a study of " + it->second +
                  (it->second == e.path ? " (this entry)" : ""),
              false);
    }
  }

  const ConfigSource& source_;
  std::optional<Entry> defaults_;
  CampaignConfig& campaign_;
  ScenarioCache scenarios_;
  std::map<std::string, std::string> owners_;  ///< study id -> the entry that made it
};

nlohmann::json settings_json(const CampaignSettings& s) { return campaign_settings_table().to_json(s); }

/// A JSON object's keys other than `nested` as a strict ConfigMap (JSON is YAML), so a hand-edited JSON gets the
/// same checks and messages as a file; the nested values are read from the JSON by their own readers.
ConfigMap json_head(const nlohmann::json& j, const std::vector<std::string>& nested, const std::string& label,
                    const std::string& what) {
  if (!j.is_object()) throw ConfigError(label + ": expected " + what + " (a JSON object), got " + j.type_name());
  nlohmann::json head = j;
  for (const auto& key : nested) head.erase(key);
  auto source = std::make_shared<ConfigSource>();
  const YAML::Node root = load_yaml_text(head.dump(), label, *source);
  ConfigMap m(root, "", source);
  for (const auto& key : nested) m.allow(key);
  return m;
}

}  // namespace

std::string_view to_string(Backend backend) {
  switch (backend) {
    case Backend::inproc: return "inproc";
    case Backend::dds: return "dds";
  }
  return "?";
}

std::optional<Backend> parse_backend(std::string_view name) {
  for (const Backend b : {Backend::inproc, Backend::dds}) {
    if (name == to_string(b)) return b;
  }
  return std::nullopt;
}

bool is_valid_id(std::string_view id) {
  constexpr std::string_view allowed = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-";
  return !id.empty() && id.size() <= kMaxIdLength && id.front() != '.' &&
         id.find_first_not_of(allowed) == std::string_view::npos;
}

bool is_campaign_file(const fs::path& file) {
  const YAML::Node root = load_yaml_file(file);
  return root.IsMap() && root["studies"].IsDefined();
}

CampaignConfig read_campaign_config(const fs::path& file) {
  auto source = std::make_shared<ConfigSource>();
  const YAML::Node root = load_yaml_with_overrides(file, {}, *source);
  ConfigMap top(root, "", source);
  CampaignConfig campaign;
  campaign.file = file;

  CampaignSettings& settings = campaign.settings;
  const std::string stem = file.stem().string();
  if (auto c = top.optional_map("campaign")) {
    settings.name = c->string("name", stem);
    c->require(is_valid_id(settings.name), "name", "a campaign name of " + std::string(kIdRule));
    read_settings(*c, settings);
  } else {
    settings.name = stem;
  }
  if (!is_valid_id(settings.name)) {
    throw ConfigError(file.string() + ": campaign.name: expected a campaign name of " + std::string(kIdRule) +
                      " (the file's stem '" + stem + "' is not one: give campaign.name)");
  }

  std::optional<Entry> defaults;
  if (auto d = top.optional_map("defaults")) {
    defaults = read_entry(*d, root["defaults"], *source, default_tuning_config(), /*name_allowed=*/false);
  }
  const TuningConfig base = defaults ? defaults->tuning : default_tuning_config();

  if (!top.has("studies")) top.fail("studies", "a non-empty list of study entries (required)");
  std::vector<ConfigMap> entries = top.map_list("studies");
  if (entries.empty()) top.fail("studies", "a non-empty list of study entries");
  top.finish();

  CampaignReader reader(*source, std::move(defaults), campaign);
  const YAML::Node list = root["studies"];
  for (std::size_t i = 0; i < entries.size(); ++i) {
    reader.expand(read_entry(entries[i], list[i], *source, base, /*name_allowed=*/true));
  }
  return campaign;
}

nlohmann::json to_json(const StudyConfig& s) {
  return {{"id", s.id},
          {"scenario_file", s.scenario_file},
          {"scenario", scenario_to_json(s.scenario)},
          {"backend", std::string(to_string(s.backend))},
          {"optimizer", to_json(s.tuning)}};
}

StudyConfig study_from_json(const nlohmann::json& j, const std::string& label) {
  ConfigMap m = json_head(j, {"scenario", "optimizer"}, label, "a study");
  StudyConfig s;
  s.id = m.string("id");
  m.require(is_valid_id(s.id), "id", "a study id of " + std::string(kIdRule));
  s.scenario_file = m.string("scenario_file");
  s.backend = *parse_backend(
      m.choice("backend", {std::string(to_string(Backend::inproc)), std::string(to_string(Backend::dds))}));
  m.finish();

  const auto scenario = j.find("scenario");
  if (scenario == j.end() || !scenario->is_object()) {
    throw ConfigError(label + ": scenario: expected the resolved scenario (a JSON object)");
  }
  s.scenario = load_scenario_text(scenario->dump(), label + " scenario");
  s.scenario.file = s.scenario_file;
  const auto optimizer = j.find("optimizer");
  if (optimizer == j.end()) throw ConfigError(label + ": optimizer: expected the resolved tuning (a JSON object)");
  s.tuning = tuning_from_json(*optimizer, label);
  check_tunable(s.scenario, s.tuning, s.id,
                [&](const std::string& expected) { throw ConfigError(label + ": scenario: expected " + expected); });
  return s;
}

nlohmann::json to_json(const CampaignConfig& c) {
  nlohmann::json studies = nlohmann::json::array();
  for (const StudyConfig& s : c.studies) studies.push_back(to_json(s));
  return {{"name", c.settings.name},
          {"settings", settings_json(c.settings)},
          {"studies", studies},
          {"file", c.file.string()}};
}

CampaignConfig campaign_from_json(const nlohmann::json& j, const std::string& label) {
  ConfigMap top = json_head(j, {"studies"}, label, "a campaign");
  CampaignConfig c;
  c.settings.name = top.string("name");
  top.require(is_valid_id(c.settings.name), "name", "a campaign name of " + std::string(kIdRule));
  c.file = top.string("file", "");
  ConfigMap settings = top.map("settings");
  read_settings(settings, c.settings);
  top.finish();

  const auto studies = j.find("studies");
  if (studies == j.end() || !studies->is_array() || studies->empty() || studies->size() > kMaxStudies) {
    throw ConfigError(label + ": studies: expected a list of 1.." + std::to_string(kMaxStudies) + " studies");
  }
  std::map<std::string, std::size_t> index_of;
  for (std::size_t i = 0; i < studies->size(); ++i) {
    const std::string key = "studies." + std::to_string(i);
    StudyConfig s = study_from_json((*studies)[i], label + " " + key);
    const auto [it, fresh] = index_of.emplace(s.id, i);
    if (!fresh) {
      throw ConfigError(label + ": " + key + ".id: expected a unique study id, got '" + s.id + "' (also studies." +
                        std::to_string(it->second) + ")");
    }
    c.studies.push_back(std::move(s));
  }
  return c;
}

}  // namespace pma::optimizer
