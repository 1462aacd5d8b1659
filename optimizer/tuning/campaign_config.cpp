#include "optimizer/tuning/campaign_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "optimizer/tuning/pma_objective.hpp"
#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

namespace fs = std::filesystem;

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

/// One value of a key that takes a value or a list of values, with where it was written (for messages).
template <class T>
struct Item {
  T value;
  schema::Origin origin;
};

template <class T>
struct Choices {
  std::vector<Item<T>> items;
  bool list = false;  ///< given as a list: the study ids name the value
};

template <class V, class Convert>
Choices<std::invoke_result_t<Convert, const V&>> choices_of(const schema::OneOrList<V>& given, Convert convert) {
  Choices<std::invoke_result_t<Convert, const V&>> c;
  c.list = given.list;
  for (std::size_t i = 0; i < given.values.size(); ++i) c.items.push_back({convert(given.values[i]), given.origins[i]});
  return c;
}

template <class V>
Choices<V> choices_of(const schema::OneOrList<V>& given) {
  return choices_of(given, [](const V& v) { return v; });
}

template <class T>
Choices<T> single(T value) {
  Choices<T> c;
  c.items.push_back({std::move(value), {}});
  return c;
}

bool gives(const StudyEntry& e, const std::string& optimizer_key) {
  return std::find(e.optimizer_keys.begin(), e.optimizer_keys.end(), optimizer_key) != e.optimizer_keys.end();
}

struct ScenarioRef {
  std::string text;  ///< as written
  fs::path path;     ///< resolved against the campaign file's folder
};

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
  CampaignReader(fs::path folder, StudyEntry defaults, CampaignConfig& campaign)
      : folder_(std::move(folder)), defaults_(std::move(defaults)), campaign_(campaign) {}

  /// Merges the entry with the defaults and appends its studies, checked.
  void expand(const StudyEntry& e) {
    const StudyEntry& d = defaults_;
    const schema::OneOrList<std::string>& scenario_files = e.scenario.given() ? e.scenario : d.scenario;
    if (!scenario_files.given()) {
      schema::Origin{child(e.origin.key, "scenario"), e.origin.where}.fail(
          "a scenario file or a list of them (required, here or in defaults.scenario)");
    }
    const Choices<ScenarioRef> scenarios = choices_of(scenario_files, [&](const std::string& text) {
      fs::path p(text);
      if (p.is_relative()) p = folder_ / p;
      return ScenarioRef{text, p.lexically_normal()};
    });
    // A study's own optimizer.algorithm is more specific than an inherited defaults.algorithm (same for seed).
    const Choices<Algorithm> algorithms =
        e.algorithm.given() ? choices_of(e.algorithm)
                            : (!gives(e, "algorithm") && d.algorithm.given() ? choices_of(d.algorithm)
                                                                             : single(e.tuning.options.algorithm));
    const Choices<std::uint64_t> seeds =
        e.seed.given() ? choices_of(e.seed)
                       : (!gives(e, "seed") && d.seed.given() ? choices_of(d.seed) : single(e.tuning.options.seed));
    const Choices<Backend> backends = e.backend.given()
                                          ? choices_of(e.backend)
                                          : (d.backend.given() ? choices_of(d.backend) : single(Backend::inproc));
    const schema::OneOrList<std::string>& set = e.set.given() ? e.set : d.set;

    // Counted before anything is loaded: a long list fails at once, not after fitting every model.
    const double count = static_cast<double>(scenarios.items.size()) * static_cast<double>(algorithms.items.size()) *
                         static_cast<double>(seeds.items.size()) * static_cast<double>(backends.items.size());
    if (static_cast<double>(campaign_.studies.size()) + count > static_cast<double>(kMaxStudies)) {
      e.origin.fail("at most " + std::to_string(kMaxStudies) + " studies in a campaign, but this entry adds " +
                    std::to_string(static_cast<long long>(count)) + " to the " +
                    std::to_string(campaign_.studies.size()) + " before it");
    }

    for (const Item<ScenarioRef>& sc : scenarios.items) {
      const Scenario& scenario = load(sc, set);
      for (const Item<Algorithm>& algorithm : algorithms.items) {
        for (const Item<std::uint64_t>& seed : seeds.items) {
          for (const Item<Backend>& backend : backends.items) {
            StudyConfig study;
            const std::string algorithm_name(to_string(algorithm.value));
            study.id = e.name ? *e.name : algorithm_name;
            if (algorithms.list && e.name) study.id += "-" + algorithm_name;
            if (scenarios.list) study.id += "-" + scenario.name;
            if (seeds.list) study.id += "-s" + std::to_string(seed.value);
            if (backends.list) study.id += "-" + std::string(to_string(backend.value));
            add_id(e, study.id);

            study.scenario_file = sc.value.path.string();
            study.scenario = scenario;
            study.tuning = e.tuning;
            study.tuning.options.algorithm = algorithm.value;
            study.tuning.options.seed = seed.value;
            study.backend = backend.value;
            validate(study.tuning, e.origin.where + ": " + child(e.origin.key, "optimizer"));
            check_tunable(study.scenario, study.tuning, study.id,
                          [&](const std::string& expected) { sc.origin.fail(expected); });
            campaign_.studies.push_back(std::move(study));
          }
        }
      }
    }
  }

 private:
  const Scenario& load(const Item<ScenarioRef>& sc, const schema::OneOrList<std::string>& set) {
    std::error_code ec;
    if (!fs::is_regular_file(sc.value.path, ec)) {
      sc.origin.fail("an existing scenario file (looked for " + sc.value.path.string() + ")");
    }
    try {
      return scenarios_.load(sc.value.path, set.values);
    } catch (const ConfigError& error) {
      const std::string what = error.what();
      if (set.given() && what.rfind("--set ", 0) == 0) {
        set.origin.fail("overrides that scenario " + sc.value.text + " accepts (" + what + ")");
      }
      sc.origin.fail("a valid scenario file (" + what + ")");
    }
  }

  /// Reported at the entry's name, or at the entry when the id is the algorithm's name.
  void add_id(const StudyEntry& e, const std::string& id) {
    if (!is_valid_id(id)) {
      e.name_origin.fail("study ids of " + std::string(kIdRule) + " (shorten the name), got '" + id + "'");
    }
    const auto [it, fresh] = owners_.emplace(id, e.origin.key);
    if (!fresh) {
      e.name_origin.fail("unique study ids, but '" + id + "' is already the id of a study of " + it->second +
                         (it->second == e.origin.key ? " (this entry)" : ""));
    }
  }

  fs::path folder_;
  StudyEntry defaults_;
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
  CampaignFile written;
  written.settings.name = file.stem().string();
  schema::Context ctx;
  campaign_file_table().read_all(top, written, ctx);

  CampaignConfig campaign;
  campaign.file = file;
  campaign.settings = written.settings;
  CampaignReader reader(file.parent_path(), written.defaults, campaign);
  for (const StudyEntry& e : written.studies) reader.expand(e);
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
