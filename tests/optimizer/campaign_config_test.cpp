// The campaign file of `pma optimize campaign.yaml`: the shipped examples, expansion, defaults, the JSON form, and
// one ConfigError naming file:line and key for every kind of mistake.
#include "optimizer/tuning/campaign_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "config/config_error.hpp"
#include "tests/support/demonstrations.hpp"
#include "tests/support/test_files.hpp"

namespace pma::optimizer {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing_support::TempDir;
using testing_support::write_linear_ds_demonstrations;

const fs::path kScenarios = fs::path(PMA_SOURCE_DIR) / "scenarios";

std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

std::vector<std::string> ids(const CampaignConfig& c) {
  std::vector<std::string> out;
  for (const StudyConfig& s : c.studies) out.push_back(s.id);
  return out;
}

/// A folder with a PMA scenario (s.yaml) and a second one (t.yaml, name tee) beside the campaign files.
class CampaignFiles {
 public:
  CampaignFiles() {
    dir_.write("s.yaml",
               "name: ess\nt_final: 0.5\ncontroller: {type: pma, kp: 1, ki: 20, k_alpha: 100, k_beta: 0.1}\n");
    dir_.write("t.yaml", "name: tee\nt_final: 0.4\n");
  }
  [[nodiscard]] fs::path write(const std::string& text) const { return dir_.write("campaign.yaml", text); }
  [[nodiscard]] const fs::path& path() const { return dir_.path(); }

