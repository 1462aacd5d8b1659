// `pma optimize` configuration: the optimizer: YAML section, --param, and the history CSV / plot script.
#include "optimizer/tuning/tuning_config.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "config/config_error.hpp"
#include "optimizer/output/tuning_report.hpp"
#include "tests/support/test_files.hpp"

namespace pma::optimizer {
namespace {

using testing_support::TempDir;

std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no ConfigError";
}

TEST(TuningConfig, DefaultsAreTheFourGainsLogScaled) {
  const TuningConfig c = default_tuning_config();
  ASSERT_EQ(c.parameters.size(), 4u);
  EXPECT_EQ(c.parameters[0], (Parameter{"kp", 0.01, 100.0, true}));
  EXPECT_EQ(c.parameters[1], (Parameter{"ki", 0.1, 2000.0, true}));
  EXPECT_EQ(c.parameters[2], (Parameter{"k_alpha", 1.0, 1e4, true}));
  EXPECT_EQ(c.parameters[3], (Parameter{"k_beta", 1e-3, 10.0, true}));
  EXPECT_EQ(c.options.algorithm, Algorithm::multistart_bfo);
  EXPECT_NO_THROW(validate(c, "defaults"));
}

TEST(TuningConfig, ReadsEverySection) {
  TempDir dir;
  const auto file = dir.write("opt.yaml", R"(optimizer:
  algorithm: ln_bobyqa
  seed: 7
  max_evaluations: 123
  max_time: 2.5
  f_rel_tol: 1.0e-9
  x_rel_tol: 1.0e-5
  failure_penalty: 50
  parameters:
    - {name: k_alpha, min: 10, max: 1000, log: true}
    - {name: kp, min: 0.5, max: 3}
  multistart: {starts: 3, samples: 40, min_distance: 0.05, round_evaluations: 25}
  bfo: {initial_step: 0.1, expand: 2, shrink: 0.5, max_step: 0.4, inertia: 2, stall_bases: 4}
  nlopt: {initial_step: 0.2, local_algorithm: LN_NELDERMEAD, local_max_evaluations: 99, population: 12}
)");
  TuningConfig c = default_tuning_config();
  read_tuning_config(file, c);
  const OptimizerOptions& o = c.options;
  EXPECT_EQ(o.algorithm, Algorithm::ln_bobyqa);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.stop.max_evaluations, 123);
  EXPECT_EQ(o.stop.max_time_s, 2.5);
  EXPECT_EQ(o.stop.f_rel_tol, 1e-9);
  EXPECT_EQ(o.stop.x_rel_tol, 1e-5);
  EXPECT_EQ(o.failure_penalty, 50.0);
  ASSERT_EQ(c.parameters.size(), 2u);
  EXPECT_EQ(c.parameters[0], (Parameter{"k_alpha", 10.0, 1000.0, true}));
  EXPECT_EQ(c.parameters[1], (Parameter{"kp", 0.5, 3.0, false}));
  EXPECT_EQ(o.multistart.starts, 3u);
  EXPECT_EQ(o.multistart.samples, 40u);
  EXPECT_EQ(o.multistart.min_distance, 0.05);
  EXPECT_EQ(o.multistart.round_evaluations, 25);
  EXPECT_EQ(o.bfo.initial_step, 0.1);
  EXPECT_EQ(o.bfo.expand, 2.0);
  EXPECT_EQ(o.bfo.shrink, 0.5);
  EXPECT_EQ(o.bfo.max_step, 0.4);
  EXPECT_EQ(o.bfo.inertia, 2u);
  EXPECT_EQ(o.bfo.stall_bases, 4);
  EXPECT_EQ(o.multistart.local.shrink, 0.5);  // bfo: applies to the multistart's searches too
  EXPECT_EQ(o.nlopt.initial_step, 0.2);
  EXPECT_EQ(o.nlopt.local_algorithm, Algorithm::ln_neldermead);
  EXPECT_EQ(o.nlopt.local_max_evaluations, 99);
  EXPECT_EQ(o.nlopt.population, 12u);

  // Round trip: the resolved JSON is a valid section again.
  const auto again = dir.write("again.yaml", "optimizer: " + to_json(c).dump() + "\n");
  TuningConfig d = default_tuning_config();
  read_tuning_config(again, d);
  EXPECT_EQ(to_json(d), to_json(c));
}

TEST(TuningConfig, AbsentKeysKeepTheirValue) {
  TempDir dir;
  TuningConfig c = default_tuning_config();
  read_tuning_config(dir.write("opt.yaml", "optimizer:\n  seed: 3\n"), c);
  EXPECT_EQ(c.options.seed, 3u);
  EXPECT_EQ(c.parameters, default_tuning_config().parameters);
  EXPECT_EQ(c.options.stop.max_evaluations, 1000);
}

struct BadConfig {
  std::string yaml;
  std::string message;  ///< the error, after "<file>:"
};

