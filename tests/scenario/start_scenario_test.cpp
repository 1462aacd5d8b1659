// The self-contained START (docs/dds.md, "START"): a scenario's files travel as data, the GMR model as its fitted
// mixture, bit for bit, and a START that names files is refused without opening them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "episode/episode.hpp"
#include "plant/core/gmr_ds.hpp"
#include "scenario/demonstration_io.hpp"
#include "scenario/gmr_model.hpp"
#include "scenario/scenario.hpp"
#include "tests/support/demonstrations.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_support::TempDir;
using testing_support::write_linear_ds_demonstrations;

/// Every double of `a` and `b` has the same bits.
void expect_same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a.data()[i]), std::bit_cast<std::uint64_t>(b.data()[i]))
        << what << " entry " << i << ": " << a.data()[i] << " vs " << b.data()[i];
  }
}

void expect_same_mixture(const GaussianMixture& a, const GaussianMixture& b) {
  ASSERT_EQ(a.weights.size(), b.weights.size());
  for (std::size_t k = 0; k < a.weights.size(); ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.weights[k]), std::bit_cast<std::uint64_t>(b.weights[k])) << k;
    expect_same_bits(a.means[k], b.means[k], "mean " + std::to_string(k));
    expect_same_bits(a.covariances[k], b.covariances[k], "covariance " + std::to_string(k));
  }
}

/// The model text read back through the scenario reader's YAML (a START's scenario is parsed the same way).
GmrDs model_from_text(const std::string& text, std::size_t d) {
  ConfigSource source;
  const YAML::Node root = load_yaml_text(text, "model", source);
  ConfigMap m(root, "", std::make_shared<const ConfigSource>(source));
  return gmr_model_from_config(m, d);
}

std::string model_error(const std::string& text, std::size_t d) {
  try {
    (void)model_from_text(text, d);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(GmrModel, AFittedModelRoundTripsBitForBitAndEvaluatesTheSame) {
  TempDir dir;
  write_linear_ds_demonstrations(dir.path() / "demos.csv");
  GmmFitOptions options;
  options.components = 3;
  const GmrDs fitted = GmrDs::fit(load_demonstrations(dir.path() / "demos.csv"), options);
  const std::string text = gmr_model_to_json(fitted).dump();
  const GmrDs back = model_from_text(text, 2);
  expect_same_mixture(back.mixture(), fitted.mixture());
  EXPECT_EQ(gmr_model_to_json(back).dump(), text);
  for (const auto& xi : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.31, -0.7), Eigen::Vector2d(0.6, 0.2)}) {
    Eigen::Vector2d a;
    Eigen::Vector2d b;
    fitted.evaluate({xi.data(), 2}, {a.data(), 2});
    back.evaluate({xi.data(), 2}, {b.data(), 2});
    expect_same_bits(a, b, "f_hat");
  }
}

TEST(GmrModel, DoublesWithoutAShortDecimalFormComeBackExactly) {
  // 1/3, 0.1 + 0.2, the smallest normal and subnormal numbers, the largest double and -0: every one has to read back
  // to its own bits, not to a neighbour.
  GaussianMixture m;
  m.weights = {1.0 / 3.0, 2.0 / 3.0};
  Eigen::VectorXd mean0(2);
  mean0 << 0.1 + 0.2, -0.0;
  Eigen::VectorXd mean1(2);
  mean1 << 2.2250738585072014e-308, 4.9406564584124654e-324;
  m.means = {mean0, mean1};
  Eigen::MatrixXd cov(2, 2);
  cov << 1.0 / 7.0, 1e-17, 1e-17, 1.7976931348623157e308;
  m.covariances = {cov, Eigen::MatrixXd(Eigen::MatrixXd::Identity(2, 2) * (1.0 / 3.0))};
  const GmrDs model(m, 1);
  const GmrDs back = model_from_text(gmr_model_to_json(model).dump(), 1);
  expect_same_mixture(back.mixture(), model.mixture());
}

