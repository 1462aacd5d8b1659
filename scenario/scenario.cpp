#include "scenario/scenario.hpp"

#include <cmath>
#include <stdexcept>

#include "config/config_reader.hpp"
#include "config/csv_table.hpp"
#include "controller/core/open_loop.hpp"
#include "plant/core/gmr_ds.hpp"
#include "plant/core/linear_ds.hpp"
#include "reference/reference.hpp"
#include "scenario/demonstration_io.hpp"
#include "scenario/gmr_model.hpp"
#include "scenario/schemas.hpp"

namespace pma {
namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
// Clang 14 (the fuzz build) does not deduce an aggregate's template arguments without a guide.
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

std::vector<Demonstration> read_demonstrations(ConfigMap& map, std::string_view key, const std::filesystem::path& path,
                                               std::size_t dim) {
  std::vector<Demonstration> demos;
  try {
    demos = load_demonstrations(path);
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

/// What a key that names a file expects in a START's scenario, which carries the data instead.
std::string carried_instead(std::string_view data_key) {
  return "no file path in a START's scenario but the data itself (" + std::string(data_key) +
         "): a participant builds its run from START alone and opens no file it names";
}

/// The model f_hat, built once: its own checks (a Hurwitz A, a GMM that fits) are reported against their key.
/// `files`: whether the demonstrations may be read (not for a START's scenario, which carries the fitted model).
void build_model(ConfigMap& p, Scenario& s, bool files) {
  std::visit(Overloaded{[&](const LinearDsSpec& linear) {
                          try {
                            s.model = std::make_shared<const LinearDs>(linear.a, linear.attractor);
                          } catch (const std::invalid_argument& e) {
                            p.fail("a", std::string("a Hurwitz matrix: ") + e.what());
                          }
                        },
                        [&](const GmrDsSpec& gmr) {
                          if (gmr.fitted) {
                            ConfigMap fitted = p.map("fitted");
                            s.model = std::make_shared<const GmrDs>(gmr_model_from_config(fitted, s.dim()));
                            return;
                          }
                          if (!files) p.fail("demonstrations", carried_instead("plant.fitted"));
                          const auto demos = read_demonstrations(p, "demonstrations", gmr.demonstrations, s.dim());
                          try {
                            s.model = std::make_shared<const GmrDs>(GmrDs::fit(demos, gmr.fit));
                          } catch (const std::invalid_argument& e) {
                            p.fail("demonstrations", std::string("demonstrations a GMM can be fitted to: ") + e.what());
                          }
                        }},
             s.plant.model);
}

Eigen::MatrixXd csv_reference(ConfigMap& r, const std::filesystem::path& path, const Scenario& s) {
  const std::size_t d = s.dim();
  CsvTable table;
  try {
    table = read_csv_table(path);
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
                         " of " + path.string() + " is not)");
    }
  }
  return resampled_reference(t, x, s.h, s.steps);
}

/// Samples carried as data (`samples`: N + 1 points of d numbers), in place of the file they were made from.
Eigen::MatrixXd carried_samples(ConfigMap& r, const Scenario& s) {
  return r.matrix("samples", static_cast<std::size_t>(s.steps) + 1, s.dim()).transpose();
}

/// The reference samples, computed once; a file or an A that cannot give them is reported against its key.
/// `files` as for build_model.
void build_reference(ConfigMap& r, Scenario& s, bool files) {
  s.reference_samples = std::visit(
      Overloaded{[&](const ExactDsReference& exact) {
                   Eigen::MatrixXd samples;
                   try {
                     samples = exact_ds_reference(LinearDs(exact.a, s.target), s.xi0, s.h, s.steps, exact.mu);
                   } catch (const std::invalid_argument& e) {
                     r.fail("a", std::string("a Hurwitz matrix: ") + e.what());
                   }
                   return samples;
                 },
                 [&](const MinimumJerkReference& jerk) {
                   return minimum_jerk_reference(s.xi0, s.target, jerk.duration, s.h, s.steps);
                 },
                 [&](const DemonstrationReference& demo) {
                   if (demo.carried) return carried_samples(r, s);
                   if (!files) r.fail("path", carried_instead("reference.samples"));
                   const auto demos = read_demonstrations(r, "path", demo.path, s.dim());
                   r.require(demo.demo >= 0 && demo.demo < static_cast<std::int64_t>(demos.size()), "demo",
                             "an index below " + std::to_string(demos.size()));
                   const Demonstration& chosen = demos[static_cast<std::size_t>(demo.demo)];
                   return resampled_reference(chosen.t, chosen.pos, s.h, s.steps);
                 },
                 [&](const CsvReference& csv) {
                   if (csv.carried) return carried_samples(r, s);
                   if (!files) r.fail("path", carried_instead("reference.samples"));
                   return csv_reference(r, csv.path, s);
                 }},
      s.reference);
}

/// A section read through its table; an absent section is an empty mapping (every key at its default).
template <class Read>
void read_section(ConfigMap& top, std::string_view key, const std::shared_ptr<const ConfigSource>& source, Read read) {
  if (auto m = top.optional_map(key)) {
    read(*m);
  } else {
    ConfigMap empty(YAML::Node(YAML::NodeType::Map), std::string(key), source);
    read(empty);
  }
}

/// `files`: whether keys that name files are read (a scenario file) or refused (a START's scenario).
Scenario build_scenario(const YAML::Node& root, ConfigSource raw_source, const std::filesystem::path& file,
                        const std::string& default_name, bool files) {
  auto source = std::make_shared<const ConfigSource>(std::move(raw_source));
  ConfigMap top(root, "", source);

  Scenario s = scenario_table().prototype();
  s.file = file;
  s.name = default_name;
  schema::Context ctx;
  scenario_table().read(top, s, ctx);  // sets ctx.dim from target
  s.steps = std::llround(s.t_final / s.h);

  read_section(top, "plant", source, [&](ConfigMap& p) {
    schema::Context pc = ctx;
    if (p.has("fitted")) {
      if (p.has("demonstrations"))
        p.fail("demonstrations", "no demonstrations beside plant.fitted, which replaces them");
      pc.prototypes.emplace_back(GmrDsSpec{{}, {}, true});
    }
    plant_table().read(p, s.plant, pc);
    build_model(p, s, files);
    read_section(p, "safety", source, [&](ConfigMap& safety) {
      read_plant_safety(safety, s.plant.safety, ctx);
      safety.finish();
    });
    p.finish();
  });
  read_section(top, "reference", source, [&](ConfigMap& r) {
    schema::Context rc = ctx;
    // Defaults that depend on the rest of the scenario: the exact DS takes the linear plant's A, the minimum-jerk
    // curve lasts t_final.
    const auto* linear = std::get_if<LinearDsSpec>(&s.plant.model);
    rc.prototypes = {ExactDsReference{linear != nullptr ? linear->a : Eigen::MatrixXd(), 1.0},
                     MinimumJerkReference{s.t_final}};
    if (r.has("samples")) {
      if (r.has("path")) r.fail("path", "no path beside reference.samples, which replace it");
      rc.prototypes.emplace_back(DemonstrationReference{{}, 0, true});
      rc.prototypes.emplace_back(CsvReference{{}, true});
    }
    reference_table().read(r, s.reference, rc);
    build_reference(r, s, files);
    r.finish();
  });
  read_section(top, "controller", source, [&](ConfigMap& c) {
    schema::Context cc = ctx;
    // The laws run with the scenario's step, the CLF towards its target.
    PmaParams pma;
    pma.h = s.h;
    ClfParams clf;
    clf.target = s.target;
    clf.h = s.h;
    IpiParams ipi;
    ipi.h = s.h;
    PidParams pid;
    pid.h = s.h;
    cc.prototypes = {pma, clf, ipi, pid};
    controller_table().read_all(c, s.controller, cc);
  });

  auto schedule = std::make_shared<DisturbanceSchedule>(s.dim(), s.h);
  for (ConfigMap m : top.map_list("disturbances")) {
    DisturbanceSpec spec = read_disturbance(m, s.dim(), s.h, files);
    schedule->add(to_event(spec, s.h));
    s.disturbances.push_back(std::move(spec));
  }
  s.schedule = std::move(schedule);
  top.finish();
  return s;
}

/// The rows of a `values` profile: a CSV whose row j is window step j, with one column or one per axis.
ValuesProfile read_values(ConfigMap& m, const std::filesystem::path& path, std::size_t dim) {
  CsvTable table;
  try {
    table = read_csv_table(path);
  } catch (const ConfigError& e) {
    m.fail("path", std::string("a disturbance values CSV (") + e.what() + ")");
  }
  if (table.columns.size() != 1 && table.columns.size() != dim) {
    m.fail("path", "a CSV with 1 or " + std::to_string(dim) + " columns");
  }
  return ValuesProfile{table.rows};
}

/// The rows of a `values` profile carried as data: as read_values, without the file.
ValuesProfile carried_values(ConfigMap& m, std::size_t dim) {
  const Eigen::MatrixXd rows = m.matrix("rows", std::nullopt, std::nullopt);
  if (rows.cols() != 1 && rows.cols() != static_cast<Eigen::Index>(dim)) {
    m.fail("rows", "rows of 1 or " + std::to_string(dim) + " numbers");
  }
  ValuesProfile profile;
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    std::vector<double> row(static_cast<std::size_t>(rows.cols()));
    for (Eigen::Index c = 0; c < rows.cols(); ++c) row[static_cast<std::size_t>(c)] = rows(r, c);
    profile.rows.push_back(std::move(row));
  }
  return profile;
}

