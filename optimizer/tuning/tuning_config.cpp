#include "optimizer/tuning/tuning_config.hpp"

#include <charconv>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"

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

Algorithm read_algorithm(ConfigMap& m, const std::string& key, Algorithm fallback) {
  if (!m.has(key)) {
    m.allow(key);
    return fallback;
  }
  const std::string text = m.string(key);
  try {
    return parse_algorithm(text);
  } catch (const std::invalid_argument&) {
    m.fail(key, "one of " + algorithm_list());
  }
}

std::int64_t read_count(ConfigMap& m, const std::string& key, std::int64_t fallback, std::int64_t minimum) {
  const std::int64_t v = m.integer(key, fallback);
  m.require(v >= minimum, key, "an integer >= " + std::to_string(minimum));
  return v;
}

double read_nonnegative(ConfigMap& m, const std::string& key, double fallback) {
  const double v = m.number(key, fallback);
  m.require(v >= 0.0, key, "a number >= 0");
  return v;
}

void read_bfo(ConfigMap& m, BfoOptions& b) {
  b.initial_step = m.number("initial_step", b.initial_step);
  m.require(b.initial_step > 0.0 && b.initial_step <= 1.0, "initial_step", "a number in (0, 1]");
  b.expand = m.number("expand", b.expand);
  m.require(b.expand > 1.0, "expand", "a number > 1");
  b.shrink = m.number("shrink", b.shrink);
  m.require(b.shrink > 0.0 && b.shrink < 1.0, "shrink", "a number in (0, 1)");
  b.max_step = m.number("max_step", b.max_step);
  m.require(b.max_step > 0.0 && b.max_step <= 1.0, "max_step", "a number in (0, 1]");
  b.inertia = static_cast<std::size_t>(read_count(m, "inertia", static_cast<std::int64_t>(b.inertia), 0));
  b.stall_bases = static_cast<int>(read_count(m, "stall_bases", b.stall_bases, 1));
  m.finish();
}

void read_multistart(ConfigMap& m, MultistartOptions& o) {
  o.starts = static_cast<std::size_t>(read_count(m, "starts", static_cast<std::int64_t>(o.starts), 1));
  o.samples = static_cast<std::size_t>(read_count(m, "samples", static_cast<std::int64_t>(o.samples), 0));
  o.min_distance = m.number("min_distance", o.min_distance);
  m.require(o.min_distance >= 0.0 && o.min_distance < 1.0, "min_distance", "a number in [0, 1)");
  o.round_evaluations = read_count(m, "round_evaluations", o.round_evaluations, 0);
  m.finish();
}

void read_nlopt(ConfigMap& m, NloptOptions& o) {
  o.initial_step = m.number("initial_step", o.initial_step);
  m.require(o.initial_step > 0.0 && o.initial_step <= 1.0, "initial_step", "a number in (0, 1]");
  o.local_algorithm = read_algorithm(m, "local_algorithm", o.local_algorithm);
  m.require(is_nlopt_local(o.local_algorithm), "local_algorithm",
            "a local NLopt solver (LN_SBPLX, LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD)");
  o.local_max_evaluations = read_count(m, "local_max_evaluations", o.local_max_evaluations, 0);
  o.population = static_cast<unsigned>(read_count(m, "population", o.population, 0));
  m.finish();
}

std::vector<Parameter> read_parameters(ConfigMap& section) {
  auto entries = section.map_list("parameters");
  if (entries.empty()) section.fail("parameters", "a non-empty list of {name, min, max, log} (the gains to tune)");
  std::vector<Parameter> parameters;
  std::set<std::string> names;
  for (ConfigMap& e : entries) {
    Parameter p;
    p.name = e.choice("name", {"kp", "ki", "k_alpha", "k_beta"});
    e.require(names.insert(p.name).second, "name", "a gain not listed before");
    p.lower = e.number("min");
    p.upper = e.number("max");
    p.log = e.boolean("log", false);
    e.require(p.upper > p.lower, "max", "a number > min (" + number_text(p.lower) + ")");
    e.require(!p.log || p.lower > 0.0, "min", "a number > 0 for a log-scaled parameter (log: true)");
    e.finish();
    parameters.push_back(p);
  }
  return parameters;
}

}  // namespace

