#include "episode/episode.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "controller/core/open_loop.hpp"
#include "controller/core/pma.hpp"
#include "plant/core/demonstration.hpp"
#include "plant/core/gmr_ds.hpp"
#include "plant/core/linear_ds.hpp"
#include "reference/reference.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

struct Sanity {
  std::shared_ptr<const LinearDs> model =
      std::make_shared<const LinearDs>(-2.0 * Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.6, 0.2));
  Eigen::Vector2d target{1.0, 0.6};
  DsPlant plant{model, 0.01, 1.0, Eigen::Vector2d::Zero()};
  Eigen::MatrixXd reference =
      exact_ds_reference(LinearDs(-2.0 * Eigen::MatrixXd::Identity(2, 2), target), Eigen::Vector2d::Zero(), 0.01, 300);
  DisturbanceSchedule none{2, 0.01};
};

TEST(Episode, OpenLoopMatchesTheSpecSanityFigure) {
  Sanity s;
  OpenLoopController c(2);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  EXPECT_NEAR(r.metrics.ise, 0.725, 5e-4);  // docs/math.md §2: open-loop ISE 0.725
  EXPECT_EQ(r.metrics.samples, 301);
  EXPECT_EQ(r.trajectory.samples(), 301);
  EXPECT_FALSE(r.diverged);
  // converges to xi_a, so it ends |xi_a - xi_f| = 0.4 sqrt(2) away
  EXPECT_NEAR(r.metrics.final_error, 0.4 * std::sqrt(2.0), 5e-3);
}

TEST(Episode, PmaMatchesTheSpecSanityFigure) {
  Sanity s;
  PmaParams p;
  p.gains = {PmaGains{1.0, 20.0, 100.0, 0.1}};
  PmaController c(2, p);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  EXPECT_NEAR(r.metrics.ise, 3.1e-4, 0.05e-4);  // docs/math.md §2: about 3.1e-4
}

TEST(Episode, RecordsInTheDocumentedOrder) {
  Sanity s;
  PmaParams p;
  PmaController c(2, p);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target);
  // Replaying the recorded u through a fresh plant reproduces the recorded states bit for bit.
  DsPlant replay(s.model, 0.01, 1.0, Eigen::Vector2d::Zero());
  for (Eigen::Index k = 0; k < 300; ++k) {
    ASSERT_EQ(Eigen::Vector2d(replay.state()[0], replay.state()[1]), r.trajectory.xi.col(k)) << k;
    replay.step({r.trajectory.u.col(k).data(), 2}, {r.trajectory.d.col(k).data(), 2});
  }
  EXPECT_EQ(r.trajectory.u.col(300), Eigen::Vector2d::Zero());  // u_N is never applied
  // metrics.ise equals h sum |xi - xi*|^2 over the recorded samples
  EXPECT_NEAR(r.metrics.ise, 0.01 * (r.trajectory.xi - r.trajectory.reference).squaredNorm(), 1e-15);
}

TEST(Episode, DisturbanceIsAppliedAtItsSteps) {
  Sanity s;
  DisturbanceSchedule d(2, 0.01);
  d.add(DisturbanceEvent{step_window(1.74, 1.81, 0.01, WindowMode::strict), LinearProfile{}, {1}});
  OpenLoopController c(2);
  const EpisodeResult r = run_episode(s.plant, c, s.reference, d, s.target);
  EXPECT_EQ(r.trajectory.d(1, 174), 0.0);
  EXPECT_DOUBLE_EQ(r.trajectory.d(1, 175), 0.1);
  EXPECT_DOUBLE_EQ(r.trajectory.d(1, 180), 0.6);
  EXPECT_EQ(r.trajectory.d(1, 181), 0.0);
  EXPECT_EQ(r.trajectory.d.row(0).norm(), 0.0);
}

TEST(Episode, DivergenceStopsTheRunWithFiniteMetrics) {
  Sanity s;
  PmaParams p;
  p.gains = {PmaGains{50.0, 2000.0, 1000.0, 0.0}};
  PmaController c(2, p);
  EpisodeOptions o;
  o.divergence_bound = 10.0;
  const EpisodeResult r = run_episode(s.plant, c, s.reference, s.none, s.target, o);
  ASSERT_TRUE(r.diverged);
  ASSERT_TRUE(r.diverged_at.has_value());
  EXPECT_EQ(r.trajectory.samples(), *r.diverged_at);
  EXPECT_TRUE(std::isfinite(r.metrics.ise));
  EXPECT_TRUE(r.trajectory.xi.allFinite());
}