nlohmann::json rows_json(const Eigen::MatrixXd& m) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    j.push_back(std::move(row));
  }
  return j;
}

/// The scenario with every file-borne datum marked as carried and its path dropped (start_scenario_text).
Scenario carrying_its_data(Scenario s) {
  if (auto* gmr = std::get_if<GmrDsSpec>(&s.plant.model)) {
    gmr->fitted = true;
    gmr->demonstrations.clear();
  }
  if (auto* demo = std::get_if<DemonstrationReference>(&s.reference)) {
    demo->carried = true;
    demo->path.clear();
  }
  if (auto* csv = std::get_if<CsvReference>(&s.reference)) {
    csv->carried = true;
    csv->path.clear();
  }
  for (DisturbanceSpec& d : s.disturbances) {
    if (std::holds_alternative<ValuesProfile>(d.profile)) {
      d.carried = true;
      d.values_file.clear();
    }
  }
  return s;
}

}  // namespace

DisturbanceEvent to_event(const DisturbanceSpec& spec, double h) {
  return DisturbanceEvent{step_window(spec.t_alpha, spec.t_beta, h, spec.window_mode), spec.profile, spec.axes};
}

DisturbanceSpec read_disturbance(ConfigMap& m, std::size_t dim, double h, bool files) {
  DisturbanceSpec spec;
  spec.carried = m.has("rows");
  if (spec.carried && m.has("path")) m.fail("path", "no path beside rows, which replace it");
  schema::Context ctx;
  ctx.dim = dim;
  disturbance_table().read(m, spec, ctx);
  if (std::holds_alternative<ValuesProfile>(spec.profile)) {
    if (spec.carried) {
      spec.profile = carried_values(m, dim);
    } else {
      if (!files) m.fail("path", carried_instead("rows"));
      spec.profile = read_values(m, spec.values_file, dim);
    }
  }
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
  return build_scenario(root, std::move(source), file, file.stem().string(), true);
}

