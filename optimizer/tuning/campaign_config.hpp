#pragma once
/// @file
/// A tuning campaign: a set of studies, each tuning the PMA gains of one scenario with one algorithm, seed, bounds
/// and evaluation backend, run by `pma optimize campaign.yaml`. Read and validated in one place, strictly: every
/// problem is one ConfigError "<file>:<line>: <dotted key>: expected ..." (unknown keys included), found before
/// anything runs. Only parsing, expansion and validation: no optimisation, no output.
///
/// The YAML file, by example (every key but `studies` optional; the defaults shown where there is one):
///
///     campaign:
///       name: paper_tuning          # default: the file's stem; 1..48 of [A-Za-z0-9_.-], not starting with '.'
///       workers: -1                 # local `pma worker` processes: -1 one per hardware core, 0 none (external
///                                   #   workers only), at most 256
///       concurrent_studies: 0       # studies running at once; 0: all
///       request_timeout: 30         # [s] > 0: an evaluation unanswered this long is re-sent to another worker
///       worker_timeout: 3           # [s] > 0: a worker silent this long is gone
///       capacity: 2                 # requests in flight per worker, 1..16
///     defaults:                     # any study key except `name`; every study starts from these
///       scenario: ../03_pma_reference_1.yaml
///       backend: inproc
///       optimizer: {max_evaluations: 300}
///     studies:                      # required, a non-empty list; at most 256 studies once expanded
///       - name: sbplx               # default: the algorithm's name (to_string(Algorithm), e.g. LN_SBPLX)
///         scenario: ../03_pma_reference_1.yaml   # a path or a list; relative to this file's folder
///         algorithm: LN_SBPLX       # a name or a list: shorthand for optimizer.algorithm
///         seed: 1                   # an integer >= 0 or a list: shorthand for optimizer.seed
///         backend: inproc           # inproc | dds | a list of them
///         set: ["controller.kp=2"]  # scenario overrides, as `pma simulate --set` (a string or a list)
///         optimizer: {...}          # the `optimizer:` section of tuning_config.hpp, applied over defaults.optimizer
///
/// Expansion: an entry is the cartesian product of its list-valued scenario x algorithm x seed x backend (in that
/// nesting order, backend innermost). Its study ids: the name, then `-<algorithm>` when algorithm is a list (unless
/// the name is absent: the algorithm is then the name), `-<scenario name>` when scenario is a list, `-s<seed>` when
/// seed is a list, `-<backend>` when backend is a list; e.g. `name: ms, seed: [1, 2], backend: [inproc, dds]` gives
/// ms-s1-inproc, ms-s1-dds, ms-s2-inproc, ms-s2-dds. Ids are unique across the campaign, 1..48 characters.
///
/// Precedence, key by key: a study's key replaces the default's (`set` included), except `optimizer`, whose keys
/// apply over the defaults' (so `parameters` given by a study replaces the defaults' list). The tuning of a study is
/// default_tuning_config() (1000 evaluations, the four log-scaled gains), then defaults.optimizer, then
/// defaults.algorithm / seed, then the study's optimizer, then its algorithm / seed. A mapping that gives both
/// `algorithm` and `optimizer.algorithm` (or `seed` and `optimizer.seed`) is an error; a study's
/// `optimizer.algorithm` takes precedence over an inherited `defaults.algorithm`.
///
/// Validation beyond types and ranges: the scenario files exist and load (with the study's `set`), their controller
/// is the PMA, the bounds are valid (MIN < MAX, log-scaled MIN > 0, known gains, each once).

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "optimizer/tuning/tuning_config.hpp"
#include "scenario/scenario.hpp"

namespace pma::optimizer {

enum class Backend {
  inproc,  ///< the episode runs in the worker's process (pma::episode)
  dds,     ///< the episode runs as plant and controller participants over DDS (lockstep)
};

/// "inproc", "dds".
std::string_view to_string(Backend backend);
std::optional<Backend> parse_backend(std::string_view name);

/// At most this many studies in a campaign, after expansion.
inline constexpr std::size_t kMaxStudies = 256;
/// At most this many characters in a study id or a campaign name (the IDL's keys hold 64).
inline constexpr std::size_t kMaxIdLength = 48;

/// The rule of is_valid_id, for messages.
inline constexpr std::string_view kIdRule = "1..48 characters of [A-Za-z0-9_.-], not starting with '.'";

/// True for 1..kMaxIdLength characters of [A-Za-z0-9_.-] not starting with '.' (an id names an output folder).
bool is_valid_id(std::string_view id);

struct StudyConfig {
  std::string id;             ///< unique in the campaign (is_valid_id)
  std::string scenario_file;  ///< the path as resolved (relative paths are taken from the campaign file's folder)
  Scenario scenario;          ///< loaded, with the study's `set` overrides applied
  TuningConfig tuning;        ///< algorithm, seed, budget, bounds, solver options
  Backend backend = Backend::inproc;
};

struct CampaignSettings {
  std::string name;               ///< default: the file's stem (is_valid_id)
  int workers = -1;               ///< local `pma worker` processes to start; -1: one per hardware core; 0: none
  int concurrent_studies = 0;     ///< studies running at once; 0: all
  double request_timeout_s = 30;  ///< an evaluation unanswered this long is re-sent to another worker (> 0)
  double worker_timeout_s = 3;    ///< a worker silent this long is gone (> 0)
  int capacity = 2;               ///< requests in flight per worker (1..16)
};

struct CampaignConfig {
  /// Where it was read from (for messages). From JSON: the JSON's "file" (the original campaign file, "" if none).
  std::filesystem::path file;
  CampaignSettings settings;
  std::vector<StudyConfig> studies;  ///< expanded, in file order
};

/// True when the YAML file's top level is a mapping with a `studies` key (a campaign), false for anything else
/// (e.g. a scenario). Throws ConfigError when the file cannot be read or parsed.
bool is_campaign_file(const std::filesystem::path& file);

/// Reads, expands and validates a campaign (the schema above). Throws ConfigError
/// "<file>:<line>: <key>: expected ..." for the first problem.
CampaignConfig read_campaign_config(const std::filesystem::path& file);

/// {"id", "scenario_file", "scenario": scenario_to_json(scenario), "backend": "inproc"|"dds",
///  "optimizer": to_json(tuning)}.
nlohmann::json to_json(const StudyConfig& study);
/// The inverse of to_json(StudyConfig), validated as strictly as a file (unknown keys, types, the PMA check);
/// to_json(study_from_json(j)) == j for every j that to_json wrote. `label` names the source in messages.
StudyConfig study_from_json(const nlohmann::json& j, const std::string& label);

/// {"name", "settings": {workers, concurrent_studies, request_timeout, worker_timeout, capacity},
///  "studies": [to_json(study), ...], "file"}.
nlohmann::json to_json(const CampaignConfig& campaign);
/// The inverse of to_json(CampaignConfig) (e.g. for --resume), validated (ids unique, at most kMaxStudies).
CampaignConfig campaign_from_json(const nlohmann::json& j, const std::string& label);

}  // namespace pma::optimizer
