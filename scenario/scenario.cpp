#include "scenario/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "config/config_reader.hpp"
#include "config/csv_table.hpp"
#include "controller/core/open_loop.hpp"
#include "scenario/demonstration_io.hpp"
#include "plant/core/gmr_ds.hpp"
#include "plant/core/linear_ds.hpp"
#include "reference/reference.hpp"

namespace pma {
namespace {

// The paper's sanity setup (docs/math.md §2): an empty scenario file runs it.
const Eigen::Vector2d kDefaultTarget(1.0, 0.6);
const Eigen::Vector2d kDefaultAttractor(0.6, 0.2);

std::vector<Demonstration> read_demonstrations(ConfigMap& map, std::string_view key, std::size_t dim) {
  const std::filesystem::path path = map.file_path(key);
  std::vector<Demonstration> demos;
  try {
    demos = path.extension() == ".mat" ? load_lasa_mat(path) : load_demonstrations_csv(path);
  } catch (const std::exception& e) {
    map.fail(key, std::string("a readable demonstrations file (") + e.what() + ")");
  }
  if (demos.empty()) map.fail(key, "a file with at least one demonstration");
  for (const auto& d : demos) {
    if (static_cast<std::size_t>(d.pos.rows()) != dim) {
      map.fail(key, "demonstrations of dimension " + std::to_string(dim) + " (the scenario's), got " +
                        std::to_string(d.pos.rows()));
    }
  }
  return demos;
}

void read_plant(ConfigMap p, Scenario& s) {
  const std::size_t d = s.dim();
  PlantSpec& spec = s.plant;
  spec.model = p.choice("model", {"linear", "gmr"}, "linear");
  if (spec.model == "linear") {
    spec.a = p.has("a") ? p.matrix("a", d, d) : Eigen::MatrixXd(-2.0 * Eigen::MatrixXd::Identity(d, d));
    if (p.has("attractor") || d != 2) {
      spec.attractor = p.vector("attractor", d);
    } else {
      p.allow("attractor");
      spec.attractor = kDefaultAttractor;
    }
    try {
      s.model = std::make_shared<const LinearDs>(spec.a, spec.attractor);
    } catch (const std::invalid_argument& e) {
      p.fail("a", std::string("a Hurwitz matrix: ") + e.what());
    }
  } else {
    spec.fit.components = static_cast<int>(p.integer("components", spec.fit.components));
    p.require(spec.fit.components >= 1 && spec.fit.components <= 256, "components", "an integer in [1, 256]");
    spec.fit.seed = static_cast<std::uint64_t>(p.integer("seed", static_cast<std::int64_t>(spec.fit.seed)));
    spec.fit.regularization = p.number("regularization", spec.fit.regularization);
    p.require(spec.fit.regularization > 0.0, "regularization", "a number > 0");
    spec.fit.max_iterations = static_cast<int>(p.integer("max_iterations", spec.fit.max_iterations));
    p.require(spec.fit.max_iterations >= 1, "max_iterations", "an integer >= 1");
    spec.fit.tolerance = p.number("tolerance", spec.fit.tolerance);
    p.require(spec.fit.tolerance > 0.0, "tolerance", "a number > 0");
    spec.demonstrations = p.file_path("demonstrations");
    const auto demos = read_demonstrations(p, "demonstrations", d);
    try {
      s.model = std::make_shared<const GmrDs>(GmrDs::fit(demos, spec.fit));
    } catch (const std::invalid_argument& e) {
      p.fail("demonstrations", std::string("demonstrations a GMM can be fitted to: ") + e.what());
    }
  }
  spec.mu = p.number("mu", 1.0);
  p.require(spec.mu >= 0.0 && spec.mu <= 1.0, "mu", "a number in [0, 1]");
  spec.divergence_bound = p.number("divergence_bound", spec.divergence_bound);
  p.require(spec.divergence_bound > 0.0, "divergence_bound", "a number > 0");
  p.finish();
}

void read_reference(ConfigMap r, Scenario& s) {
  const std::size_t d = s.dim();
  ReferenceSpec& spec = s.reference;
  spec.type = r.choice("type", {"exact_ds", "minimum_jerk", "demonstration", "csv"}, "exact_ds");
  if (spec.type == "exact_ds") {
    if (r.has("a") || s.plant.model != "linear") {
      spec.a = r.matrix("a", d, d);
    } else {
      r.allow("a");
      spec.a = s.plant.a;
    }
    spec.mu = r.number("mu", 1.0);
    r.require(spec.mu >= 0.0 && spec.mu <= 1.0, "mu", "a number in [0, 1]");
    try {
      const LinearDs exact(spec.a, s.target);
      s.reference_samples = exact_ds_reference(exact, s.xi0, s.h, s.steps, spec.mu);
    } catch (const std::invalid_argument& e) {
      r.fail("a", std::string("a Hurwitz matrix: ") + e.what());
    }
  } else if (spec.type == "minimum_jerk") {
    spec.duration = r.number("duration", s.t_final);
    r.require(spec.duration > 0.0, "duration", "a number > 0");
    s.reference_samples = minimum_jerk_reference(s.xi0, s.target, spec.duration, s.h, s.steps);
  } else if (spec.type == "demonstration") {
    spec.path = r.file_path("path");
    spec.demo = r.integer("demo", 0);
    const auto demos = read_demonstrations(r, "path", d);
    r.require(spec.demo >= 0 && spec.demo < static_cast<std::int64_t>(demos.size()), "demo",
              "an index below " + std::to_string(demos.size()));
    const Demonstration& demo = demos[static_cast<std::size_t>(spec.demo)];
    s.reference_samples = resampled_reference(demo.t, demo.pos, s.h, s.steps);
  } else {
    spec.path = r.file_path("path");
    CsvTable table;
    try {
      table = read_csv_table(spec.path);
    } catch (const ConfigError& e) {
      r.fail("path", std::string("a reference CSV (") + e.what() + ")");
    }
    std::vector<std::size_t> cols{table.column("t")};
    for (std::size_t i = 0; i < d; ++i) cols.push_back(table.column("x" + std::to_string(i)));
    for (const std::size_t c : cols) {
      if (c == table.columns.size()) r.fail("path", "a CSV with columns t, x0 .. x" + std::to_string(d - 1));
    }
    if (table.rows.empty()) r.fail("path", "a CSV with at least one row");
    const auto n = static_cast<Eigen::Index>(table.rows.size());
    Eigen::VectorXd t(n);
    Eigen::MatrixXd x(static_cast<Eigen::Index>(d), n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto& row = table.rows[static_cast<std::size_t>(j)];
      t[j] = row[cols[0]];
      for (std::size_t i = 0; i < d; ++i) x(static_cast<Eigen::Index>(i), j) = row[cols[i + 1]];
      if (j > 0 && !(t[j] > t[j - 1])) {
        r.fail("path", "strictly increasing t (line " + std::to_string(table.lines[static_cast<std::size_t>(j)]) +
                           " of " + spec.path.string() + " is not)");
      }
    }
    s.reference_samples = resampled_reference(t, x, s.h, s.steps);
  }
  r.finish();
}

PmaGains read_gains(ConfigMap& m, const PmaGains& fallback) {
  PmaGains g;
  g.kp = m.number("kp", fallback.kp);
  g.ki = m.number("ki", fallback.ki);
  g.k_alpha = m.number("k_alpha", fallback.k_alpha);
  g.k_beta = m.number("k_beta", fallback.k_beta);
  return g;
}

void read_controller(ConfigMap c, Scenario& s) {
  const std::size_t d = s.dim();
  ControllerSpec& spec = s.controller;
  spec.type = c.choice("type", {"pma", "clf", "ipi", "pid", "open_loop"}, "pma");
  if (spec.type == "pma") {
    PmaParams& p = spec.pma;
    p.h = s.h;
    const PmaGains shared = read_gains(c, PmaGains{});
    p.gains = {shared};
    const auto per_axis = c.map_list("per_axis");
    if (!per_axis.empty()) {
      c.require(per_axis.size() == d, "per_axis", "a list of " + std::to_string(d) + " gain sets (one per axis)");
      p.gains.clear();
      for (ConfigMap axis : per_axis) {
        p.gains.push_back(read_gains(axis, shared));
        axis.finish();
      }
    }
    p.decay_clock = c.choice("decay_clock", {"step", "time"}, "step") == "step" ? PmaDecayClock::step
                                                                                 : PmaDecayClock::time;
    p.integral = c.choice("integral", {"riemann", "trapezoidal"}, "riemann") == "riemann"
                     ? IntegralRule::riemann
                     : IntegralRule::trapezoidal;
    p.output_scale = c.number("output_scale", 1.0);
    c.require(p.output_scale > 0.0, "output_scale", "a number > 0");
    p.measurement_delay = static_cast<int>(c.integer("measurement_delay", 0));
    c.require(p.measurement_delay == 0 || p.measurement_delay == 1, "measurement_delay", "0 or 1");
  } else if (spec.type == "clf") {
    ClfParams& p = spec.clf;
    p.target = s.target;
    p.h = s.h;
    p.rho0 = c.number("rho0", p.rho0);
    c.require(p.rho0 >= 0.0, "rho0", "a number >= 0");
    p.kappa0 = c.number("kappa0", p.kappa0);
    c.require(p.kappa0 >= 0.0, "kappa0", "a number >= 0");
    c.allow("p");
    p.p = c.has("p") ? c.matrix("p", d, d) : Eigen::MatrixXd(Eigen::MatrixXd::Identity(d, d));
    p.rescale = c.boolean("rescale", false);
  } else if (spec.type == "ipi") {
    IpiParams& p = spec.ipi;
    p.h = s.h;
    p.alpha = c.number("alpha", p.alpha);
    c.require(p.alpha != 0.0, "alpha", "a non-zero number");
    p.kp = c.number("kp", p.kp);
    p.ki = c.number("ki", p.ki);
  } else if (spec.type == "pid") {
    PidParams& p = spec.pid;
    p.h = s.h;
    p.kp = c.number("kp", p.kp);
    p.ki = c.number("ki", p.ki);
    p.kd = c.number("kd", p.kd);
    p.u_min = c.number("u_min", p.u_min);  // the infinite defaults are never written by users
    p.u_max = c.number("u_max", p.u_max);
    c.require(p.u_min < p.u_max, "u_max", "a number above u_min");
  }
  try {
    s.controller = spec;
    (void)make_controller(s);
  } catch (const std::invalid_argument& e) {
    c.fail("type", std::string("valid controller parameters: ") + e.what());
  }
  c.finish();
}

DisturbanceProfile read_profile(ConfigMap& m, const std::string& name, DisturbanceSpec& spec, std::size_t dim) {
  if (name == "linear") {
    LinearProfile p;
    p.initial = m.number("initial", p.initial);
    p.increment = m.number("increment", p.increment);
    return p;
  }
  if (name == "log") {
    LogProfile p;
    p.initial = m.number("initial", p.initial);
    p.semantics = m.choice("semantics", {"abs", "strict"}, "abs") == "abs" ? LogSemantics::abs : LogSemantics::strict;
    return p;
  }
  if (name == "step") return StepProfile{m.number("amplitude", 1.0)};
  if (name == "pulse") {
    PulseProfile p;
    p.amplitude = m.number("amplitude", p.amplitude);
    p.width_steps = m.integer("width_steps", p.width_steps);
    p.period_steps = m.integer("period_steps", p.period_steps);
    return p;
  }
  if (name == "ramp") {
    RampProfile p;
    p.slope = m.number("slope", p.slope);
    p.offset = m.number("offset", p.offset);
    return p;
  }
  if (name == "sinusoid") {
    SinusoidProfile p;
    p.amplitude = m.number("amplitude", p.amplitude);
    p.frequency_hz = m.number("frequency_hz", p.frequency_hz);
    p.phase = m.number("phase", p.phase);
    return p;
  }
  if (name == "noise") {
    NoiseProfile p;
    p.stddev = m.number("stddev", p.stddev);
    m.require(p.stddev >= 0.0, "stddev", "a number >= 0");
    p.seed = static_cast<std::uint64_t>(m.integer("seed", 1));
    return p;
  }
  // values: a CSV whose row j is window step j, with one column or one per axis
  spec.values_file = m.file_path("path");
  CsvTable table;
  try {
    table = read_csv_table(spec.values_file);
  } catch (const ConfigError& e) {
    m.fail("path", std::string("a disturbance values CSV (") + e.what() + ")");
  }
  if (table.columns.size() != 1 && table.columns.size() != dim) {
    m.fail("path", "a CSV with 1 or " + std::to_string(dim) + " columns");
  }
  return ValuesProfile{table.rows};
}

void read_disturbances(ConfigMap& top, Scenario& s) {
  auto schedule = std::make_shared<DisturbanceSchedule>(s.dim(), s.h);
  for (ConfigMap m : top.map_list("disturbances")) {
    DisturbanceSpec spec = read_disturbance(m, s.dim(), s.h);
    schedule->add(to_event(spec, s.h));
    s.disturbances.push_back(std::move(spec));
  }
  s.schedule = std::move(schedule);
}

nlohmann::json to_json_value(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json to_json_value(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(to_json_value(Eigen::VectorXd(m.row(r).transpose())));
  return rows;
}

nlohmann::json gains_json(const PmaGains& g) {
  return {{"kp", g.kp}, {"ki", g.ki}, {"k_alpha", g.k_alpha}, {"k_beta", g.k_beta}};
}

}  // namespace

namespace {

Scenario build_scenario(const YAML::Node& root, ConfigSource raw_source, const std::filesystem::path& file,
                        const std::string& default_name) {
  auto source = std::make_shared<const ConfigSource>(std::move(raw_source));
  ConfigMap top(root, "", source);

  Scenario s;
  s.file = file;
  s.name = top.string("name", default_name);
  top.require(!s.name.empty() && s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                                          "0123456789_.-") == std::string::npos &&
                  s.name[0] != '.',
              "name", "a name of letters, digits, '_', '-' and '.' (it names the output folder)");
  s.description = top.string("description", "");
  s.h = top.number("h", 0.01);
  top.require(s.h > 0.0, "h", "a step > 0");
  s.t_final = top.number("t_final", 3.0);
  top.require(s.t_final > 0.0 && s.t_final / s.h <= 1e7, "t_final", "a number > 0 with t_final / h <= 1e7 steps");
  s.steps = std::llround(s.t_final / s.h);
  top.require(s.steps >= 1, "t_final", "at least one step of h");