Scenario load_scenario_text(const std::string& text, const std::string& label) {
  ConfigSource source;
  YAML::Node root = load_yaml_text(text, label, source);
  return build_scenario(root, std::move(source), label, label, true);
}

Scenario load_start_scenario(const std::string& text, const std::string& label) {
  if (text.size() > kMaxStartScenarioBytes) {
    throw ConfigError(label + ": expected a START scenario of at most " + std::to_string(kMaxStartScenarioBytes) +
                      " bytes, got " + std::to_string(text.size()));
  }
  ConfigSource source;
  YAML::Node root = load_yaml_text(text, label, source);
  return build_scenario(root, std::move(source), label, label, false);
}

std::string start_scenario_text(const Scenario& s) {
  std::string text = scenario_to_json(carrying_its_data(s)).dump();
  if (text.size() > kMaxStartScenarioBytes) {
    throw ConfigError("scenario " + s.name + ": its START (the resolved scenario with its data) would have " +
                      std::to_string(text.size()) + " bytes, more than the limit of " +
                      std::to_string(kMaxStartScenarioBytes) + " (docs/dds.md, \"START\"): shorten the run");
  }
  return text;
}

nlohmann::json disturbance_to_json(const DisturbanceSpec& d) {
  nlohmann::json j = disturbance_table().to_json(d);
  if (const auto* values = std::get_if<ValuesProfile>(&d.profile); values != nullptr && d.carried) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : values->rows) rows.push_back(row);
    j["rows"] = std::move(rows);
  }
  return j;
}

nlohmann::json scenario_to_json(const Scenario& s) {
  nlohmann::json j = scenario_table().to_json(s);
  j["plant"] = plant_table().to_json(s.plant);
  j["plant"]["safety"] = plant_safety_to_json(s.plant.safety);
  if (const auto* gmr = std::get_if<GmrDsSpec>(&s.plant.model); gmr != nullptr && gmr->fitted) {
    j["plant"]["fitted"] = gmr_model_to_json(dynamic_cast<const GmrDs&>(*s.model));
  }
  j["reference"] = reference_table().to_json(s.reference);
  const auto* demo = std::get_if<DemonstrationReference>(&s.reference);
  const auto* csv = std::get_if<CsvReference>(&s.reference);
  if ((demo != nullptr && demo->carried) || (csv != nullptr && csv->carried)) {
    j["reference"]["samples"] = rows_json(s.reference_samples.transpose());
  }
  j["controller"] = controller_table().to_json(s.controller);
  nlohmann::json disturbances = nlohmann::json::array();
  for (const DisturbanceSpec& d : s.disturbances) disturbances.push_back(disturbance_to_json(d));
  j["disturbances"] = std::move(disturbances);
  return j;
}

DsPlant make_plant(const Scenario& s) { return DsPlant(s.model, s.h, s.plant.mu, s.xi0); }

std::unique_ptr<Controller> make_controller(const Scenario& s) {
  const std::size_t d = s.dim();
  return std::visit(
      Overloaded{
          [&](const PmaParams& p) -> std::unique_ptr<Controller> { return std::make_unique<PmaController>(d, p); },
          [&](const ClfParams& p) -> std::unique_ptr<Controller> {
            return std::make_unique<ClfController>(s.model, p);
          },
          [&](const IpiParams& p) -> std::unique_ptr<Controller> {
            return std::make_unique<IpiController>(
                d, p, p.reference_derivative == ReferenceDerivative::forward ? s.reference_samples : Eigen::MatrixXd());
          },
          [&](const PidParams& p) -> std::unique_ptr<Controller> { return std::make_unique<PidController>(d, p); },
          [&](const OpenLoopParams&) -> std::unique_ptr<Controller> {
            return std::make_unique<OpenLoopController>(d);
          }},
      s.controller);
}

}  // namespace pma