TEST(GmrModel, ABadModelIsRefusedNamingTheKey) {
  const std::string one = R"("components": [{"prior": 1, "mean": [0, 0], "covariance": [[1, 0], [0, 1]]}])";
  EXPECT_EQ(model_error("{\"dim\": 1, " + one + "}", 1), "no error");
  EXPECT_THAT(model_error("{\"dim\": 2, " + one + "}", 1), HasSubstr("dim: expected the scenario's dimension 1"));
  EXPECT_THAT(model_error("{\"dim\": 2, " + one + "}", 2), HasSubstr("components.0.mean: expected"));
  EXPECT_THAT(model_error(R"({"dim": 1, "components": []})", 1), HasSubstr("components: expected a list of 1 to 256"));
  EXPECT_THAT(model_error(R"({"dim": 1, "components": [{"prior": 1, "mean": [0, 0], "covariance": [[1, 0], [0, 1]],)"
                          R"( "extra": 1}]})",
                          1),
              HasSubstr("extra"));
  EXPECT_THAT(
      model_error(R"({"dim": 1, "components": [{"prior": 0.5, "mean": [0, 0], "covariance": [[1, 0], [0, 1]]}]})", 1),
      HasSubstr("components: expected a mixture GMR can regress on"));
}

/// A scenario with every file-borne datum: a GMR plant, a CSV reference and a `values` disturbance.
struct FileBorneScenario {
  TempDir dir;
  fs::path scenario;
  FileBorneScenario() {
    write_linear_ds_demonstrations(dir.path() / "demos.csv");
    std::ofstream(dir.path() / "reference.csv") << "t,x0,x1\n0,0,0\n0.5,0.7,0.3\n1.5,1,0.6\n";
    std::ofstream(dir.path() / "values.csv") << "d\n0.25\n-0.5\n0.125\n";
    scenario = dir.write("files.yaml",
                         "name: files\nt_final: 1\n"
                         "plant: {model: gmr, demonstrations: demos.csv, components: 3, seed: 2}\n"
                         "reference: {type: csv, path: reference.csv}\n"
                         "controller: {type: pma}\n"
                         "disturbances:\n  - {profile: values, path: values.csv, window: [0.2, 0.24]}\n");
  }
};

EpisodeResult episode_of(const Scenario& s) {
  DsPlant plant = make_plant(s);
  const auto controller = make_controller(s);
  return run_episode(plant, *controller, s.reference_samples, *s.schedule, s.target);
}

TEST(StartScenario, CarriesEveryFileAsDataAndBuildsTheSameRunWithTheFilesDeleted) {
  FileBorneScenario f;
  const Scenario original = load_scenario(f.scenario);
  const std::string text = start_scenario_text(original);
  fs::remove_all(f.dir.path());  // nothing left to open
  EXPECT_THAT(text, Not(HasSubstr(f.dir.path().string())));
  EXPECT_THAT(text, Not(HasSubstr("\"path\"")));
  EXPECT_THAT(text, Not(HasSubstr("\"demonstrations\"")));

  const Scenario started = load_start_scenario(text, "files-run");
  expect_same_mixture(dynamic_cast<const GmrDs&>(*started.model).mixture(),
                      dynamic_cast<const GmrDs&>(*original.model).mixture());
  expect_same_bits(started.reference_samples, original.reference_samples, "reference");
  // The values profile: rows 0.25, -0.5, 0.125 at the window's steps 21..23 (strict), 0 elsewhere.
  for (std::int64_t k = 0; k < original.steps; ++k) {
    std::vector<double> a(2);
    std::vector<double> b(2);
    original.schedule->value(k, a);
    started.schedule->value(k, b);
    EXPECT_EQ(a, b) << k;
    const double expected = k == 21 ? 0.25 : k == 22 ? -0.5 : k == 23 ? 0.125 : 0.0;
    EXPECT_EQ(b, std::vector<double>(2, expected)) << k;
  }
  const EpisodeResult a = episode_of(original);
  const EpisodeResult b = episode_of(started);
  expect_same_bits(b.trajectory.xi, a.trajectory.xi, "trajectory");
  expect_same_bits(b.trajectory.u, a.trajectory.u, "commands");
  EXPECT_EQ(std::bit_cast<std::uint64_t>(b.metrics.ise), std::bit_cast<std::uint64_t>(a.metrics.ise));
  // A run's record (scenario_to_json of the scenario a participant built) carries the data too, and reads back.
  const std::string record = scenario_to_json(started).dump();
  EXPECT_EQ(record, text);
  EXPECT_EQ(start_scenario_text(load_start_scenario(record, "again")), text);
}

