#include "scenario/scenario.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/config_error.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

std::string load_error(const std::filesystem::path& f, const std::vector<std::string>& sets = {}) {
  try {
    load_scenario(f, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, EmptyFileIsThePaperSanitySetup) {
  TempDir dir;
  const Scenario s = load_scenario(dir.write("empty.yaml", "{}\n"));
  EXPECT_EQ(s.name, "empty");
  EXPECT_EQ(s.dim(), 2u);
  EXPECT_EQ(s.steps, 300);
  EXPECT_EQ(s.target, Eigen::Vector2d(1.0, 0.6));
  EXPECT_EQ(std::get<LinearDsSpec>(s.plant.model).attractor, Eigen::Vector2d(0.6, 0.2));
  EXPECT_EQ(std::get<LinearDsSpec>(s.plant.model).a, -2.0 * Eigen::Matrix2d::Identity());
  EXPECT_EQ(controller_type(s.controller), "pma");
  EXPECT_EQ(std::get<PmaParams>(s.controller).gains.front(), (PmaGains{1.0, 20.0, 100.0, 0.1}));
  EXPECT_EQ(s.reference_samples.cols(), 301);
  // exact DS reference, plain Euler: r_1 = h A (0 - xi_f) = 0.01 * 2 * (1, 0.6)
  EXPECT_NEAR(s.reference_samples(0, 1), 0.02, 1e-15);
  EXPECT_NEAR(s.reference_samples(1, 1), 0.012, 1e-15);
  EXPECT_TRUE(s.schedule->empty());
}

TEST(Scenario, StepsAreRoundedFromTFinal) {
  TempDir dir;
  EXPECT_EQ(load_scenario(dir.write("a.yaml", "h: 0.001\nt_final: 2.0\n")).steps, 2000);
  EXPECT_EQ(load_scenario(dir.write("b.yaml", "h: 0.1\nt_final: 0.3\n")).steps, 3);  // 0.3/0.1 = 2.9999999999999996
}

TEST(Scenario, ResolvedJsonLoadsBackToTheSameScenario) {
  TempDir dir;
  const auto f = dir.write("full.yaml", R"(
name: full
h: 0.01
t_final: 2.5
target: [1.0, 0.6]
reference: {type: minimum_jerk, duration: 1.5}
controller:
  type: pma
  per_axis: [{kp: 2}, {ki: 5}]
  integral: trapezoidal
disturbances:
  - {profile: log, window: [1.74, 1.81], axes: [1], semantics: abs}
  - {profile: noise, window: [0.5, 0.6], stddev: 0.01, seed: 3}
)");
  const Scenario s = load_scenario(f);
  const nlohmann::json resolved = scenario_to_json(s);
  EXPECT_EQ(resolved["controller"]["per_axis"][0]["kp"], 2.0);
  EXPECT_EQ(resolved["controller"]["per_axis"][1]["kp"], 1.0);  // the shared default fills the other keys
  const auto back = dir.write("resolved.yaml", resolved.dump());
  const Scenario again = load_scenario(back);
  EXPECT_EQ(scenario_to_json(again).dump(), resolved.dump());
  EXPECT_EQ(again.reference_samples, s.reference_samples);
}

TEST(Scenario, OverridesChangeTheScenario) {
  TempDir dir;
  const auto f = dir.write("s.yaml", "controller: {type: pma, kp: 1}\n");
  const Scenario s = load_scenario(f, {"controller.kp=3", "xi0=[0.1, 0.2]", "controller.decay_clock=time"});
  EXPECT_EQ(std::get<PmaParams>(s.controller).gains.front().kp, 3.0);
  EXPECT_EQ(s.xi0, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(std::get<PmaParams>(s.controller).decay_clock, PmaDecayClock::time);
}

TEST(Scenario, BadInputsNameFileKeyAndExpectation) {
  TempDir dir;
  // unknown keys, at the top and nested
  EXPECT_THAT(load_error(dir.write("u1.yaml", "hh: 0.01\n")),
              HasSubstr("u1.yaml:1: hh: unknown key; expected one of:"));
  EXPECT_THAT(load_error(dir.write("u2.yaml", "controller:\n  type: pma\n  kpp: 1\n")),
              HasSubstr("u2.yaml:3: controller.kpp: unknown key"));
  EXPECT_THAT(load_error(dir.write("u3.yaml", "controller: {type: clf, k_alpha: 1}\n")),
              HasSubstr("controller.k_alpha: unknown key"));  // keys belong to the chosen controller
  // wrong types
  EXPECT_THAT(load_error(dir.write("t1.yaml", "controller:\n  kp: fast\n")),
              HasSubstr("t1.yaml:2: controller.kp: expected a number, got 'fast'"));
  EXPECT_THAT(load_error(dir.write("t2.yaml", "controller: {type: mpc}\n")),
              HasSubstr("controller.type: expected one of pma | clf | ipi | pid | open_loop, got 'mpc'"));
  EXPECT_THAT(load_error(dir.write("t3.yaml", "plant: 3\n")), HasSubstr("plant: expected a mapping"));
  // out of range
  EXPECT_THAT(load_error(dir.write("r1.yaml", "plant: {mu: 1.5}\n")),
              HasSubstr("r1.yaml:1: plant.mu: expected a number in [0, 1], got '1.5'"));
  EXPECT_THAT(load_error(dir.write("r2.yaml", "h: -0.01\n")), HasSubstr("h: expected a step > 0"));
  EXPECT_THAT(load_error(dir.write("r3.yaml", "controller: {type: clf, rho0: -1}\n")),
              HasSubstr("controller.rho0: expected a number >= 0"));
  EXPECT_THAT(load_error(dir.write("r4.yaml", "plant: {a: [[0, 1], [-1, 0]]}\n")),
              HasSubstr("plant.a: expected a Hurwitz matrix"));
  EXPECT_THAT(load_error(dir.write("r5.yaml", "disturbances: [{profile: linear, window: [1.8, 1.7]}]\n")),
              HasSubstr("disturbances.0.window: expected [t_alpha, t_beta] with 0 <= t_alpha < t_beta"));
  EXPECT_THAT(load_error(dir.write("r6.yaml",
                                   "disturbances: [{profile: log, window: [1.74, 1.81], "
                                   "semantics: strict}]\n")),
              HasSubstr("ln(-2.3506) at step 178"));
  // dimension mismatches
  EXPECT_THAT(load_error(dir.write("d1.yaml", "xi0: [0, 0, 0]\n")),
              HasSubstr("xi0: expected a list of 2 finite numbers, got a list of 3"));
  EXPECT_THAT(load_error(dir.write("d2.yaml", "plant: {a: [[-1, 0, 0], [0, -1, 0], [0, 0, -1]]}\n")),
              HasSubstr("plant.a: expected a list of 2 rows of 2 finite numbers"));
  EXPECT_THAT(load_error(dir.write("d3.yaml", "disturbances: [{profile: step, window: [1, 2], axes: [2]}]\n")),
              HasSubstr("disturbances.0.axes: expected axis indices in [0, 2)"));
  EXPECT_THAT(load_error(dir.write("d4.yaml", "target: [1, 0.6, 0.3]\n")),
              HasSubstr("plant.attractor: expected a list of 3 finite numbers (required)"));
  // missing files
  EXPECT_THAT(load_error(dir.write("f1.yaml", "reference: {type: csv, path: nowhere.csv}\n")),
              HasSubstr("reference.path: expected a reference CSV"));
  EXPECT_THAT(load_error(dir.write("f2.yaml", "plant: {model: gmr, demonstrations: nowhere.csv}\n")),
              HasSubstr("plant.demonstrations: expected a readable demonstrations file"));
  EXPECT_THAT(load_error(dir.path() / "absent.yaml"), HasSubstr("absent.yaml: expected a readable YAML file"));
  // overrides are named as the source
  EXPECT_THAT(load_error(dir.write("o.yaml", "{}\n"), {"controller.ki=x"}),
              HasSubstr("--set controller.ki=x: controller.ki: expected a number, got 'x'"));
  EXPECT_THAT(load_error(dir.write("o2.yaml", "{}\n"), {"controller.kii=1"}),
              HasSubstr("--set controller.kii=1: controller.kii: unknown key"));
}

TEST(Scenario, CsvReferenceIsResampled) {
  TempDir dir;
  dir.write("ref.csv", "t,x0,x1\n0,0,0\n0.02,0.2,0.4\n");
  const Scenario s = load_scenario(dir.write("s.yaml", "t_final: 0.03\nreference: {type: csv, path: ref.csv}\n"));
  ASSERT_EQ(s.reference_samples.cols(), 4);
  EXPECT_NEAR(s.reference_samples(0, 1), 0.1, 1e-15);  // halfway between the two rows
  EXPECT_NEAR(s.reference_samples(1, 1), 0.2, 1e-15);
  EXPECT_EQ(s.reference_samples(1, 3), 0.4);  // past the end: held
  dir.write("bad.csv", "t,x0\n0,0\n");
  EXPECT_THAT(load_error(dir.write("b.yaml", "reference: {type: csv, path: bad.csv}\n")),
              HasSubstr("reference.path: expected a CSV with columns t, x0 .. x1"));
}

TEST(Scenario, MakesEveryController) {
  TempDir dir;
  for (const std::string type : {"pma", "clf", "ipi", "pid", "open_loop"}) {
    const Scenario s = load_scenario(dir.write(type + ".yaml", "controller: {type: " + type + "}\n"));
    EXPECT_EQ(make_controller(s)->name(), type);
    EXPECT_EQ(make_plant(s).dim(), 2u);
  }
}

// A resolved scenario travels as JSON, which holds UTF-8 only: a data file in a folder whose name is not UTF-8
// (Latin-1 "é" = 0xE9) is refused at load, naming the file, the key and the byte, instead of failing later where
// the JSON is written.
TEST(Scenario, AFilePathThatIsNotUtf8IsRefusedNamingTheKey) {
  TempDir dir;
  const std::filesystem::path folder = dir.path() / "caf\xE9";
  std::filesystem::create_directories(folder);
  std::ofstream(folder / "values.csv") << "1\n2\n3\n4\n5\n6\n7\n8\n9\n10\n11\n12\n";
  const std::filesystem::path file = folder / "s.yaml";
  std::ofstream(file) << "disturbances:\n  - {profile: values, path: values.csv, window: [1.0, 1.1]}\n";
  const std::string error = load_error(file);
  EXPECT_THAT(error, HasSubstr("disturbances.0.path"));
  EXPECT_THAT(error, HasSubstr("expected a file path in UTF-8"));
  EXPECT_THAT(error, HasSubstr("caf is followed by the byte 0xE9"));
  // The same file in a UTF-8 folder ("é" = 0xC3 0xA9) loads, and its resolved JSON keeps the path.
  const std::filesystem::path good = dir.path() / "caf\xC3\xA9";
  std::filesystem::create_directories(good);
  std::filesystem::copy_file(folder / "values.csv", good / "values.csv");
  std::filesystem::copy_file(file, good / "s.yaml");
  const Scenario s = load_scenario(good / "s.yaml");
  EXPECT_THAT(scenario_to_json(s).dump(), HasSubstr("caf\xC3\xA9/values.csv"));
}

}  // namespace
}  // namespace pma
