#include "optimizer/tuning/tuning_config.hpp"

#include <charconv>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "optimizer/tuning/schemas.hpp"

namespace pma::optimizer {
namespace {

std::string number_text(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::optional<double> parse_number(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!text.empty() && text.back() == sep) parts.emplace_back();
  return parts;
}

}  // namespace

TuningConfig default_tuning_config() {
  TuningConfig c;
  c.options.stop.max_evaluations = 1000;
  c.parameters = {
      {"kp", 0.01, 100.0, true}, {"ki", 0.1, 2000.0, true}, {"k_alpha", 1.0, 1e4, true}, {"k_beta", 1e-3, 10.0, true}};
  return c;
}

void read_tuning_section(ConfigMap& m, TuningConfig& config) {
  schema::Context ctx;
  tuning_table().read_all(m, config, ctx);
}

void read_tuning_config(const std::filesystem::path& file, TuningConfig& config) {
  auto source = std::make_shared<ConfigSource>();
  const YAML::Node root = load_yaml_with_overrides(file, {}, *source);
  ConfigMap top(root, "", source);
  ConfigMap m = top.map("optimizer");
  top.finish();
  read_tuning_section(m, config);
  validate(config, file.string());
}

TuningConfig tuning_from_json(const nlohmann::json& j, const std::string& label) {
  if (!j.is_object()) throw ConfigError(label + ": optimizer: expected a mapping of keys to values, got " + j.dump());
  // JSON is YAML: the section is read by the same strict reader as a file's, so a hand-edited JSON gets the same
  // checks and messages.
  auto source = std::make_shared<ConfigSource>();
  const YAML::Node root = load_yaml_text(j.dump(), label, *source);
  ConfigMap m(root, "optimizer", source);
  TuningConfig config = default_tuning_config();
  read_tuning_section(m, config);
  validate(config, label);
  return config;
}

Parameter parse_parameter_option(const std::string& text) {
  const std::string where = "--param " + text + ": ";
  const auto parts = split(text, ':');
  if (parts.size() < 3 || parts.size() > 4) {
    throw ConfigError(where + "expected NAME:MIN:MAX[:log|:linear], e.g. kp:0.01:100:log");
  }
  Parameter p;
  p.name = parts[0];
  if (!parse_pma_gain(p.name)) {
    throw ConfigError(where + "unknown parameter '" + p.name + "'; expected one of " + std::string(pma_gain_names()));
  }
  const auto lower = parse_number(parts[1]);
  const auto upper = parse_number(parts[2]);
  if (!lower) throw ConfigError(where + "MIN: expected a finite number, got '" + parts[1] + "'");
  if (!upper) throw ConfigError(where + "MAX: expected a finite number, got '" + parts[2] + "'");
  p.lower = *lower;
  p.upper = *upper;
  if (parts.size() == 4) {
    if (parts[3] == "log") {
      p.log = true;
    } else if (parts[3] != "linear" && parts[3] != "lin") {
      throw ConfigError(where + "expected the scale 'log' or 'linear', got '" + parts[3] + "'");
    }
  }
  if (!(p.lower < p.upper)) {
    throw ConfigError(where + "expected MIN < MAX, got " + number_text(p.lower) + " >= " + number_text(p.upper));
  }
  if (p.log && p.lower <= 0.0) {
    throw ConfigError(where + "a log-scaled parameter needs MIN > 0, got " + number_text(p.lower));
  }
  return p;
}

Algorithm parse_algorithm_option(const std::string& option, const std::string& text) {
  try {
    return parse_algorithm(text);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(option + " " + text + ": " + e.what());
  }
}

std::vector<PmaGain> tuned_gains(const std::vector<Parameter>& parameters, const std::string& source) {
  std::vector<PmaGain> gains;
  for (const Parameter& p : parameters) {
    const auto g = parse_pma_gain(p.name);
    if (!g) {
      throw ConfigError(source + ": unknown parameter '" + p.name + "'; expected one of " +
                        std::string(pma_gain_names()));
    }
    for (const PmaGain earlier : gains) {
      if (earlier == *g) throw ConfigError(source + ": parameter '" + p.name + "' given twice");
    }
    gains.push_back(*g);
  }
  return gains;
}

void validate(const TuningConfig& config, const std::string& source) {
  try {
    (void)SearchSpace(config.parameters);
    validate(config.options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(source + ": " + e.what());
  }
  const std::vector<PmaGain> gains = tuned_gains(config.parameters, source);
  // A box that reaches outside the law's range only adds candidates that diverge (or run the open loop): refused
  // before anything runs, rather than scored with the failure penalty.
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const Parameter& p = config.parameters[i];
    const schema::Range& allowed = pma_gain_info(gains[i]).allowed;
    if (allowed.contains(p.lower) && allowed.contains(p.upper)) continue;
    throw ConfigError(source + ": parameter '" + p.name + "': expected a search box inside " + p.name + " " +
                      allowed.text() + " (the values the PMA law allows, docs/math.md §2), got [" +
                      schema::number_text(p.lower) + ", " + schema::number_text(p.upper) + "]");
  }
}

nlohmann::json to_json(const TuningConfig& c) { return tuning_table().to_json(c); }

}  // namespace pma::optimizer