TuningConfig default_tuning_config() {
  TuningConfig c;
  c.options.stop.max_evaluations = 1000;
  c.parameters = {{"kp", 0.01, 100.0, true},
                  {"ki", 0.1, 2000.0, true},
                  {"k_alpha", 1.0, 1e4, true},
                  {"k_beta", 1e-3, 10.0, true}};
  return c;
}

void read_tuning_section(ConfigMap& m, TuningConfig& config) {
  OptimizerOptions& o = config.options;
  o.algorithm = read_algorithm(m, "algorithm", o.algorithm);
  const std::int64_t seed = m.integer("seed", static_cast<std::int64_t>(o.seed));
  m.require(seed >= 0, "seed", "an integer >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.stop.max_evaluations = read_count(m, "max_evaluations", o.stop.max_evaluations, 1);
  o.stop.max_time_s = read_nonnegative(m, "max_time", o.stop.max_time_s);
  o.stop.f_rel_tol = read_nonnegative(m, "f_rel_tol", o.stop.f_rel_tol);
  o.stop.x_rel_tol = m.number("x_rel_tol", o.stop.x_rel_tol);
  m.require(o.stop.x_rel_tol > 0.0 && o.stop.x_rel_tol < 1.0, "x_rel_tol", "a number in (0, 1)");
  o.failure_penalty = m.number("failure_penalty", o.failure_penalty);
  if (m.has("parameters")) {
    config.parameters = read_parameters(m);
  } else {
    m.allow("parameters");
  }
  if (auto b = m.optional_map("bfo")) {
    read_bfo(*b, o.bfo);
    o.multistart.local = o.bfo;
  }
  if (auto ms = m.optional_map("multistart")) read_multistart(*ms, o.multistart);
  if (auto nl = m.optional_map("nlopt")) read_nlopt(*nl, o.nlopt);
  m.finish();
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
  (void)tuned_gains(config.parameters, source);
}

nlohmann::json to_json(const TuningConfig& c) {
  const OptimizerOptions& o = c.options;
  nlohmann::json parameters = nlohmann::json::array();
  for (const Parameter& p : c.parameters) {
    parameters.push_back({{"name", p.name}, {"min", p.lower}, {"max", p.upper}, {"log", p.log}});
  }
  const BfoOptions& b = o.algorithm == Algorithm::multistart_bfo ? o.multistart.local : o.bfo;
  return {
      {"algorithm", std::string(to_string(o.algorithm))},
      {"seed", o.seed},
      {"max_evaluations", o.stop.max_evaluations},
      {"max_time", o.stop.max_time_s},
      {"f_rel_tol", o.stop.f_rel_tol},
      {"x_rel_tol", o.stop.x_rel_tol},
      {"failure_penalty", o.failure_penalty},
      {"parameters", parameters},
      {"multistart",
       {{"starts", o.multistart.starts},
        {"samples", o.multistart.samples},
        {"min_distance", o.multistart.min_distance},
        {"round_evaluations", o.multistart.round_evaluations}}},
      {"bfo",
       {{"initial_step", b.initial_step},
        {"expand", b.expand},
        {"shrink", b.shrink},
        {"max_step", b.max_step},
        {"inertia", b.inertia},
        {"stall_bases", b.stall_bases}}},
      {"nlopt",
       {{"initial_step", o.nlopt.initial_step},
        {"local_algorithm", std::string(to_string(o.nlopt.local_algorithm))},
        {"local_max_evaluations", o.nlopt.local_max_evaluations},
        {"population", o.nlopt.population}}},
  };
}

}  // namespace pma::optimizer