  top.allow("target");
  s.target = top.has("target") ? top.vector("target") : Eigen::VectorXd(kDefaultTarget);
  const std::size_t d = static_cast<std::size_t>(s.target.size());
  top.require(d <= 16, "target", "a dimension of at most 16");
  s.xi0 = top.optional_vector("xi0", d).value_or(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d)));

  if (auto p = top.optional_map("plant")) {
    read_plant(*p, s);
  } else {
    read_plant(ConfigMap(YAML::Node(YAML::NodeType::Map), "plant", source), s);
  }
  if (auto r = top.optional_map("reference")) {
    read_reference(*r, s);
  } else {
    read_reference(ConfigMap(YAML::Node(YAML::NodeType::Map), "reference", source), s);
  }
  if (auto c = top.optional_map("controller")) {
    read_controller(*c, s);
  } else {
    read_controller(ConfigMap(YAML::Node(YAML::NodeType::Map), "controller", source), s);
  }
  read_disturbances(top, s);
  top.finish();
  return s;
}

}  // namespace

DisturbanceEvent to_event(const DisturbanceSpec& spec, double h) {
  return DisturbanceEvent{step_window(spec.t_alpha, spec.t_beta, h, spec.window_mode), spec.profile, spec.axes};
}

DisturbanceSpec read_disturbance(ConfigMap& m, std::size_t dim, double h) {
  DisturbanceSpec spec;
  const std::string name =
      m.choice("profile", {"linear", "log", "step", "pulse", "ramp", "sinusoid", "noise", "values"});
  const Eigen::VectorXd window = m.vector("window", 2);
  spec.t_alpha = window[0];
  spec.t_beta = window[1];
  m.require(spec.t_alpha >= 0.0 && spec.t_alpha < spec.t_beta, "window",
            "[t_alpha, t_beta] with 0 <= t_alpha < t_beta");
  spec.window_mode = m.choice("window_mode", {"strict", "inclusive"}, "strict") == "strict" ? WindowMode::strict
                                                                                            : WindowMode::inclusive;
  m.allow("axes");  // absent: all axes
  if (m.has("axes")) {
    for (const std::int64_t axis : m.integer_list("axes")) {
      m.require(axis >= 0 && axis < static_cast<std::int64_t>(dim), "axes",
                "axis indices in [0, " + std::to_string(dim) + ")");
      spec.axes.push_back(static_cast<std::size_t>(axis));
    }
  }
  spec.profile = read_profile(m, name, spec, dim);
  try {
    DisturbanceSchedule probe(dim, h);
    probe.add(to_event(spec, h));
  } catch (const std::invalid_argument& e) {
    m.fail("profile", std::string("a profile whose every value in the window is valid: ") + e.what());
  }
  m.finish();
  return spec;
}

Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  ConfigSource source;
  YAML::Node root = load_yaml_with_overrides(file, overrides, source);
  return build_scenario(root, std::move(source), file, file.stem().string());
}