// A state far out but finite and within a huge bound overflows |e|^2: the run diverges at that sample, and the
// metrics hold the samples before it, bit for bit those of the run cut there.
TEST(Episode, AMetricThatStopsBeingFiniteEndsTheRunAsDiverged) {
  Sanity s;
  // d_10 = 1e200 on both axes makes xi_11 about 1e198: finite, below the bound, but |e_11|^2 overflows.
  DisturbanceSchedule kick(2, 0.01);
  kick.add(DisturbanceEvent{step_window(0.095, 0.105, 0.01, WindowMode::inclusive), StepProfile{1e200}, {}});
  EpisodeOptions o;
  o.divergence_bound = 1e308;
  const Eigen::MatrixXd first_11 = s.reference.leftCols(11);
  for (const bool pma : {false, true}) {
    for (const bool fast : {false, true}) {
      if (!pma && fast) continue;
      const std::string what = std::string(pma ? "pma" : "open loop") + (fast ? ", fast path" : "");
      std::unique_ptr<Controller> c;
      if (pma) {
        c = std::make_unique<PmaController>(2, PmaParams{});
      } else {
        c = std::make_unique<OpenLoopController>(2);
      }
      o.allow_fast_path = fast;
      ASSERT_EQ(fast_path_applies(s.plant, *c, o), fast) << what;
      const EpisodeResult r = run_episode(s.plant, *c, s.reference, kick, s.target, o);
      EXPECT_TRUE(r.diverged) << what;
      EXPECT_EQ(r.diverged_at, std::optional<std::int64_t>(11)) << what;
      EXPECT_EQ(r.metrics.samples, 11) << what;
      EXPECT_EQ(r.trajectory.samples(), 11) << what;
      EXPECT_EQ(r.trajectory.d(0, 10), 1e200) << what;
      const EpisodeResult cut = run_episode(s.plant, *c, first_11, s.none, s.target, o);
      EXPECT_FALSE(cut.diverged) << what;
      EXPECT_EQ(r.metrics.ise, cut.metrics.ise) << what;
      EXPECT_EQ(r.metrics.ise_axis, cut.metrics.ise_axis) << what;
      EXPECT_EQ(r.metrics.itae, cut.metrics.itae) << what;
      EXPECT_EQ(r.metrics.final_error, cut.metrics.final_error) << what;
      EXPECT_EQ(r.metrics.max_error, cut.metrics.max_error) << what;
    }
  }
  // Finite sums that the step h scales past the largest double: diverged, though no sample can be named.
  DsPlant coarse(s.model, 1e10, 1.0, Eigen::Vector2d::Zero());
  OpenLoopController open(2);
  const EpisodeResult r = run_episode(coarse, open, Eigen::MatrixXd(Eigen::Vector2d(1e150, 0.0)), s.none, s.target, o);
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.diverged_at.has_value());
  EXPECT_EQ(r.metrics.samples, 1);
  EXPECT_TRUE(std::isinf(r.metrics.ise));
}

TEST(Episode, MetricsOnlyModeGivesTheSameNumbers) {
  Sanity s;
  PmaController c(2, PmaParams{});
  const EpisodeResult full = run_episode(s.plant, c, s.reference, s.none, s.target);
  const EpisodeResult lean = run_episode(s.plant, c, s.reference, s.none, s.target, EpisodeOptions{1e6, false});
  EXPECT_EQ(full.metrics.ise, lean.metrics.ise);
  EXPECT_EQ(lean.trajectory.samples(), 0);
}

TEST(Episode, RejectsDimensionMismatch) {
  Sanity s;
  OpenLoopController c(3);
  EXPECT_THROW(run_episode(s.plant, c, s.reference, s.none, s.target), std::invalid_argument);
}

// --- The fast path (PmaController on a LinearDs / GmrDs, state in locals) against the generic one -----------------
// The DDS lockstep participants step the parts through their interfaces, as the generic path does, and a system test
// requires lockstep == in-process bit for bit: so the two paths must give the same doubles, not merely close ones.

const std::filesystem::path kScenarios = std::filesystem::path(PMA_SOURCE_DIR) / "scenarios";