TEST(StartScenario, AStartThatNamesFilesIsRefusedWithoutOpeningThem) {
  FileBorneScenario f;
  const nlohmann::json paths = scenario_to_json(load_scenario(f.scenario));  // a START with paths
  fs::remove_all(f.dir.path());
  auto error = [](const nlohmann::json& j) {
    try {
      (void)load_start_scenario(j.dump(), "old");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // Refused for what it is, not for a file that is missing: the plant's first.
  EXPECT_THAT(error(paths), HasSubstr("plant.demonstrations: expected no file path in a START's scenario but the data "
                                      "itself (plant.fitted): a participant builds its run from START alone"));
  nlohmann::json reference = paths;
  reference["plant"] = nlohmann::json::object();
  EXPECT_THAT(error(reference), HasSubstr("reference.path: expected no file path in a START's scenario but the data "
                                          "itself (reference.samples)"));
  nlohmann::json values = reference;
  values["reference"] = nlohmann::json{{"type", "minimum_jerk"}};
  EXPECT_THAT(error(values), HasSubstr("disturbances.0.path: expected no file path in a START's scenario but the data "
                                       "itself (rows)"));
  values["disturbances"] = nlohmann::json::array();
  EXPECT_EQ(error(values), "no error");
}

TEST(StartScenario, DataAndAPathForOneKeyAreRefused) {
  FileBorneScenario f;
  nlohmann::json j = nlohmann::json::parse(start_scenario_text(load_scenario(f.scenario)));
  nlohmann::json both = j;
  both["plant"]["demonstrations"] = "demos.csv";
  EXPECT_THROW((void)load_start_scenario(both.dump(), "both"), ConfigError);
  both = j;
  both["reference"]["path"] = "reference.csv";
  EXPECT_THROW((void)load_start_scenario(both.dump(), "both"), ConfigError);
  nlohmann::json samples = j;
  samples["reference"]["samples"].erase(0);  // N points instead of N + 1
  try {
    (void)load_start_scenario(samples.dump(), "short");
    ADD_FAILURE() << "a reference of N points was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("reference.samples: expected a list of 101 rows of 2 finite numbers"));
  }
}

TEST(StartScenario, ATooLargeStartIsRefusedBeforeSendingAndOnReceipt) {
  TempDir dir;
  std::ofstream(dir.path() / "reference.csv") << "t,x0,x1\n0,0,0\n200,1,0.6\n";
  // 200 001 samples of 2 numbers of ~18 characters: more than 4 MiB.
  const Scenario s = load_scenario(
      dir.write("long.yaml", "name: long\nh: 0.001\nt_final: 200\nreference: {type: csv, path: reference.csv}\n"));
  try {
    (void)start_scenario_text(s);
    ADD_FAILURE() << "a START above the limit was made";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario long: its START (the resolved scenario with its data) would have "));
    EXPECT_THAT(e.what(), HasSubstr("bytes, more than the limit of 4194304"));
  }
  try {
    (void)load_start_scenario(std::string(kMaxStartScenarioBytes + 1, ' '), "huge");
    ADD_FAILURE() << "a START above the limit was parsed";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "huge: expected a START scenario of at most 4194304 bytes, got 4194305");
  }
}

}  // namespace
}  // namespace pma