 private:
  TempDir dir_;
};

// ---------------------------------------------------------------------------------------------------------------
// The shipped examples

TEST(CampaignConfig, ShippedPaperTuningIsTheNineStudiesOfThePaperExperiment) {
  const fs::path file = kScenarios / "campaigns" / "paper_tuning.yaml";
  ASSERT_TRUE(is_campaign_file(file));
  const CampaignConfig c = read_campaign_config(file);
  EXPECT_EQ(c.file, file);
  EXPECT_EQ(c.settings.name, "paper_tuning");
  EXPECT_EQ(c.settings.workers, -1);
  EXPECT_EQ(c.settings.concurrent_studies, 0);
  EXPECT_EQ(c.settings.request_timeout_s, 30.0);
  EXPECT_EQ(c.settings.worker_timeout_s, 3.0);
  EXPECT_EQ(c.settings.capacity, 2);

  const std::vector<std::string> expected_ids = {
      "multistart_bfo-s1", "multistart_bfo-s2", "multistart_bfo-s3", "bfo",       "LN_SBPLX",
      "LN_NELDERMEAD",     "GN_DIRECT_L",       "GN_CRS2_LM",        "G_MLSL_LDS"};
  const std::vector<Algorithm> expected_algorithms = {
      Algorithm::multistart_bfo, Algorithm::multistart_bfo, Algorithm::multistart_bfo, Algorithm::bfo,
      Algorithm::ln_sbplx,       Algorithm::ln_neldermead,  Algorithm::gn_direct_l,    Algorithm::gn_crs2_lm,
      Algorithm::g_mlsl_lds};
  const std::vector<std::uint64_t> expected_seeds = {1, 2, 3, 1, 1, 1, 1, 1, 1};
  ASSERT_EQ(ids(c), expected_ids);
  const std::vector<Parameter> bounds = {
      {"kp", 0.01, 100.0, true}, {"ki", 0.1, 2000.0, true}, {"k_alpha", 1.0, 1e4, true}, {"k_beta", 1e-3, 10.0, true}};
  for (std::size_t i = 0; i < c.studies.size(); ++i) {
    const StudyConfig& s = c.studies[i];
    EXPECT_EQ(s.tuning.options.algorithm, expected_algorithms[i]) << s.id;
    EXPECT_EQ(s.tuning.options.seed, expected_seeds[i]) << s.id;
    EXPECT_EQ(s.tuning.options.stop.max_evaluations, 300) << s.id;
    EXPECT_EQ(s.tuning.parameters, bounds) << s.id;
    EXPECT_EQ(s.backend, Backend::inproc) << s.id;
    EXPECT_EQ(s.scenario.name, "03_pma_reference_1") << s.id;
    EXPECT_EQ(fs::path(s.scenario_file), (kScenarios / "03_pma_reference_1.yaml").lexically_normal()) << s.id;
    EXPECT_EQ(std::get<PmaParams>(s.scenario.controller).gains.front().ki, 20.0) << s.id;
  }
}

TEST(CampaignConfig, ShippedDdsCheckIsOneStudyOnBothBackends) {
  const fs::path file = kScenarios / "campaigns" / "dds_check.yaml";
  ASSERT_TRUE(is_campaign_file(file));
  const CampaignConfig c = read_campaign_config(file);
  EXPECT_EQ(c.settings.name, "dds_check");
  ASSERT_EQ(ids(c), (std::vector<std::string>{"check-inproc", "check-dds"}));
  EXPECT_EQ(c.studies[0].backend, Backend::inproc);
  EXPECT_EQ(c.studies[1].backend, Backend::dds);
  for (const StudyConfig& s : c.studies) {
    EXPECT_EQ(s.tuning.options.stop.max_evaluations, 30) << s.id;
    EXPECT_EQ(s.scenario.name, "03_pma_reference_1") << s.id;
  }
  // Everything but the backend is the same, so the two histories must agree.
  nlohmann::json a = to_json(c.studies[0]);
  nlohmann::json b = to_json(c.studies[1]);
  a.erase("id");
  a.erase("backend");
  b.erase("id");
  b.erase("backend");
  EXPECT_EQ(a, b);
}

TEST(CampaignConfig, ScenariosAreNotCampaigns) {
  EXPECT_FALSE(is_campaign_file(kScenarios / "03_pma_reference_1.yaml"));
  TempDir dir;
  EXPECT_FALSE(is_campaign_file(dir.write("list.yaml", "- 1\n- 2\n")));
  EXPECT_THAT(config_error([&] { (void)is_campaign_file(dir.path() / "nowhere.yaml"); }), HasSubstr("nowhere.yaml"));
  const fs::path broken = dir.write("broken.yaml", "studies: [\n");
  EXPECT_THAT(config_error([&] { (void)is_campaign_file(broken); }), HasSubstr(broken.string() + ":"));
}

TEST(Backend, NamesRoundTrip) {
  for (const Backend b : {Backend::inproc, Backend::dds}) EXPECT_EQ(parse_backend(to_string(b)), b);
  EXPECT_EQ(to_string(Backend::inproc), "inproc");
  EXPECT_EQ(to_string(Backend::dds), "dds");
  EXPECT_FALSE(parse_backend("DDS"));
  EXPECT_FALSE(parse_backend(""));
}

TEST(CampaignConfig, IdRules) {
  EXPECT_TRUE(is_valid_id("a"));
  EXPECT_TRUE(is_valid_id("LN_SBPLX-s1.x"));
  EXPECT_TRUE(is_valid_id(std::string(48, 'x')));
  EXPECT_FALSE(is_valid_id(std::string(49, 'x')));
  EXPECT_FALSE(is_valid_id(""));
  EXPECT_FALSE(is_valid_id(".."));
  EXPECT_FALSE(is_valid_id("a b"));
  EXPECT_FALSE(is_valid_id("a/b"));
}

// ---------------------------------------------------------------------------------------------------------------
// Expansion and defaults

TEST(CampaignConfig, ListsExpandToTheCartesianProductInOrder) {
  CampaignFiles files;
  const CampaignConfig c = read_campaign_config(files.write(R"(studies:
  - name: ms
    scenario: [s.yaml, t.yaml]
    algorithm: [bfo, ln_sbplx]
    seed: [1, 2]
    backend: [inproc, dds]
  - scenario: s.yaml
    algorithm: [GN_DIRECT_L, LN_BOBYQA]
  - scenario: s.yaml
  - name: one
    scenario: [t.yaml]
    seed: 5
)"));
  const std::vector<std::string> expected = {"ms-bfo-ess-s1-inproc",
                                             "ms-bfo-ess-s1-dds",
                                             "ms-bfo-ess-s2-inproc",
                                             "ms-bfo-ess-s2-dds",
                                             "ms-LN_SBPLX-ess-s1-inproc",
                                             "ms-LN_SBPLX-ess-s1-dds",
                                             "ms-LN_SBPLX-ess-s2-inproc",
                                             "ms-LN_SBPLX-ess-s2-dds",
                                             "ms-bfo-tee-s1-inproc",
                                             "ms-bfo-tee-s1-dds",
                                             "ms-bfo-tee-s2-inproc",
                                             "ms-bfo-tee-s2-dds",
                                             "ms-LN_SBPLX-tee-s1-inproc",
                                             "ms-LN_SBPLX-tee-s1-dds",
                                             "ms-LN_SBPLX-tee-s2-inproc",
                                             "ms-LN_SBPLX-tee-s2-dds",
                                             "GN_DIRECT_L",
                                             "LN_BOBYQA",
                                             "multistart_bfo",
                                             "one-tee"};
  ASSERT_EQ(ids(c), expected);
  // The values behind the ids.
  const StudyConfig& s = c.studies[13];  // ms-LN_SBPLX-tee-s1-dds
  EXPECT_EQ(s.scenario.name, "tee");
  EXPECT_EQ(fs::path(s.scenario_file), (files.path() / "t.yaml").lexically_normal());
  EXPECT_EQ(s.tuning.options.algorithm, Algorithm::ln_sbplx);
  EXPECT_EQ(s.tuning.options.seed, 1u);
  EXPECT_EQ(s.backend, Backend::dds);
  EXPECT_EQ(c.studies[16].tuning.options.algorithm, Algorithm::gn_direct_l);
  EXPECT_EQ(c.studies[17].tuning.options.algorithm, Algorithm::ln_bobyqa);
  EXPECT_EQ(c.studies[18].tuning.options.algorithm, Algorithm::multistart_bfo);
  EXPECT_EQ(c.studies[18].tuning.options.stop.max_evaluations, 1000);  // default_tuning_config()
  EXPECT_EQ(c.studies[18].backend, Backend::inproc);
  EXPECT_EQ(c.studies[19].tuning.options.seed, 5u);
  EXPECT_EQ(c.settings.name, "campaign");  // the file's stem
  EXPECT_EQ(c.settings.workers, -1);
  EXPECT_EQ(c.settings.capacity, 2);
}

TEST(CampaignConfig, DefaultsApplyToEveryStudyAndEachStudyOverridesThem) {
  CampaignFiles files;
  const CampaignConfig c = read_campaign_config(files.write(R"(campaign:
  name: my.campaign
  workers: 0
  concurrent_studies: 3
  request_timeout: 12.5
  worker_timeout: 0.5
  capacity: 16
defaults:
  scenario: s.yaml
  backend: dds
  algorithm: bfo
  seed: 4
  set: [controller.kp=3]
  optimizer:
    max_evaluations: 50
    f_rel_tol: 1.0e-6
    parameters: [{name: kp, min: 0.1, max: 10, log: true}]
    bfo: {shrink: 0.5}
studies:
  - name: inherits
  - name: overrides
    scenario: t.yaml
    backend: inproc
    algorithm: LN_COBYLA
    seed: 8
    set: []
    optimizer:
      max_evaluations: 70
      parameters: [{name: ki, min: 1, max: 100}, {name: k_beta, min: 0.01, max: 1, log: true}]
  - name: own_optimizer_keys
    optimizer: {algorithm: LN_NELDERMEAD, seed: 9, nlopt: {initial_step: 0.3}}
)"));
  EXPECT_EQ(c.settings.name, "my.campaign");
  EXPECT_EQ(c.settings.workers, 0);
  EXPECT_EQ(c.settings.concurrent_studies, 3);
  EXPECT_EQ(c.settings.request_timeout_s, 12.5);
  EXPECT_EQ(c.settings.worker_timeout_s, 0.5);
  EXPECT_EQ(c.settings.capacity, 16);
  ASSERT_EQ(ids(c), (std::vector<std::string>{"inherits", "overrides", "own_optimizer_keys"}));

  const StudyConfig& inherits = c.studies[0];
  EXPECT_EQ(inherits.scenario.name, "ess");
  EXPECT_EQ(std::get<PmaParams>(inherits.scenario.controller).gains.front().kp, 3.0);  // defaults.set
  EXPECT_EQ(inherits.backend, Backend::dds);
  EXPECT_EQ(inherits.tuning.options.algorithm, Algorithm::bfo);
  EXPECT_EQ(inherits.tuning.options.seed, 4u);
  EXPECT_EQ(inherits.tuning.options.stop.max_evaluations, 50);
  EXPECT_EQ(inherits.tuning.options.stop.f_rel_tol, 1e-6);
  EXPECT_EQ(inherits.tuning.options.bfo.shrink, 0.5);
  EXPECT_EQ(inherits.tuning.parameters, (std::vector<Parameter>{{"kp", 0.1, 10.0, true}}));

  const StudyConfig& overrides = c.studies[1];
  EXPECT_EQ(overrides.scenario.name, "tee");
  // set: [] replaces the defaults' set
  EXPECT_EQ(std::get<PmaParams>(overrides.scenario.controller).gains.front().kp, 1.0);
  EXPECT_EQ(overrides.backend, Backend::inproc);
  EXPECT_EQ(overrides.tuning.options.algorithm, Algorithm::ln_cobyla);
  EXPECT_EQ(overrides.tuning.options.seed, 8u);
  EXPECT_EQ(overrides.tuning.options.stop.max_evaluations, 70);
  EXPECT_EQ(overrides.tuning.options.stop.f_rel_tol, 1e-6);  // the defaults' keys it does not give stay
  EXPECT_EQ(overrides.tuning.options.bfo.shrink, 0.5);
  EXPECT_EQ(overrides.tuning.parameters,
            (std::vector<Parameter>{{"ki", 1.0, 100.0, false}, {"k_beta", 0.01, 1.0, true}}));

  // optimizer.algorithm / optimizer.seed of the study win over the inherited shorthands.
  const StudyConfig& own = c.studies[2];
  EXPECT_EQ(own.tuning.options.algorithm, Algorithm::ln_neldermead);
  EXPECT_EQ(own.tuning.options.seed, 9u);
  EXPECT_EQ(own.tuning.options.nlopt.initial_step, 0.3);
  EXPECT_EQ(own.tuning.options.stop.max_evaluations, 50);
  EXPECT_EQ(own.backend, Backend::dds);
}

TEST(CampaignConfig, AbsoluteScenarioPathsAndAStringSet) {
  CampaignFiles files;
  const fs::path s = kScenarios / "04_pma_reference_2.yaml";
  const CampaignConfig c =
      read_campaign_config(files.write("studies:\n  - {scenario: " + s.string() + ", set: controller.k_beta=0.5}\n"));
  ASSERT_EQ(c.studies.size(), 1u);
  EXPECT_EQ(fs::path(c.studies[0].scenario_file), s.lexically_normal());
  EXPECT_EQ(c.studies[0].scenario.name, "04_pma_reference_2");
  EXPECT_EQ(std::get<PmaParams>(c.studies[0].scenario.controller).gains.front().k_beta, 0.5);
}

// ---------------------------------------------------------------------------------------------------------------
// JSON

TEST(CampaignJson, StudyShapeIsExact) {
  const CampaignConfig c = read_campaign_config(kScenarios / "campaigns" / "paper_tuning.yaml");
  const StudyConfig& s = c.studies[4];
  const nlohmann::json j = to_json(s);
  ASSERT_EQ(j.size(), 5u);
  EXPECT_EQ(j.at("id"), "LN_SBPLX");
  EXPECT_EQ(j.at("scenario_file"), s.scenario_file);
  EXPECT_EQ(j.at("scenario"), scenario_to_json(s.scenario));
  EXPECT_EQ(j.at("backend"), "inproc");
  EXPECT_EQ(j.at("optimizer"), to_json(s.tuning));
  EXPECT_EQ(j.at("optimizer").at("algorithm"), "LN_SBPLX");
  EXPECT_EQ(j.at("optimizer").at("max_evaluations"), 300);
}

TEST(CampaignJson, StudiesRoundTripExactlyIncludingAGmrPlantAndDisturbances) {
  CampaignFiles files;
  write_linear_ds_demonstrations(files.path() / "demos.csv", 6);  // the stream's default precision
  std::ofstream(files.path() / "gmr.yaml")
      << "name: gmr_plant\nt_final: 1\nplant: {model: gmr, demonstrations: demos.csv, components: 3, seed: 2}\n"
         "reference: {type: minimum_jerk, duration: 0.8}\n"
         "controller: {type: pma, per_axis: [{kp: 1, ki: 20, k_alpha: 100, k_beta: 0.1},"
         " {kp: 2, ki: 10, k_alpha: 50, k_beta: 0.2}], integral: trapezoidal}\n";
  const CampaignConfig c = read_campaign_config(files.write(
      "campaign: {name: round_trip, workers: 3, request_timeout: 7.25}\n"
      "studies:\n"
      "  - name: gmr\n    scenario: gmr.yaml\n    backend: dds\n"
      "    optimizer: {algorithm: G_MLSL_LDS, seed: 11, max_time: 2.5, failure_penalty: 1.0e5,\n"
      "                parameters: [{name: k_alpha, min: 3, max: 300, log: true}, {name: kp, min: 0.1, max: 4}],\n"
      "                multistart: {starts: 3}, bfo: {expand: 1.5},\n"
      "                nlopt: {local_algorithm: LN_NELDERMEAD, population: 7}}\n"
      "  - name: disturbed\n    scenario: " +
      (kScenarios / "07_disturbance_log.yaml").string() +
      "\n    algorithm: multistart_bfo\n    optimizer: {bfo: {shrink: 0.3}}\n"));
  ASSERT_EQ(c.studies.size(), 2u);
  EXPECT_EQ(model_name(c.studies[0].scenario.plant.model), "gmr");
  EXPECT_EQ(std::get<PmaParams>(c.studies[0].scenario.controller).gains.size(), 2u);
  EXPECT_FALSE(c.studies[1].scenario.disturbances.empty());

  for (const StudyConfig& s : c.studies) {
    const nlohmann::json j = to_json(s);
    const StudyConfig back = study_from_json(j, "study.json");
    EXPECT_EQ(to_json(back), j) << s.id;
    // The loaded objects agree too, not only their JSON.
    EXPECT_EQ(back.id, s.id);
    EXPECT_EQ(back.scenario_file, s.scenario_file);
    EXPECT_EQ(back.backend, s.backend);
    EXPECT_EQ(back.tuning.parameters, s.tuning.parameters);
    EXPECT_EQ(back.tuning.options.algorithm, s.tuning.options.algorithm);
    EXPECT_EQ(back.tuning.options.seed, s.tuning.options.seed);
    EXPECT_EQ(back.scenario.reference_samples, s.scenario.reference_samples);
    // Also through the text form (what a file or a DDS sample carries).
    EXPECT_EQ(to_json(study_from_json(nlohmann::json::parse(j.dump(2)), "study.json")), j) << s.id;
  }
  // The GMR model is refitted from the same demonstrations and options: the same field.
  const Eigen::Vector2d x(0.3, -0.1);
  Eigen::Vector2d f1;
  Eigen::Vector2d f2;
  const StudyConfig back = study_from_json(to_json(c.studies[0]), "study.json");
  c.studies[0].scenario.model->evaluate({x.data(), 2}, {f1.data(), 2});
  back.scenario.model->evaluate({x.data(), 2}, {f2.data(), 2});
  EXPECT_EQ(f1, f2);

  const nlohmann::json cj = to_json(c);
  EXPECT_EQ(cj.at("name"), "round_trip");
  EXPECT_EQ(cj.at("file"), c.file.string());
  EXPECT_EQ(cj.at("settings"), (nlohmann::json{{"workers", 3},
                                               {"concurrent_studies", 0},
                                               {"request_timeout", 7.25},
                                               {"worker_timeout", 3.0},
                                               {"capacity", 2}}));
  ASSERT_EQ(cj.at("studies").size(), 2u);
  EXPECT_EQ(cj.at("studies")[0], to_json(c.studies[0]));
  const CampaignConfig cback = campaign_from_json(cj, "campaign.json");
  EXPECT_EQ(to_json(cback), cj);
  EXPECT_EQ(cback.file, c.file);
  EXPECT_EQ(cback.settings.workers, 3);
  EXPECT_EQ(cback.settings.request_timeout_s, 7.25);
}

TEST(CampaignJson, ShippedCampaignRoundTrips) {
  const CampaignConfig c = read_campaign_config(kScenarios / "campaigns" / "paper_tuning.yaml");
  const nlohmann::json j = to_json(c);
  EXPECT_EQ(to_json(campaign_from_json(j, "campaign.json")), j);
  EXPECT_EQ(to_json(campaign_from_json(nlohmann::json::parse(j.dump()), "campaign.json")), j);
}

TEST(CampaignJson, TuningRoundTrips) {
  TuningConfig t = default_tuning_config();
  t.options.algorithm = Algorithm::bfo;
  t.options.seed = 42;
  t.options.stop.x_rel_tol = 3e-5;
  t.options.bfo.inertia = 2;
  t.options.nlopt.local_max_evaluations = 17;
  t.parameters = {{"k_beta", 1e-3, 10.0, true}};
  const nlohmann::json j = to_json(t);
  const TuningConfig back = tuning_from_json(j, "tuning.json");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.options.bfo.inertia, 2u);
  EXPECT_EQ(back.parameters, t.parameters);
  EXPECT_THAT(config_error([] {
                (void)tuning_from_json({{"seeds", 1}}, "tuning.json");
              }),
              HasSubstr("tuning.json:1: optimizer.seeds: unknown key"));
  EXPECT_THAT(config_error([] {
                (void)tuning_from_json({{"seed", "x"}}, "tuning.json");
              }),
              HasSubstr("tuning.json:1: optimizer.seed: expected an integer"));
  EXPECT_THAT(config_error([] { (void)tuning_from_json(nlohmann::json::array(), "tuning.json"); }),
              HasSubstr("tuning.json"));
}

TEST(CampaignJson, InvalidJsonIsAConfigErrorNamingTheKey) {
  const CampaignConfig c = read_campaign_config(kScenarios / "campaigns" / "dds_check.yaml");
  const nlohmann::json study = to_json(c.studies[0]);
  {
    nlohmann::json j = study;
    j["extra"] = 1;
    EXPECT_THAT(config_error([&] { (void)study_from_json(j, "s.json"); }), HasSubstr("s.json:1: extra: unknown key"));
  }
  {
    nlohmann::json j = study;
    j["backend"] = "grpc";
    EXPECT_THAT(config_error([&] { (void)study_from_json(j, "s.json"); }),
                HasSubstr("s.json:1: backend: expected one of inproc | dds"));
  }
  {
    nlohmann::json j = study;
    j["id"] = "no spaces";
    EXPECT_THAT(config_error([&] { (void)study_from_json(j, "s.json"); }), HasSubstr("s.json:1: id: expected"));
  }
  {
    nlohmann::json j = study;
    j.erase("scenario");
    EXPECT_THAT(config_error([&] { (void)study_from_json(j, "s.json"); }), HasSubstr("s.json: scenario: expected"));
  }
  {
    nlohmann::json j = study;
    j["scenario"]["controller"] = {{"type", "open_loop"}};
    EXPECT_THAT(config_error([&] { (void)study_from_json(j, "s.json"); }),
                HasSubstr("expected a scenario whose controller is the PMA"));
  }
  {
    nlohmann::json j = to_json(c);
    j["studies"][1]["id"] = j["studies"][0]["id"];
    EXPECT_THAT(config_error([&] { (void)campaign_from_json(j, "c.json"); }),
                HasSubstr("c.json: studies.1.id: expected a unique study id"));
  }
  {
    nlohmann::json j = to_json(c);
    j["settings"]["capacity"] = 0;
    EXPECT_THAT(config_error([&] { (void)campaign_from_json(j, "c.json"); }),
                HasSubstr("c.json:1: settings.capacity: expected"));
  }
  {
    nlohmann::json j = to_json(c);
    j["studies"] = nlohmann::json::array();
    EXPECT_THAT(config_error([&] { (void)campaign_from_json(j, "c.json"); }), HasSubstr("c.json: studies: expected"));
  }
}

TEST(CampaignConfig, AStudysEmptySetReplacesTheDefaultsOverrides) {
  CampaignFiles files;
  const CampaignConfig c = read_campaign_config(
      files.write("defaults: {scenario: s.yaml, set: [controller.kp=2]}\nstudies: [{name: a}, {name: b, set: []}]\n"));
  ASSERT_EQ(ids(c), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(std::get<PmaParams>(c.studies[0].scenario.controller).gains.front().kp, 2.0);
  EXPECT_EQ(std::get<PmaParams>(c.studies[1].scenario.controller).gains.front().kp, 1.0);
}

// ---------------------------------------------------------------------------------------------------------------
// Errors: each names the file, the line and the dotted key.

struct ErrorCase {
  std::string what;
  std::string yaml;
  int line;
  std::string key;
  std::string also;  ///< another text the message must contain ("" for none)
};

TEST(CampaignConfigErrors, EveryMistakeNamesFileLineAndKey) {
  CampaignFiles files;
  const std::string clf = (kScenarios / "02_clf.yaml").string();
  std::string many_seeds = "[";
  for (int i = 0; i <= 256; ++i) many_seeds += (i == 0 ? "" : ", ") + std::to_string(i);
  many_seeds += "]";
  const std::vector<ErrorCase> cases = {
      {"missing studies", "campaign: {name: x}\n", 1, "studies", "required"},
      {"empty studies", "campaign: {name: x}\nstudies: []\n", 2, "studies", "non-empty"},
      {"studies not a list", "studies: {name: x}\n", 1, "studies", ""},
      {"unknown top-level key", "studies:\n  - scenario: s.yaml\nstudy: 1\n", 3, "study", "unknown key"},
      {"unknown campaign key", "campaign:\n  name: x\n  worker: 2\nstudies: [{scenario: s.yaml}]\n", 3,
       "campaign.worker", "unknown key"},
      {"unknown study key", "studies:\n  - scenario: s.yaml\n    seeds: [1, 2]\n", 3, "studies.0.seeds", "unknown key"},
      {"unknown defaults key", "defaults:\n  name: x\nstudies: [{scenario: s.yaml}]\n", 2, "defaults.name",
       "unknown key"},
      {"unknown optimizer key", "studies:\n  - scenario: s.yaml\n    optimizer:\n      max_evals: 3\n", 4,
       "studies.0.optimizer.max_evals", "unknown key"},
      {"bad backend", "studies:\n  - scenario: s.yaml\n    backend: grpc\n", 3, "studies.0.backend", "inproc | dds"},
      {"bad backend in a list", "studies:\n  - scenario: s.yaml\n    backend:\n      - inproc\n      - ros\n", 5,
       "studies.0.backend.1", "inproc | dds"},
      {"duplicate ids", "studies:\n  - {name: a, scenario: s.yaml}\n  - scenario: s.yaml\n    name: a\n", 4,
       "studies.1.name", "'a' is already the id of a study of studies.0"},
      {"duplicate ids by default names",
       "studies:\n  - {scenario: s.yaml, algorithm: bfo}\n  - {scenario: t.yaml, algorithm: BFO}\n", 3, "studies.1",
       "'bfo'"},
      {"duplicate ids in one list", "studies:\n  - {name: a, scenario: s.yaml, seed: [1, 1]}\n", 2, "studies.0.name",
       "(this entry)"},
      {"bad name", "studies:\n  - {name: a/b, scenario: s.yaml}\n", 2, "studies.0.name", ""},
      {"id too long", "studies:\n  - name: " + std::string(45, 'n') + "\n    scenario: s.yaml\n    seed: [1, 22]\n", 2,
       "studies.0.name", "s22"},
      {"min >= max",
       "studies:\n  - scenario: s.yaml\n    optimizer:\n      parameters:\n        - {name: kp, min: 2, max: 2}\n", 5,
       "studies.0.optimizer.parameters.0.max", "> min"},
      {"min >= max in defaults",
       "defaults:\n  optimizer:\n    parameters:\n      - {name: ki, min: 1, max: 1}\n      - {name: kp, min: 3, "
       "max: 1}\nstudies: [{scenario: s.yaml}]\n",
       4, "defaults.optimizer.parameters.0.max", ""},
      {"log min <= 0",
       "studies:\n  - scenario: s.yaml\n    optimizer:\n      parameters:\n        - {name: kp, min: 1, max: 2}\n"
       "        - {name: ki, min: 0, max: 2, log: true}\n",
       6, "studies.0.optimizer.parameters.1.min", "log"},
      {"unknown gain",
       "studies:\n  - scenario: s.yaml\n    optimizer:\n      parameters: [{name: kd, min: 1, max: 2}]\n", 4,
       "studies.0.optimizer.parameters.0.name", "kp | ki | k_alpha | k_beta"},
      {"missing scenario file", "studies:\n  - name: x\n    scenario: [s.yaml, nowhere.yaml]\n", 3,
       "studies.0.scenario.1", "nowhere.yaml"},
      {"missing scenario file in defaults", "defaults: {scenario: gone.yaml}\nstudies: [{name: x}]\n", 1,
       "defaults.scenario", "gone.yaml"},
      {"no scenario at all", "studies:\n  - name: x\n", 2, "studies.0.scenario", "required"},
      {"invalid scenario file", "studies:\n  - scenario: campaign.yaml\n", 2, "studies.0.scenario",
       "a valid scenario file"},
      {"bad set", "studies:\n  - scenario: s.yaml\n    set: [controller.kp=fast]\n", 3, "studies.0.set",
       "--set controller.kp=fast"},
      {"set without =", "studies:\n  - scenario: s.yaml\n    set: [h=0.02, controller.kp]\n", 3, "studies.0.set.1",
       "key=value"},
      {"algorithm given twice",
       "studies:\n  - scenario: s.yaml\n    optimizer: {algorithm: bfo}\n    algorithm: LN_SBPLX\n", 4,
       "studies.0.algorithm", "not both"},
      {"seed given twice", "studies:\n  - scenario: s.yaml\n    seed: 1\n    optimizer: {seed: 2}\n", 3,
       "studies.0.seed", "not both"},
      {"unknown algorithm", "studies:\n  - scenario: s.yaml\n    algorithm: [bfo, LN_PRAXIS]\n", 3,
       "studies.0.algorithm.1", "LN_SBPLX"},
      {"negative seed", "studies:\n  - scenario: s.yaml\n    seed: -1\n", 3, "studies.0.seed", ">= 0"},
      {"seed not an integer", "studies:\n  - scenario: s.yaml\n    seed: [1, 2.5]\n", 3, "studies.0.seed.1", ""},
      {"empty list", "studies:\n  - scenario: s.yaml\n    seed: []\n", 3, "studies.0.seed", "non-empty list"},
      {"non-PMA scenario", "studies:\n  - name: clf\n    scenario: " + clf + "\n", 3, "studies.0.scenario",
       "study 'clf'"},
      {"negative request timeout", "campaign:\n  request_timeout: -1\nstudies: [{scenario: s.yaml}]\n", 2,
       "campaign.request_timeout", "> 0"},
      {"zero worker timeout", "campaign:\n  worker_timeout: 0\nstudies: [{scenario: s.yaml}]\n", 2,
       "campaign.worker_timeout", "> 0"},
      {"workers < -1", "campaign:\n  workers: -2\nstudies: [{scenario: s.yaml}]\n", 2, "campaign.workers", "-1"},
      {"capacity 0", "campaign:\n  capacity: 0\nstudies: [{scenario: s.yaml}]\n", 2, "campaign.capacity", "[1, 16]"},
      {"capacity 17", "campaign:\n  capacity: 17\nstudies: [{scenario: s.yaml}]\n", 2, "campaign.capacity", ""},
      {"negative concurrency", "campaign:\n  concurrent_studies: -1\nstudies: [{scenario: s.yaml}]\n", 2,
       "campaign.concurrent_studies", ""},
      {"bad campaign name", "campaign:\n  name: .hidden\nstudies: [{scenario: s.yaml}]\n", 2, "campaign.name", ""},
      {"too many studies",
       "studies:\n  - {scenario: s.yaml, name: a}\n  - scenario: s.yaml\n    seed: " + many_seeds + "\n", 3,
       "studies.1", "at most 256"},
  };
  for (const ErrorCase& c : cases) {
    const fs::path file = files.write(c.yaml);
    const std::string message = config_error([&] { (void)read_campaign_config(file); });
    EXPECT_THAT(message, HasSubstr(file.string() + ":" + std::to_string(c.line) + ": " + c.key + ": "))
        << c.what << "\n"
        << c.yaml;
    if (!c.also.empty()) {
      EXPECT_THAT(message, HasSubstr(c.also)) << c.what;
    }
  }
}

TEST(CampaignConfigErrors, AFileStemThatIsNoIdNeedsAName) {
  CampaignFiles files;
  std::ofstream(files.path() / "my campaign.yaml") << "studies: [{scenario: s.yaml}]\n";
  EXPECT_THAT(config_error([&] { (void)read_campaign_config(files.path() / "my campaign.yaml"); }),
              HasSubstr("campaign.name: expected"));
  std::ofstream(files.path() / "my campaign.yaml") << "campaign: {name: ok}\nstudies: [{scenario: s.yaml}]\n";
  EXPECT_EQ(read_campaign_config(files.path() / "my campaign.yaml").settings.name, "ok");
}

TEST(CampaignConfigErrors, UnreadableFiles) {
  TempDir dir;
  EXPECT_THAT(config_error([&] { (void)read_campaign_config(dir.path() / "nowhere.yaml"); }),
              HasSubstr("nowhere.yaml"));
  const fs::path broken = dir.write("broken.yaml", "studies:\n  - {scenario: [\n");
  EXPECT_THAT(config_error([&] { (void)read_campaign_config(broken); }), HasSubstr(broken.string() + ":"));
}

}  // namespace
}  // namespace pma::optimizer