// Bitwise: also tells -0 from +0 and compares NaNs.
bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

::testing::AssertionResult same_bits(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "sizes " << a.size() << " and " << b.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!same_bits(a[i], b[i])) {
      return ::testing::AssertionFailure() << "entry " << i << ": " << a[i] << " vs " << b[i];
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << a.rows() << "x" << a.cols() << " vs " << b.rows() << "x" << b.cols();
  }
  return same_bits(std::span<const double>(a.data(), static_cast<std::size_t>(a.size())),
                   std::span<const double>(b.data(), static_cast<std::size_t>(b.size())));
}

/// One run and the state the parts are left in.
struct Outcome {
  bool fast = false;
  EpisodeResult result;
  std::vector<double> plant_state;
  std::vector<double> last_finite;
  std::int64_t faults = 0;
  std::vector<PmaAxisState> pma_axes;
};

Outcome run_path(const Scenario& s, bool allow_fast_path, bool record) {
  DsPlant plant = make_plant(s);
  const std::unique_ptr<Controller> controller = make_controller(s);
  EpisodeOptions o;
  o.divergence_bound = s.plant.divergence_bound;
  o.record = record;
  o.allow_fast_path = allow_fast_path;
  Outcome out;
  out.fast = fast_path_applies(plant, *controller, o);
  out.result = run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target, o);
  out.plant_state.assign(plant.state().begin(), plant.state().end());
  out.last_finite.assign(controller->last_finite().begin(), controller->last_finite().end());
  out.faults = controller->fault_count();
  if (const auto* p = dynamic_cast<const PmaController*>(controller.get())) {
    out.pma_axes.assign(p->axis_states().begin(), p->axis_states().end());
  }
  return out;
}

void expect_same(const Outcome& fast, const Outcome& generic, const std::string& what) {
  const EpisodeResult& f = fast.result;
  const EpisodeResult& g = generic.result;
  EXPECT_TRUE(same_bits(f.metrics.ise, g.metrics.ise)) << what << ": ISE " << f.metrics.ise << " vs " << g.metrics.ise;
  EXPECT_TRUE(same_bits(f.metrics.ise_axis, g.metrics.ise_axis)) << what << ": per-axis ISE";
  EXPECT_TRUE(same_bits(f.metrics.iae, g.metrics.iae)) << what << ": IAE";
  EXPECT_TRUE(same_bits(f.metrics.itae, g.metrics.itae)) << what << ": ITAE";
  EXPECT_TRUE(same_bits(f.metrics.final_error, g.metrics.final_error)) << what << ": final error";
  EXPECT_TRUE(same_bits(f.metrics.max_error, g.metrics.max_error)) << what << ": max error";
  EXPECT_EQ(f.metrics.samples, g.metrics.samples) << what;
  EXPECT_EQ(f.diverged, g.diverged) << what;
  EXPECT_EQ(f.diverged_at, g.diverged_at) << what;
  EXPECT_EQ(f.controller_faults, g.controller_faults) << what;
  EXPECT_TRUE(same_bits(f.trajectory.xi, g.trajectory.xi)) << what << ": xi";
  EXPECT_TRUE(same_bits(f.trajectory.reference, g.trajectory.reference)) << what << ": reference";
  EXPECT_TRUE(same_bits(f.trajectory.u, g.trajectory.u)) << what << ": u";
  EXPECT_TRUE(same_bits(f.trajectory.d, g.trajectory.d)) << what << ": d";
  // The parts end in the same state, whichever loop ran.
  EXPECT_TRUE(same_bits(fast.plant_state, generic.plant_state)) << what << ": plant state";
  EXPECT_TRUE(same_bits(fast.last_finite, generic.last_finite)) << what << ": held command";
  EXPECT_EQ(fast.faults, generic.faults) << what;
  ASSERT_EQ(fast.pma_axes.size(), generic.pma_axes.size()) << what;
  for (std::size_t i = 0; i < fast.pma_axes.size(); ++i) {
    const PmaAxisState& a = fast.pma_axes[i];
    const PmaAxisState& b = generic.pma_axes[i];
    EXPECT_TRUE(same_bits(a.s, b.s) && same_bits(a.u_internal, b.u_internal) && same_bits(a.eps_prev, b.eps_prev))
        << what << ": PMA state of axis " << i;
  }
}