Scenario load_scenario_text(const std::string& text, const std::string& label) {
  ConfigSource source;
  YAML::Node root = load_yaml_text(text, label, source);
  return build_scenario(root, std::move(source), label, label);
}

nlohmann::json disturbance_to_json(const DisturbanceSpec& d) {
  using nlohmann::json;
  json j = {{"profile", std::string(profile_name(d.profile))},
            {"window", {d.t_alpha, d.t_beta}},
            {"window_mode", d.window_mode == WindowMode::strict ? "strict" : "inclusive"}};
  if (!d.axes.empty()) j["axes"] = d.axes;
  std::visit(
      [&](const auto& p) {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, LinearProfile>) {
          j["initial"] = p.initial;
          j["increment"] = p.increment;
        } else if constexpr (std::is_same_v<P, LogProfile>) {
          j["initial"] = p.initial;
          j["semantics"] = p.semantics == LogSemantics::abs ? "abs" : "strict";
        } else if constexpr (std::is_same_v<P, StepProfile>) {
          j["amplitude"] = p.amplitude;
        } else if constexpr (std::is_same_v<P, PulseProfile>) {
          j["amplitude"] = p.amplitude;
          j["width_steps"] = p.width_steps;
          j["period_steps"] = p.period_steps;
        } else if constexpr (std::is_same_v<P, RampProfile>) {
          j["slope"] = p.slope;
          j["offset"] = p.offset;
        } else if constexpr (std::is_same_v<P, SinusoidProfile>) {
          j["amplitude"] = p.amplitude;
          j["frequency_hz"] = p.frequency_hz;
          j["phase"] = p.phase;
        } else if constexpr (std::is_same_v<P, NoiseProfile>) {
          j["stddev"] = p.stddev;
          j["seed"] = p.seed;
        } else {
          j["path"] = std::filesystem::absolute(d.values_file).string();
        }
      },
      d.profile);
  return j;
}

