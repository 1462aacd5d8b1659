#pragma once
/// @file
/// Strict, typed reading of YAML configuration: every key is looked up by name, every value is checked for type
/// and range, and any key left unread is an error, so a typo never silently falls back to a default.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "config/config_error.hpp"

namespace pma {

/// Where configuration values come from: a file, plus `--set key=value` overrides applied on top of it.
struct ConfigSource {
  std::string file;                              ///< as given by the user, for messages
  std::map<std::string, std::string> overrides;  ///< dotted key -> the "--set key=value" text
  /// "file:line" for a node from the file, or "--set k=v" when key (or a parent of it) was overridden.
  [[nodiscard]] std::string locate(const std::string& key, const YAML::Node& node) const;
};

/// The most a YAML text may hold, so that a hostile or broken file fails fast with a clear error instead of taking
/// unbounded time and memory: its bytes, and its nodes (every value, list and mapping; an alias counts as the nodes
/// it names, so nested aliases cannot multiply the work of reading).
inline constexpr std::size_t kMaxYamlBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxYamlNodes = 100000;

/// Loads a YAML file; throws ConfigError naming the file (missing, not a file, larger than kMaxYamlBytes, not UTF-8
/// text, not valid YAML with its line, more than kMaxYamlNodes nodes with the key of the list or mapping where the
/// limit was passed, an alias inside the node it names).
YAML::Node load_yaml_file(const std::filesystem::path& file);

/// Loads a YAML file and applies `key=value` overrides (dotted keys, numeric segments index lists; the value is
/// parsed as YAML, so `--set controller.kp=2` and `--set xi0=[0,0]` both work). Throws ConfigError naming the
/// file or the override.
YAML::Node load_yaml_with_overrides(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                                    ConfigSource& source);

/// Parses YAML text (e.g. a resolved scenario received over DDS); `label` names it in messages.
YAML::Node load_yaml_text(const std::string& text, const std::string& label, ConfigSource& source);

/// A YAML mapping read key by key. Call finish() once every key has been read: unknown keys are then reported.
class ConfigMap {
 public:
  /// Throws ConfigError unless node is a mapping. `path` is the dotted key of this map ("" for the root).
  ConfigMap(YAML::Node node, std::string path, std::shared_ptr<const ConfigSource> source);

  [[nodiscard]] bool has(std::string_view key) const;
  /// Declares an optional key the caller handled by its absence, so finish() lists it as allowed.
  void allow(std::string_view key) { read_.emplace(key); }
  [[nodiscard]] const std::string& path() const { return path_; }

  double number(std::string_view key, std::optional<double> fallback = std::nullopt);
  std::int64_t integer(std::string_view key, std::optional<std::int64_t> fallback = std::nullopt);
  bool boolean(std::string_view key, std::optional<bool> fallback = std::nullopt);
  std::string string(std::string_view key, std::optional<std::string> fallback = std::nullopt);
  /// One of `allowed`.
  std::string choice(std::string_view key, const std::vector<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt);
  /// A list of numbers; `size` (if given) is the required length.
  Eigen::VectorXd vector(std::string_view key, std::optional<std::size_t> size = std::nullopt);
  std::optional<Eigen::VectorXd> optional_vector(std::string_view key, std::optional<std::size_t> size = std::nullopt);
  /// A list of rows, each a list of numbers: rows x cols (when given).
  Eigen::MatrixXd matrix(std::string_view key, std::optional<std::size_t> rows, std::optional<std::size_t> cols);
  std::vector<std::int64_t> integer_list(std::string_view key);
  /// A key given as one scalar or as a list of scalars: their texts, where each was written ("file:line"), and
  /// whether a list was written; nullopt when absent. Anything else fails with "<expected> or a [non-empty] list of
  /// them", a list entry that is no scalar with fail_entry(key, i, expected).
  struct Scalars {
    std::vector<std::string> texts;
    std::vector<std::string> wheres;
    bool list = false;
  };
  std::optional<Scalars> scalars(std::string_view key, std::string_view expected, bool non_empty);
  /// A path, relative paths taken from the configuration file's folder.
  std::filesystem::path file_path(std::string_view key);

  ConfigMap map(std::string_view key);
  std::optional<ConfigMap> optional_map(std::string_view key);
  /// A list of mappings (an absent key is an empty list).
  std::vector<ConfigMap> map_list(std::string_view key);

  /// Throws ConfigError for the first key of this map that nothing read, listing the keys that are allowed.
  void finish() const;

  /// Throws ConfigError "<where>: <path.key>: expected <expected>[, got <got>]".
  [[noreturn]] void fail(std::string_view key, std::string_view expected) const;
  /// The same for entry `index` of the list at key: "<where>: <path.key>.<index>: expected <expected>, got ...".
  [[noreturn]] void fail_entry(std::string_view key, std::size_t index, std::string_view expected) const;
  /// Where key was written ("file:line", or the "--set k=v" that gave it); where this mapping is when key is empty
  /// or absent. For a check made once reading is done, e.g. that a file a key names exists.
  [[nodiscard]] std::string where(std::string_view key = {}) const;
  /// The keys this mapping gives, in the file's order.
  [[nodiscard]] std::vector<std::string> keys() const;
  /// Checks a condition on an already-read value of key.
  void require(bool ok, std::string_view key, std::string_view expected) const {
    if (!ok) fail(key, expected);
  }

 private:
  YAML::Node node_at(std::string_view key);
  [[nodiscard]] std::string full_key(std::string_view key) const;
  [[nodiscard]] std::string describe(const YAML::Node& node) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const ConfigSource> source_;
  std::set<std::string, std::less<>> read_;
};

}  // namespace pma