/// Runs s through both paths, recorded and metrics-only; returns whether the fast path applied.
bool expect_paths_agree(const Scenario& s, const std::string& what) {
  bool fast = false;
  for (const bool record : {true, false}) {
    const Outcome generic = run_path(s, false, record);
    const Outcome fast_run = run_path(s, true, record);
    EXPECT_FALSE(generic.fast);
    fast = fast_run.fast;
    expect_same(fast_run, generic, what + (record ? " (recorded)" : " (metrics only)"));
  }
  return fast;
}

std::vector<Scenario> shipped_scenarios() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<Scenario> out;
  for (const auto& f : files) out.push_back(load_scenario(f));
  return out;
}

/// The GMR model of bench/episode_bench.cpp: 7 components fitted to rollouts of a coupled linear DS.
std::shared_ptr<const GmrDs> bench_gmr() {
  Eigen::Matrix2d a;
  a << -2.0, 1.0, -1.0, -3.0;
  const LinearDs demo_ds(a, Eigen::Vector2d(0.6, 0.2));
  const std::vector<Eigen::VectorXd> starts = {
      Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.6), Eigen::Vector2d(-0.2, 0.4),  Eigen::Vector2d(0.4, -0.3),
      Eigen::Vector2d(1.2, 0.0), Eigen::Vector2d(0.5, 0.9), Eigen::Vector2d(-0.3, -0.2), Eigen::Vector2d(0.9, -0.2)};
  GmmFitOptions fit;
  fit.components = 7;
  fit.seed = 1;
  return std::make_shared<const GmrDs>(GmrDs::fit(rollout_demonstrations(demo_ds, starts, 0.01, 300), fit));
}

TEST(EpisodeFastPath, EveryShippedScenarioGivesTheSameBitsOnBothPaths) {
  const std::vector<Scenario> scenarios = shipped_scenarios();
  ASSERT_GE(scenarios.size(), 8u);
  for (const Scenario& s : scenarios) {
    const bool fast = expect_paths_agree(s, s.name);
    // Every shipped PMA scenario takes the fast path, so the comparison is not vacuous.
    EXPECT_EQ(fast, controller_type(s.controller) == "pma") << s.name;
  }
}

TEST(EpisodeFastPath, EveryPmaOptionAndEdgeCaseGivesTheSameBitsOnBothPaths) {
  const std::shared_ptr<const GmrDs> gmr = bench_gmr();
  for (const std::string base : {"03_pma_reference_1", "04_pma_reference_2", "07_disturbance_log"}) {
    const Scenario s = load_scenario(kScenarios / (base + ".yaml"));
    struct Variant {
      std::string name;
      Scenario scenario;
      bool fast;
    };
    std::vector<Variant> variants;
    const auto add = [&](const std::string& name, auto change, bool fast = true) {
      Scenario v = s;
      change(v);
      variants.push_back({base + "+" + name, std::move(v), fast});
    };
    add("time_clock", [](Scenario& v) { std::get<PmaParams>(v.controller).decay_clock = PmaDecayClock::time; });
    add("trapezoid", [](Scenario& v) { std::get<PmaParams>(v.controller).integral = IntegralRule::trapezoidal; });
    add("output_scale", [](Scenario& v) { std::get<PmaParams>(v.controller).output_scale = 3.0; });
    add("mu", [](Scenario& v) { v.plant.mu = 0.97; });
    add("per_axis_gains", [](Scenario& v) {
      std::get<PmaParams>(v.controller).gains = {PmaGains{1.0, 20.0, 100.0, 0.1}, PmaGains{2.0, 10.0, 50.0, 0.2}};
    });
    // exp(800 k) overflows from k = 1: u is non-finite on every step and the hold must apply on both paths.
    add("non_finite_command", [](Scenario& v) {
      std::get<PmaParams>(v.controller).gains = {PmaGains{1.0, 20.0, 100.0, -800.0}};
    });
    add("diverges_out_of_bound", [](Scenario& v) {
      std::get<PmaParams>(v.controller).gains = {PmaGains{50.0, 2000.0, 1000.0, 0.0}};
      v.plant.divergence_bound = 10.0;
    });
    add("diverges_to_inf", [](Scenario& v) {
      std::get<PmaParams>(v.controller).gains = {PmaGains{50.0, 2000.0, 1000.0, 0.0}};
    });
    add("gmr", [&](Scenario& v) { v.model = gmr; });
    add("gmr_mu_trapezoid", [&](Scenario& v) {
      v.model = gmr;
      v.plant.mu = 0.98;
      std::get<PmaParams>(v.controller).integral = IntegralRule::trapezoidal;
    });
    add(
        "measurement_delay", [](Scenario& v) { std::get<PmaParams>(v.controller).measurement_delay = 1; }, false);
    for (const Variant& v : variants) EXPECT_EQ(expect_paths_agree(v.scenario, v.name), v.fast) << v.name;
  }
  // The edge cases really are edge cases.
  const Scenario s = load_scenario(kScenarios / "03_pma_reference_1.yaml");
  Scenario held = s;
  std::get<PmaParams>(held.controller).gains = {PmaGains{1.0, 20.0, 100.0, -800.0}};
  EXPECT_EQ(run_path(held, true, false).result.controller_faults, s.steps - 1);
  Scenario diverging = s;
  std::get<PmaParams>(diverging.controller).gains = {PmaGains{50.0, 2000.0, 1000.0, 0.0}};
  const Outcome d = run_path(diverging, true, true);
  EXPECT_TRUE(d.result.diverged);
  // the plant is left in the diverged state, as the generic path leaves it
  EXPECT_FALSE(std::abs(d.plant_state[0]) <= 1e6 && std::abs(d.plant_state[1]) <= 1e6);
}

