// plant.safety (scenario/plant_schema.cpp): its defaults, every form of safe_command and u_max, the resolved JSON
// read back to the same rules, and errors that name the file, the key and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config_error.hpp"
#include "scenario/scenario.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using runtime::CommandLimit;
using runtime::CommandLoss;
using runtime::SafeCommandKind;
using ::testing::HasSubstr;
using testing_support::TempDir;

std::string load_error(const std::filesystem::path& f) {
  try {
    load_scenario(f);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlantSafety, DefaultsAreThreePeriodsZeroAbortAndNoBound) {
  TempDir dir;
  const runtime::PlantSafety s = load_scenario(dir.write("empty.yaml", "{}\n")).plant.safety;
  EXPECT_EQ(s.command_timeout_periods, 3);
  EXPECT_EQ(s.safe_command, SafeCommandKind::zero);
  EXPECT_EQ(s.on_command_loss, CommandLoss::abort);
  EXPECT_EQ(s.u_max.size(), 0);
  EXPECT_EQ(s.u_limit, CommandLimit::clip);
}

TEST(PlantSafety, EveryFormIsReadAndTheResolvedJsonReadsBackTheSame) {
  TempDir dir;
  const auto f = dir.write("s.yaml", R"(
plant:
  safety: {command_timeout_periods: 5, safe_command: [0.1, -0.2], on_command_loss: degrade, u_max: [1, 2],
           u_limit: refuse}
)");
  const Scenario s = load_scenario(f);
  const runtime::PlantSafety& safety = s.plant.safety;
  EXPECT_EQ(safety.command_timeout_periods, 5);
  EXPECT_EQ(safety.safe_command, SafeCommandKind::value);
  EXPECT_EQ(safety.safe_value, Eigen::Vector2d(0.1, -0.2));
  EXPECT_EQ(safety.on_command_loss, CommandLoss::degrade);
  EXPECT_EQ(safety.u_max, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(safety.u_limit, CommandLimit::refuse);
  const nlohmann::json resolved = scenario_to_json(s);
  EXPECT_EQ(resolved["plant"]["safety"].dump(),
            R"({"command_timeout_periods":5,"on_command_loss":"degrade","safe_command":[0.1,-0.2],)"
            R"("u_limit":"refuse","u_max":[1.0,2.0]})");
  const Scenario again = load_scenario_text(resolved.dump(), "again");
  EXPECT_EQ(scenario_to_json(again)["plant"].dump(), resolved["plant"].dump());

  const Scenario one = load_scenario(dir.write("one.yaml", "plant: {safety: {u_max: 0.5, safe_command: hold}}\n"));
  EXPECT_EQ(one.plant.safety.u_max, Eigen::VectorXd::Constant(1, 0.5));
  EXPECT_EQ(one.plant.safety.safe_command, SafeCommandKind::hold);
  EXPECT_EQ(scenario_to_json(one)["plant"]["safety"]["u_max"].dump(), "[0.5]");
  EXPECT_EQ(scenario_to_json(one)["plant"]["safety"]["safe_command"], "hold");
  // The default writes no u_max: the key's absence is "no bound".
  EXPECT_FALSE(scenario_to_json(load_scenario(dir.write("e.yaml", "{}\n")))["plant"]["safety"].contains("u_max"));
}

TEST(PlantSafety, BadValuesNameTheFileTheKeyAndWhatWasExpected) {
  TempDir dir;
  EXPECT_THAT(load_error(dir.write("p.yaml", "plant:\n  safety: {command_timeout_periods: 0}\n")),
              HasSubstr("p.yaml:2: plant.safety.command_timeout_periods: expected an integer >= 1"));
  EXPECT_THAT(load_error(dir.write("s1.yaml", "plant:\n  safety:\n    safe_command: stop\n")),
              HasSubstr("s1.yaml:3: plant.safety.safe_command: expected zero, hold, or a list of 2 finite numbers "
                        "within u_max, got 'stop'"));
  EXPECT_THAT(load_error(dir.write("s2.yaml", "plant: {safety: {safe_command: [0, 0, 0]}}\n")),
              HasSubstr("plant.safety.safe_command: expected zero, hold, or a list of 2 finite numbers within u_max"));
  EXPECT_THAT(load_error(dir.write("s3.yaml", "plant: {safety: {safe_command: [0, 3], u_max: 2}}\n")),
              HasSubstr("plant.safety.safe_command: expected a safe command within u_max (entry 1 is not)"));
  EXPECT_THAT(load_error(dir.write("u1.yaml", "plant: {safety: {u_max: [1, 2, 3]}}\n")),
              HasSubstr("plant.safety.u_max: expected a number > 0, or a list of 1 or 2 numbers > 0"));
  EXPECT_THAT(load_error(dir.write("u2.yaml", "plant: {safety: {u_max: -1}}\n")),
              HasSubstr("plant.safety.u_max: expected a number > 0, or a list of 1 or 2 numbers > 0"));
  EXPECT_THAT(load_error(dir.write("u3.yaml", "plant: {safety: {u_max: big}}\n")),
              HasSubstr("plant.safety.u_max: expected a number > 0, or a list of 1 or 2 numbers > 0, got 'big'"));
  EXPECT_THAT(load_error(dir.write("l.yaml", "plant: {safety: {on_command_loss: ignore}}\n")),
              HasSubstr("plant.safety.on_command_loss: expected one of abort | degrade, got 'ignore'"));
  EXPECT_THAT(load_error(dir.write("k.yaml", "plant: {safety: {timeout: 3}}\n")),
              HasSubstr("plant.safety.timeout: unknown key"));
}

}  // namespace
}  // namespace pma