class BadTuningConfig : public ::testing::TestWithParam<BadConfig> {};

TEST_P(BadTuningConfig, NamesFileLineAndKey) {
  TempDir dir;
  const auto file = dir.write("opt.yaml", GetParam().yaml);
  TuningConfig c = default_tuning_config();
  const std::string m = config_error([&] { read_tuning_config(file, c); });
  EXPECT_EQ(m, file.string() + ":" + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadTuningConfig,
    ::testing::Values(
        BadConfig{"optimizer:\n  parameters:\n    - {name: kp, min: 100, max: 0.01, log: true}\n",
                  "3: optimizer.parameters.0.max: expected a number > min (100), got '0.01'"},
        BadConfig{
            "optimizer:\n  parameters:\n    - {name: kp, min: 0, max: 10, log: true}\n",
            "3: optimizer.parameters.0.min: expected a number > 0 for a log-scaled parameter (log: true), got '0'"},
        BadConfig{"optimizer:\n  parameters:\n    - {name: kd, min: 1, max: 2}\n",
                  "3: optimizer.parameters.0.name: expected one of kp | ki | k_alpha | k_beta, got 'kd'"},
        BadConfig{"optimizer:\n  parameters:\n    - {name: kp, min: 1, max: 2}\n    - {name: kp, min: 1, max: 3}\n",
                  "4: optimizer.parameters.1.name: expected a gain not listed before, got 'kp'"},
        BadConfig{"optimizer:\n  parameters: []\n",
                  "2: optimizer.parameters: expected a non-empty list of {name, min, max, log} (the gains to tune), "
                  "got a list of 0"},
        BadConfig{"optimizer:\n  algorithm: LN_FOO\n",
                  "2: optimizer.algorithm: expected one of multistart_bfo, bfo, LN_SBPLX, LN_BOBYQA, LN_COBYLA, "
                  "LN_NELDERMEAD, GN_DIRECT_L, GN_CRS2_LM, G_MLSL_LDS, got 'LN_FOO'"},
        BadConfig{"optimizer:\n  max_evals: 10\n",
                  "2: optimizer.max_evals: unknown key; expected one of: algorithm, bfo, f_rel_tol, failure_penalty, "
                  "max_evaluations, max_time, multistart, nlopt, parameters, seed, x_rel_tol"},
        BadConfig{"optimizer:\n  max_evaluations: 0\n",
                  "2: optimizer.max_evaluations: expected an integer >= 1, got '0'"},
        BadConfig{"optimizer:\n  nlopt: {local_algorithm: GN_DIRECT_L}\n",
                  "2: optimizer.nlopt.local_algorithm: expected a local NLopt solver (LN_SBPLX, LN_BOBYQA, "
                  "LN_COBYLA, LN_NELDERMEAD), got 'GN_DIRECT_L'"},
        BadConfig{"optimizer:\n  bfo: {shrink: 2}\n", "2: optimizer.bfo.shrink: expected a number in (0, 1), got '2'"},
        BadConfig{"controller:\n  kp: 1\n", "1: optimizer: expected a mapping (required)"},
        BadConfig{"optimizer:\n  seed: 1\ncontroller:\n  kp: 1\n",
                  "3: controller: unknown key; expected one of: optimizer"},
        BadConfig{"optimizer:\n  parameters:\n    - {name: kp, min: 1, max: 2, scale: log}\n",
                  "3: optimizer.parameters.0.scale: unknown key; expected one of: log, max, min, name"}));

TEST(ParameterOption, Parses) {
  EXPECT_EQ(parse_parameter_option("kp:0.01:100:log"), (Parameter{"kp", 0.01, 100.0, true}));
  EXPECT_EQ(parse_parameter_option("k_beta:-1:1"), (Parameter{"k_beta", -1.0, 1.0, false}));
  EXPECT_EQ(parse_parameter_option("ki:1e-1:2e3:linear"), (Parameter{"ki", 0.1, 2000.0, false}));
}

// Parsing takes any finite box; validation refuses one that reaches outside the values the PMA law allows, every
// gain > 0 (docs/math.md §2), and names the parameter, its box and that range.
TEST(ParameterOption, ABoxOutsideTheLawsRangeParsesButIsRefusedAtValidation) {
  const auto refused = [](const std::string& text) {
    TuningConfig c = default_tuning_config();
    c.parameters = {parse_parameter_option(text)};
    return config_error([&] { validate(c, "optimizer options"); });
  };
  EXPECT_EQ(refused("k_beta:-1:1"),
            "optimizer options: parameter 'k_beta': expected a search box inside k_beta > 0 (the values the PMA law "
            "allows, docs/math.md §2), got [-1, 1]");
  EXPECT_EQ(refused("kp:0:100"),
            "optimizer options: parameter 'kp': expected a search box inside kp > 0 (the values the PMA law allows, "
            "docs/math.md §2), got [0, 100]");
  EXPECT_EQ(refused("ki:-5:2000:linear"),
            "optimizer options: parameter 'ki': expected a search box inside ki > 0 (the values the PMA law allows, "
            "docs/math.md §2), got [-5, 2000]");
  EXPECT_EQ(refused("k_alpha:-1e4:-1"),
            "optimizer options: parameter 'k_alpha': expected a search box inside k_alpha > 0 (the values the PMA "
            "law allows, docs/math.md §2), got [-10000, -1]");
  // Just inside the open bound: accepted, linear or log-scaled.
  for (const std::string text : {"kp:1e-9:100", "ki:1e-9:2000:log", "k_alpha:0.5:1e4", "k_beta:1e-12:10"}) {
    TuningConfig c = default_tuning_config();
    c.parameters = {parse_parameter_option(text)};
    EXPECT_NO_THROW(validate(c, "optimizer options")) << text;
  }
}

TEST(TuningConfig, AFileBoxOutsideTheLawsRangeIsRefusedNamingTheFile) {
  TempDir dir;
  const auto file = dir.write("opt.yaml", "optimizer:\n  parameters:\n    - {name: k_beta, min: 0, max: 1}\n");
  TuningConfig c = default_tuning_config();
  EXPECT_EQ(config_error([&] { read_tuning_config(file, c); }),
            file.string() +
                ": parameter 'k_beta': expected a search box inside k_beta > 0 (the values the PMA law allows, "
                "docs/math.md §2), got [0, 1]");
}

TEST(ParameterOption, ErrorsNameTheOption) {
  const auto m = [](const std::string& text) { return config_error([&] { (void)parse_parameter_option(text); }); };
  EXPECT_EQ(m("kp:100:0.01:log"), "--param kp:100:0.01:log: expected MIN < MAX, got 100 >= 0.01");
  EXPECT_EQ(m("kp:0:100:log"), "--param kp:0:100:log: a log-scaled parameter needs MIN > 0, got 0");
  EXPECT_EQ(m("kq:1:2"), "--param kq:1:2: unknown parameter 'kq'; expected one of kp, ki, k_alpha, k_beta");
  EXPECT_EQ(m("kp:1"), "--param kp:1: expected NAME:MIN:MAX[:log|:linear], e.g. kp:0.01:100:log");
  EXPECT_EQ(m("kp:a:2"), "--param kp:a:2: MIN: expected a finite number, got 'a'");
  EXPECT_EQ(m("kp:1:inf"), "--param kp:1:inf: MAX: expected a finite number, got 'inf'");
  EXPECT_EQ(m("kp:1:2:ln"), "--param kp:1:2:ln: expected the scale 'log' or 'linear', got 'ln'");
}

TEST(AlgorithmOption, ErrorNamesTheOption) {
  EXPECT_EQ(config_error([] { (void)parse_algorithm_option("--algorithm", "simplex"); }),
            "--algorithm simplex: unknown algorithm 'simplex'; expected one of: " + algorithm_list());
}

TEST(HistoryCsv, OneRowPerEvaluationRoundTripNumbers) {
  const std::vector<Parameter> p{{"kp", 0.01, 100.0, true}, {"k_alpha", 1.0, 1e4, true}};
  const std::vector<EvaluationRecord> h{{0, {1.0, 100.0}, 3.1028e-4, false, 3.1028e-4},
                                        {1, {0.1, 1e4}, 1e6, true, 3.1028e-4},
                                        {2, {1.6475712345678, 285.12}, 3.0319e-5, false, 3.0319e-5}};
  std::ostringstream out;
  write_history_csv(out, p, h);
  EXPECT_EQ(out.str(),
            "id,kp,k_alpha,ise,failed,best\n"
            "0,1,100,0.00031028,0,0.00031028\n"
            "1,0.1,10000,1e+06,1,0.00031028\n"
            "2,1.6475712345678,285.12,3.0319e-05,0,3.0319e-05\n");
}

TEST(ConvergencePlot, ScriptPlotsBestOnALogScaleAndSkipsFailures) {
  const ConvergencePlot plot{"/tmp/x/history.csv", "/tmp/x/convergence.png", "03: multistart_bfo", 4, "ise"};
  const std::string s = convergence_plot_script(plot, 17);
  EXPECT_NE(s.find("set logscale y"), std::string::npos);
  EXPECT_NE(s.find("set output '/tmp/x/convergence.png'"), std::string::npos);
  // Four parameters: value in column 6, failed in 7, best in 8.
  EXPECT_NE(s.find("using 1:(column(7) == 0 ? column(6) : 1/0)"), std::string::npos) << s;
  EXPECT_NE(s.find("using 1:8 skip 1 with steps"), std::string::npos) << s;
  EXPECT_NE(s.find("17 failed, not shown"), std::string::npos);
}

}  // namespace
}  // namespace pma::optimizer