TEST(EpisodeFastPath, EveryDimensionGivesTheSameBitsOnBothPaths) {
  for (const Eigen::Index d : {1, 2, 3, 4, 5}) {
    Scenario s = load_scenario(kScenarios / "03_pma_reference_1.yaml");
    Eigen::MatrixXd a = -2.0 * Eigen::MatrixXd::Identity(d, d);
    for (Eigen::Index i = 0; i + 1 < d; ++i) a(i, i + 1) = 0.3;  // coupled, so every entry of A matters
    const Eigen::VectorXd attractor = Eigen::VectorXd::LinSpaced(d, 0.6, 0.2);
    s.target = Eigen::VectorXd::LinSpaced(d, 1.0, 0.6);
    s.xi0 = Eigen::VectorXd::Zero(d);
    s.model = std::make_shared<const LinearDs>(a, attractor);
    s.reference_samples =
        exact_ds_reference(LinearDs(-2.0 * Eigen::MatrixXd::Identity(d, d), s.target), s.xi0, s.h, s.steps);
    auto schedule = std::make_shared<DisturbanceSchedule>(static_cast<std::size_t>(d), s.h);
    schedule->add(DisturbanceEvent{step_window(1.74, 1.81, s.h, WindowMode::strict), LinearProfile{}, {0}});
    s.schedule = schedule;
    const bool small = static_cast<std::size_t>(d) <= kMaxFastPathDim;
    const std::string name = "linear d=" + std::to_string(d);
    EXPECT_EQ(expect_paths_agree(s, name), small) << name;
    if (!small) continue;
    std::vector<Eigen::VectorXd> starts;
    for (int j = 0; j < 6; ++j) starts.push_back(Eigen::VectorXd::LinSpaced(d, -0.3 + 0.25 * j, 1.0 - 0.2 * j));
    GmmFitOptions fit;
    fit.components = 4;
    fit.seed = 2;
    s.model = std::make_shared<const GmrDs>(
        GmrDs::fit(rollout_demonstrations(LinearDs(a, attractor), starts, 0.01, 200), fit));
    EXPECT_TRUE(expect_paths_agree(s, "gmr d=" + std::to_string(d))) << d;
  }
}

TEST(EpisodeFastPath, AppliesOnlyToThePartsItIsWrittenFor) {
  Sanity s;
  PmaController pma(2, PmaParams{});
  OpenLoopController open(2);
  EXPECT_TRUE(fast_path_applies(s.plant, pma));
  EXPECT_FALSE(fast_path_applies(s.plant, open));
  EpisodeOptions generic;
  generic.allow_fast_path = false;
  EXPECT_FALSE(fast_path_applies(s.plant, pma, generic));
  PmaParams delayed;
  delayed.measurement_delay = 1;
  EXPECT_FALSE(fast_path_applies(s.plant, PmaController(2, delayed)));
}

}  // namespace
}  // namespace pma
