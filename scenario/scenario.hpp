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

/// The GMR plant model: a Gaussian mixture fitted to demonstrations (docs/math.md §1), or the fitted mixture itself
/// (`plant.fitted`, scenario/gmr_model.hpp), as a self-contained START carries it.
struct GmrDsSpec {
  std::filesystem::path demonstrations;  ///< CSV or LASA .mat file; empty when `fitted` is given
  GmmFitOptions fit;
  bool fitted = false;  ///< the model came as data (plant.fitted), not from the demonstrations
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

/// One demonstration of a file, resampled to the scenario's step. `carried`: the resampled samples came as data
/// (reference.samples, a self-contained START) and `path` is empty.
struct DemonstrationReference {
  std::filesystem::path path;
  std::int64_t demo = 0;  ///< which one
  bool carried = false;
};

/// A CSV file with the columns t, x0 .. x{d-1}, resampled to the scenario's step; `carried` as above.
struct CsvReference {
  std::filesystem::path path;
  bool carried = false;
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
  std::filesystem::path values_file;  ///< profile "values": the CSV its rows came from; empty when `carried`
  bool carried = false;               ///< profile "values": the rows came as data (`rows`), not from a file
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

/// The same from YAML or JSON text, e.g. a campaign's stored scenario; `label` names the source in messages, and the
/// scenario's name defaults to it.
Scenario load_scenario_text(const std::string& text, const std::string& label);

/// The largest self-contained scenario a START carries, in bytes (docs/dds.md, "START"): a long CSV reference's
/// samples can pass 64 KiB, and a participant refuses a larger one before parsing it.
inline constexpr std::size_t kMaxStartScenarioBytes = 4 * 1024 * 1024;

/// The self-contained form of a resolved scenario, the text START carries: scenario_to_json with every file-borne
/// datum in place of its path, so that no participant opens a file: a GMR model as its fitted mixture
/// (`plant.fitted`, scenario/gmr_model.hpp), a demonstration or CSV reference as its resampled samples
/// (`reference.samples`), a `values` disturbance as its rows (`rows`). Throws ConfigError naming the size and
/// kMaxStartScenarioBytes when the text would be larger.
std::string start_scenario_text(const Scenario& scenario);

/// Reads a START's scenario (start_scenario_text's form). Refuses, with ConfigError naming the key, a text larger
/// than kMaxStartScenarioBytes and any key that names a file (the form of an orchestrator that sent paths): a
/// participant builds its run from START alone and never opens a file named in it.
Scenario load_start_scenario(const std::string& text, const std::string& label);

/// One disturbance entry, read through disturbance_table() (profile, window, window_mode, axes and the profile's
/// keys) and validated: its values over the window are computed, and the refusal of a profile (e.g. strict log of a
/// negative number) names the step. Used for scenario files and for runtime injection alike; without `files`, a
/// `values` profile must carry its `rows` (a START's scenario). Calls m.finish().
DisturbanceSpec read_disturbance(ConfigMap& m, std::size_t dim, double h, bool files = true);
DisturbanceEvent to_event(const DisturbanceSpec& spec, double h);
nlohmann::json disturbance_to_json(const DisturbanceSpec& spec);

/// The fully resolved configuration, defaults included, in the scenario file's own schema (JSON is YAML, so
/// load_scenario reads it back to the same scenario). File-borne data are written as their paths when they came
/// from files, as data when they came as data (a scenario read from START).
nlohmann::json scenario_to_json(const Scenario& scenario);

/// A fresh plant and controller for one run (each run owns its state).
DsPlant make_plant(const Scenario& scenario);
std::unique_ptr<Controller> make_controller(const Scenario& scenario);

}  // namespace pma