nlohmann::json scenario_to_json(const Scenario& s) {
  using nlohmann::json;
  json plant = {{"model", s.plant.model}, {"mu", s.plant.mu}, {"divergence_bound", s.plant.divergence_bound}};
  if (s.plant.model == "linear") {
    plant["a"] = to_json_value(s.plant.a);
    plant["attractor"] = to_json_value(s.plant.attractor);
  } else {
    plant["demonstrations"] = std::filesystem::absolute(s.plant.demonstrations).string();
    plant["components"] = s.plant.fit.components;
    plant["seed"] = s.plant.fit.seed;
    plant["regularization"] = s.plant.fit.regularization;
    plant["max_iterations"] = s.plant.fit.max_iterations;
    plant["tolerance"] = s.plant.fit.tolerance;
  }

  json reference = {{"type", s.reference.type}};
  if (s.reference.type == "exact_ds") {
    reference["a"] = to_json_value(s.reference.a);
    reference["mu"] = s.reference.mu;
  } else if (s.reference.type == "minimum_jerk") {
    reference["duration"] = s.reference.duration;
  } else {
    reference["path"] = std::filesystem::absolute(s.reference.path).string();
    if (s.reference.type == "demonstration") reference["demo"] = s.reference.demo;
  }

  const ControllerSpec& c = s.controller;
  json controller = {{"type", c.type}};
  if (c.type == "pma") {
    controller.update(gains_json(c.pma.gains.front()));
    if (c.pma.gains.size() > 1) {
      json per_axis = json::array();
      for (const auto& g : c.pma.gains) per_axis.push_back(gains_json(g));
      controller["per_axis"] = per_axis;
    }
    controller["decay_clock"] = c.pma.decay_clock == PmaDecayClock::step ? "step" : "time";
    controller["integral"] = c.pma.integral == IntegralRule::riemann ? "riemann" : "trapezoidal";
    controller["output_scale"] = c.pma.output_scale;
    controller["measurement_delay"] = c.pma.measurement_delay;
  } else if (c.type == "clf") {
    controller["rho0"] = c.clf.rho0;
    controller["kappa0"] = c.clf.kappa0;
    controller["p"] = to_json_value(c.clf.p);
    controller["rescale"] = c.clf.rescale;
  } else if (c.type == "ipi") {
    controller["alpha"] = c.ipi.alpha;
    controller["kp"] = c.ipi.kp;
    controller["ki"] = c.ipi.ki;
  } else if (c.type == "pid") {
    controller["kp"] = c.pid.kp;
    controller["ki"] = c.pid.ki;
    controller["kd"] = c.pid.kd;
    if (std::isfinite(c.pid.u_min)) controller["u_min"] = c.pid.u_min;
    if (std::isfinite(c.pid.u_max)) controller["u_max"] = c.pid.u_max;
  }

  json disturbances = json::array();
  for (const DisturbanceSpec& d : s.disturbances) disturbances.push_back(disturbance_to_json(d));

  return {{"name", s.name},
          {"description", s.description},
          {"h", s.h},
          {"t_final", s.t_final},
          {"xi0", to_json_value(s.xi0)},
          {"target", to_json_value(s.target)},
          {"plant", plant},
          {"reference", reference},
          {"controller", controller},
          {"disturbances", disturbances}};
}

DsPlant make_plant(const Scenario& s) { return DsPlant(s.model, s.h, s.plant.mu, s.xi0); }

std::unique_ptr<Controller> make_controller(const Scenario& s) {
  const ControllerSpec& c = s.controller;
  const std::size_t d = s.dim();
  if (c.type == "pma") return std::make_unique<PmaController>(d, c.pma);
  if (c.type == "clf") return std::make_unique<ClfController>(s.model, c.clf);
  if (c.type == "ipi") return std::make_unique<IpiController>(d, c.ipi);
  if (c.type == "pid") return std::make_unique<PidController>(d, c.pid);
  return std::make_unique<OpenLoopController>(d);
}

}  // namespace pma
