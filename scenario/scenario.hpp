#pragma once
/// @file
/// A scenario: everything one run needs (timing, plant, reference, controller, disturbances), read from YAML and
/// written back as the fully resolved configuration through the parameter tables of its components
/// (scenario/schemas.hpp, rendered in docs/parameters.md). Loading builds the immutable parts (the model, the
/// reference, the disturbance schedule) so that every error is reported against its key.

#include <nlohmann/json.hpp>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "config/config_reader.hpp"
#include "controller/core/clf.hpp"
#include "controller/core/controller.hpp"
#include "controller/core/ipi.hpp"
#include "controller/core/pid.hpp"
#include "controller/core/pma.hpp"
#include "disturb/core/disturbance_schedule.hpp"
#include "plant/core/ds_plant.hpp"
#include "plant/core/dynamical_system.hpp"
#include "plant/core/gmm.hpp"
#include "runtime/plant_safety.hpp"

namespace pma {

/// The linear plant model f_hat(xi) = A (xi - xi_a) (docs/math.md §1).
struct LinearDsSpec {
  Eigen::MatrixXd a;          ///< A, Hurwitz
  Eigen::VectorXd attractor;  ///< xi_a
};

/// The GMR plant model: a Gaussian mixture fitted to demonstrations (docs/math.md §1).
struct GmrDsSpec {
  std::filesystem::path demonstrations;  ///< CSV or LASA .mat file
  GmmFitOptions fit;
};

/// `plant.model`: linear | gmr.
using PlantModelSpec = std::variant<LinearDsSpec, GmrDsSpec>;

struct PlantSpec {
  PlantModelSpec model;
  double mu = 1.0;
  double divergence_bound = 1e6;
  runtime::PlantSafety safety;  ///< a run over DDS only (plant.safety)
};

/// The exact DS rolled out with the plant's step: f(xi) = A (xi - xi_f) (docs/math.md §3).
struct ExactDsReference {
  Eigen::MatrixXd a;  ///< defaults to the linear plant's A
  double mu = 1.0;    ///< the rollout's Euler mu
};

/// A minimum-jerk curve from xi0 to the target over `duration`.
struct MinimumJerkReference {
  double duration = 0.0;  ///< T; defaults to t_final
};

/// One demonstration of a file, resampled to the scenario's step.
struct DemonstrationReference {
  std::filesystem::path path;
  std::int64_t demo = 0;  ///< which one
};

/// A CSV file with the columns t, x0 .. x{d-1}, resampled to the scenario's step.
struct CsvReference {
  std::filesystem::path path;
};

/// `reference.type`: exact_ds | minimum_jerk | demonstration | csv.
using ReferenceSpec = std::variant<ExactDsReference, MinimumJerkReference, DemonstrationReference, CsvReference>;

/// The open loop has no parameters (u = 0).
struct OpenLoopParams {};

/// `controller.type`: pma | clf | ipi | pid | open_loop, each with its own parameters. The step h (and the CLF's
/// target) are the scenario's, set when it loads.
using ControllerSpec = std::variant<PmaParams, ClfParams, IpiParams, PidParams, OpenLoopParams>;

/// The names the scenario file uses: "linear" | "gmr", "exact_ds" | ..., "pma" | "clf" | ... .
std::string model_name(const PlantModelSpec& model);
std::string reference_type(const ReferenceSpec& reference);
std::string controller_type(const ControllerSpec& controller);

struct DisturbanceSpec {
  double t_alpha = 0.0;
  double t_beta = 0.0;
  WindowMode window_mode = WindowMode::strict;
  std::vector<std::size_t> axes;  ///< empty: all
  DisturbanceProfile profile;
  std::filesystem::path values_file;  ///< profile "values": the CSV its rows came from
};

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  double h = 0.01;
  double t_final = 3.0;
  std::int64_t steps = 300;  ///< N = round(t_final / h)
  Eigen::VectorXd xi0;
  Eigen::VectorXd target;
  PlantSpec plant;
  ReferenceSpec reference;
  ControllerSpec controller;
  std::vector<DisturbanceSpec> disturbances;

  // Built at load time, immutable, shared by every run of the scenario.
  std::shared_ptr<const DynamicalSystem> model;
  Eigen::MatrixXd reference_samples;  ///< d x (N + 1)
  std::shared_ptr<const DisturbanceSchedule> schedule;

  [[nodiscard]] std::size_t dim() const { return static_cast<std::size_t>(xi0.size()); }
};

/// Reads, validates and builds a scenario. `overrides` are `key=value` texts (`--set`). Throws ConfigError with
/// the file (or override), the key and what was expected.
Scenario load_scenario(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The same from YAML or JSON text, e.g. the resolved scenario of an EpisodeControl sample; `label` names the
/// source in messages, and the scenario's name defaults to it.
Scenario load_scenario_text(const std::string& text, const std::string& label);

/// One disturbance entry, read through disturbance_table() (profile, window, window_mode, axes and the profile's
/// keys) and validated: its values over the window are computed, and the refusal of a profile (e.g. strict log of a
/// negative number) names the step. Used for scenario files and for runtime injection alike. Calls m.finish().
DisturbanceSpec read_disturbance(ConfigMap& m, std::size_t dim, double h);
DisturbanceEvent to_event(const DisturbanceSpec& spec, double h);
nlohmann::json disturbance_to_json(const DisturbanceSpec& spec);

/// The fully resolved configuration, defaults included, in the scenario file's own schema (JSON is YAML, so
/// load_scenario reads it back to the same scenario).
nlohmann::json scenario_to_json(const Scenario& scenario);

/// A fresh plant and controller for one run (each run owns its state).
DsPlant make_plant(const Scenario& scenario);
std::unique_ptr<Controller> make_controller(const Scenario& scenario);

}  // namespace pma
