// The parameter tables (config/schema.hpp): one declaration reads, checks, writes and documents a component's keys.
#include "config/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <utility>
#include <variant>

#include "config/config_error.hpp"
#include "scenario/gains_check.hpp"
#include "scenario/pma_gains.hpp"
#include "scenario/schemas.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

enum class Mode { fast, careful };

struct Motor {
  double gain = 2.0;
  int poles = 4;
  bool enabled = false;
  std::string label = "m";
  Mode mode = Mode::fast;
  Eigen::VectorXd offset;
  double low = -1.0;
  double high = 1.0;
};

schema::Table<Motor> motor_table() {
  schema::Table<Motor> t("motor", "A test component.");
  t.number("gain", &Motor::gain).describe("the gain").unit("V").range(schema::Range::above(0.0)).tunable();
  t.integer("poles", &Motor::poles).describe("pole count").range(schema::Range::closed(2.0, 64.0));
  t.boolean("enabled", &Motor::enabled).describe("on or off");
  t.string("label", &Motor::label).describe("a label");
  t.choice("mode", &Motor::mode, {{"fast", Mode::fast}, {"careful", Mode::careful}}).describe("how");
  t.vector("offset", &Motor::offset,
           [](const schema::Context& ctx) {
             return Eigen::VectorXd(Eigen::VectorXd::Constant(static_cast<Eigen::Index>(ctx.dim), 0.5));
           })
      .describe("one offset per axis")
      .length(schema::Length::dim());
  t.number("low", &Motor::low).describe("lower limit");
  t.number("high", &Motor::high)
      .describe("upper limit")
      .check([](const Motor& m) { return m.low < m.high; }, "a number above low");
  return t;
}

/// The `motor:` mapping of a YAML text written to a file, read through the table (d = 2) and finished.
struct Read {
  Motor motor;
  std::string error;
};

Read read_motor(TempDir& dir, const std::string& yaml, Motor start = Motor{}) {
  const auto file = dir.write("m.yaml", yaml);
  auto source = std::make_shared<ConfigSource>();
  const YAML::Node root = load_yaml_with_overrides(file, {}, *source);
  Read r{std::move(start), ""};
  try {
    ConfigMap top(root, "", source);
    ConfigMap m = top.map("motor");
    schema::Context ctx;
    ctx.dim = 2;
    motor_table().read_all(m, r.motor, ctx);
  } catch (const ConfigError& e) {
    r.error = e.what();
  }
  return r;
}

TEST(Schema, AbsentKeysTakeTheHeldValuesAndTheLengthDependentFallback) {
  TempDir dir;
  const Read r = read_motor(dir, "motor: {}\n");
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.motor.gain, 2.0);
  EXPECT_EQ(r.motor.poles, 4);
  EXPECT_FALSE(r.motor.enabled);
  EXPECT_EQ(r.motor.label, "m");
  EXPECT_EQ(r.motor.mode, Mode::fast);
  EXPECT_EQ(r.motor.offset, Eigen::Vector2d(0.5, 0.5));  // the fallback, d = 2
  // A held value of the right length wins over the fallback; one of another length does not.
  Motor held;
  held.offset = Eigen::Vector2d(1.0, 2.0);
  EXPECT_EQ(read_motor(dir, "motor: {}\n", held).motor.offset, Eigen::Vector2d(1.0, 2.0));
  held.offset = Eigen::Vector3d(1.0, 2.0, 3.0);
  EXPECT_EQ(read_motor(dir, "motor: {}\n", held).motor.offset, Eigen::Vector2d(0.5, 0.5));
}

TEST(Schema, ReadsEveryKind) {
  TempDir dir;
  const Read r = read_motor(dir,
                            "motor:\n  gain: 3.5\n  poles: 8\n  enabled: true\n  label: left\n  mode: careful\n"
                            "  offset: [0.1, -0.2]\n  low: -3\n  high: 5\n");
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.motor.gain, 3.5);
  EXPECT_EQ(r.motor.poles, 8);
  EXPECT_TRUE(r.motor.enabled);
  EXPECT_EQ(r.motor.label, "left");
  EXPECT_EQ(r.motor.mode, Mode::careful);
  EXPECT_EQ(r.motor.offset, Eigen::Vector2d(0.1, -0.2));
  EXPECT_EQ(r.motor.low, -3.0);
  EXPECT_EQ(r.motor.high, 5.0);
}

TEST(Schema, RefusesWithFileLineKeyAndExpectation) {
  TempDir dir;
  const std::string f = (dir.path() / "m.yaml").string();
  EXPECT_EQ(read_motor(dir, "motor:\n  gain: -1\n").error, f + ":2: motor.gain: expected a number > 0, got '-1'");
  EXPECT_EQ(read_motor(dir, "motor:\n  poles: 65\n").error,
            f + ":2: motor.poles: expected an integer in [2, 64], got '65'");
  EXPECT_EQ(read_motor(dir, "motor:\n  poles: 2.5\n").error, f + ":2: motor.poles: expected an integer, got '2.5'");
  EXPECT_EQ(read_motor(dir, "motor:\n  mode: slow\n").error,
            f + ":2: motor.mode: expected one of fast | careful, got 'slow'");
  EXPECT_EQ(read_motor(dir, "motor:\n  offset: [1, 2, 3]\n").error,
            f + ":2: motor.offset: expected a list of 2 finite numbers, got a list of 3");
  // A check on the whole object is reported at the key it is declared with.
  EXPECT_EQ(read_motor(dir, "motor:\n  low: 2\n  high: 1\n").error,
            f + ":3: motor.high: expected a number above low, got '1'");
  // An unknown key lists the table's keys.
  EXPECT_EQ(read_motor(dir, "motor:\n  gain: 1\n  gian: 2\n").error,
            f + ":3: motor.gian: unknown key; expected one of: enabled, gain, high, label, low, mode, offset, poles");
}

TEST(Schema, JsonRoundTripsToTheSameObject) {
  TempDir dir;
  const Read r = read_motor(dir, "motor: {gain: 0.25, poles: 6, mode: careful, offset: [1e-3, 7], high: 9}\n");
  ASSERT_EQ(r.error, "");
  const nlohmann::json j = motor_table().to_json(r.motor);
  EXPECT_EQ(j, nlohmann::json::parse(R"({"gain": 0.25, "poles": 6, "enabled": false, "label": "m", "mode": "careful",
                                          "offset": [0.001, 7.0], "low": -1.0, "high": 9.0})"));
  EXPECT_TRUE(j["poles"].is_number_integer());  // an int member is written as an integer
  const Read again = read_motor(dir, "motor: " + j.dump() + "\n");
  ASSERT_EQ(again.error, "");
  EXPECT_EQ(motor_table().to_json(again.motor), j);
}

TEST(Schema, ValidateChecksAnObjectMadeInCode) {
  schema::Context ctx;
  ctx.dim = 2;
  Motor m;
  m.offset = Eigen::Vector2d(0.0, 0.0);
  EXPECT_FALSE(motor_table().validate(m, ctx).has_value());
  m.high = -2.0;  // below low
  auto v = motor_table().validate(m, ctx);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->key, "high");
  EXPECT_EQ(v->expected, "a number above low");
  m.high = 1.0;
  m.gain = 0.0;  // the first violation in the table's order
  m.poles = 1;
  v = motor_table().validate(m, ctx);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->key, "gain");
  EXPECT_EQ(v->expected, "a number > 0");
  m.gain = 1.0;
  m.poles = 4;
  m.offset = Eigen::Vector3d(0.0, 0.0, 0.0);
  v = motor_table().validate(m, ctx);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->key, "offset");
  EXPECT_EQ(v->expected, "a list of 2 finite numbers");
}

/// Integer keys of unsigned and narrow types, without a declared range.
struct Counter {
  std::uint64_t seed = 1;
  int count = 3;
};

std::string read_counter(const std::string& yaml, Counter& counter) {
  schema::Table<Counter> t("counter");
  t.integer("seed", &Counter::seed);
  t.integer("count", &Counter::count);
  ConfigSource raw;
  const YAML::Node root = load_yaml_text(yaml, "c.yaml", raw);
  try {
    ConfigMap m(root, "counter", std::make_shared<const ConfigSource>(raw));
    schema::Context ctx;
    t.read_all(m, counter, ctx);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Schema, AnIntegerKeyRefusesWhatItsTypeCannotHold) {
  Counter c;
  // -1 into a std::uint64_t would be 2^64 - 1.
  EXPECT_EQ(read_counter("seed: -1\n", c), "c.yaml:1: counter.seed: expected an integer >= 0, got '-1'");
  EXPECT_EQ(c.seed, 1u);
  EXPECT_EQ(read_counter("count: 3000000000\n", c),
            "c.yaml:1: counter.count: expected an integer <= 2147483647, got '3000000000'");
  EXPECT_EQ(read_counter("seed: 0\ncount: -5\n", c), "");
  EXPECT_EQ(c.seed, 0u);
  EXPECT_EQ(c.count, -5);
  // The implied lower bound is documented like a declared one.
  schema::Table<Counter> t("counter");
  t.integer("seed", &Counter::seed);
  EXPECT_EQ(t.doc().fields.at(0).allowed, ">= 0");
}

TEST(Schema, AViolationCarriesTheNumberFound) {
  schema::Context ctx;
  ctx.dim = 2;
  Motor m;
  m.offset = Eigen::Vector2d(0.0, 0.0);
  m.gain = -0.25;
  const auto v = motor_table().validate(m, ctx);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->got, "-0.25");
  EXPECT_EQ(v->message("motor."), "motor.gain: expected a number > 0, got -0.25");
}

struct Gain {
  std::string name;
  double value = 1.0;
};
struct Bank {
  std::vector<Gain> gains{Gain{"a", 1.0}};
};

std::string read_bank(const std::string& yaml, Bank& bank) {
  schema::Table<Gain> gain("a gain");
  gain.string("name", &Gain::name).required();
  gain.number("value", &Gain::value);
  schema::ListOptions<Bank, Gain> lo;
  lo.identity = [](const Gain& g) { return g.name; };
  lo.identity_key = "name";
  lo.identity_expected = "a name not listed before";
  schema::Table<Bank> t("bank");
  t.list("gains", gain, &Bank::gains, lo).length(schema::Length::dim()).expected("a list of {d} gains");
  ConfigSource raw;
  const YAML::Node root = load_yaml_text(yaml, "b.yaml", raw);
  try {
    ConfigMap m(root, "bank", std::make_shared<const ConfigSource>(raw));
    schema::Context ctx;
    ctx.dim = 2;
    t.read_all(m, bank, ctx);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Schema, AListOfMappingsHasItsLengthAndDistinctEntries) {
  Bank b;
  ASSERT_EQ(read_bank("{}", b), "");
  ASSERT_EQ(b.gains.size(), 1u);  // absent: the held list
  ASSERT_EQ(read_bank("gains: [{name: a, value: 2}, {name: b}]", b), "");
  ASSERT_EQ(b.gains.size(), 2u);
  EXPECT_EQ(b.gains[0].value, 2.0);
  EXPECT_EQ(b.gains[1].name, "b");
  EXPECT_EQ(b.gains[1].value, 1.0);
  EXPECT_EQ(read_bank("gains: [{name: a}]", b), "b.yaml:1: bank.gains: expected a list of 2 gains, got a list of 1");
  EXPECT_EQ(read_bank("gains:\n  - {name: a}\n  - {name: a}\n", b),
            "b.yaml:3: bank.gains.1.name: expected a name not listed before, got 'a'");
  EXPECT_EQ(read_bank("gains: [{name: a}, {name: b, valu: 3}]", b),
            "b.yaml:1: bank.gains.1.valu: unknown key; expected one of: name, value");
  EXPECT_EQ(read_bank("gains: [{value: 3}, {name: b}]", b),
            "b.yaml:1: bank.gains.0.name: expected a string (required)");
}

struct Wheel {
  double radius = 0.1;
};
struct Track {
  double width = 0.3;
  double length = 1.0;
};
using Drive = std::variant<Wheel, Track>;

schema::Table<Drive> drive_table() {
  schema::Table<Wheel> wheel("wheel");
  wheel.number("radius", &Wheel::radius).unit("m").range(schema::Range::above(0.0));
  schema::Table<Track> track("track");
  track.number("width", &Track::width).unit("m");
  track.number("length", &Track::length).unit("m");
  schema::Table<Drive> t("drive");
  t.variant("type", schema::itself<Drive>(),
            {schema::alternative<Drive>("wheel", wheel), schema::alternative<Drive>("track", track)})
      .describe("the kind of drive");
  return t;
}

std::string read_drive(const std::string& yaml, Drive& drive, const std::vector<std::any>& prototypes = {}) {
  ConfigSource raw;
  const YAML::Node root = load_yaml_text(yaml, "d.yaml", raw);
  auto source = std::make_shared<const ConfigSource>(raw);
  try {
    ConfigMap m(root, "drive", source);
    schema::Context ctx;
    ctx.prototypes = prototypes;
    drive_table().read_all(m, drive, ctx);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Schema, AVariantReadsOnlyTheChosenAlternativesKeys) {
  Drive d;
  ASSERT_EQ(read_drive("{}", d), "");
  ASSERT_TRUE(std::holds_alternative<Wheel>(d));  // absent: the held alternative
  EXPECT_EQ(std::get<Wheel>(d).radius, 0.1);

  ASSERT_EQ(read_drive("{type: track, length: 2}", d), "");
  ASSERT_TRUE(std::holds_alternative<Track>(d));
  EXPECT_EQ(std::get<Track>(d).length, 2.0);
  EXPECT_EQ(std::get<Track>(d).width, 0.3);
  EXPECT_EQ(drive_table().to_json(d), nlohmann::json::parse(R"({"type": "track", "width": 0.3, "length": 2.0})"));

  EXPECT_EQ(read_drive("{type: track, radius: 2}", d),
            "d.yaml:1: drive.radius: unknown key; expected one of: length, type, width");
  EXPECT_EQ(read_drive("{type: legs}", d), "d.yaml:1: drive.type: expected one of wheel | track, got 'legs'");
  // A prototype in the context is where its alternative starts.
  Drive w = Wheel{};
  ASSERT_EQ(read_drive("{type: track}", w, {Track{0.5, 4.0}}), "");
  EXPECT_EQ(std::get<Track>(w).width, 0.5);
}

TEST(Schema, MarkdownAndHelpShowEveryKeyOnce) {
  const std::string md = schema::render_markdown({motor_table().doc()});
  EXPECT_THAT(md, HasSubstr("## motor\n\nA test component.\n\n| key | type | default | allowed | unit | tunable | "
                            "description |\n|---|---|---|---|---|---|---|\n"));
  EXPECT_THAT(md, HasSubstr("| `gain` | number | `2` | > 0 | V | yes | the gain |\n"));
  EXPECT_THAT(md, HasSubstr("| `poles` | integer | `4` | in [2, 64] |  |  | pole count |\n"));
  EXPECT_THAT(md, HasSubstr("| `mode` | choice | `fast` | fast, careful |  |  | how |\n"));
  EXPECT_THAT(md, HasSubstr("| `offset` | list of d numbers | "));

  const std::string help = schema::render_help({drive_table().doc("drive.")});
  EXPECT_THAT(help, HasSubstr("  drive.type  (choice: wheel, track; default wheel) the kind of drive\n"));
  EXPECT_THAT(help, HasSubstr("drive (type: track): track\n"));
  EXPECT_THAT(help, HasSubstr("  drive.length  (number, m; default 1)\n"));
  EXPECT_THAT(schema::render_help({motor_table().doc("motor.")}),
              HasSubstr("  motor.gain     (number > 0, V; default 2; tunable) the gain\n"));
}

TEST(Schema, RangesSayWhatTheyAllow) {
  EXPECT_TRUE(schema::Range::open_closed(0.0, 1.0).contains(1.0));
  EXPECT_FALSE(schema::Range::open_closed(0.0, 1.0).contains(0.0));
  EXPECT_FALSE(schema::Range::closed_open(0.0, 1.0).contains(1.0));
  EXPECT_EQ(schema::Range::open_closed(0.0, 1.0).text(), "in (0, 1]");
  EXPECT_EQ(schema::Range::closed_open(0.0, 1.0).text(), "in [0, 1)");
  EXPECT_EQ(schema::Range::at_least(-1.0).text(), ">= -1");
  EXPECT_EQ(schema::Range{}.text(), "");
  EXPECT_TRUE(schema::Range{}.contains(-1e300));
  EXPECT_EQ(schema::number_text(1e6), "1e6");
  EXPECT_EQ(schema::number_text(1e-8), "1e-8");
  EXPECT_EQ(schema::number_text(1.5e-10), "1.5e-10");
  EXPECT_EQ(schema::number_text(-2e300), "-2e300");
  EXPECT_EQ(schema::number_text(-INFINITY), "-inf");
  EXPECT_EQ(schema::number_text(0.01), "0.01");
}

// The scenario's own tables.

// A key given as one value or as a list of values, each with where it was written; the origin of a mapping and
// of one of its keys; the keys a nested mapping gave; a required list.
struct Batch {
  schema::Origin origin;
  schema::Origin label_origin;
  std::string label;
  schema::OneOrList<int> sizes;
  Motor motor;
  std::vector<std::string> motor_keys;
  std::vector<Motor> spares;
};

schema::Table<Batch> batch_table() {
  schema::Table<Batch> t("batch");
  t.origin("", &Batch::origin);
  t.origin("label", &Batch::label_origin);
  t.string("label", &Batch::label);
  t.one_or_list<int>(
       "sizes", "integer", ">= 1", &Batch::sizes,
       [](const std::string& text) -> std::optional<int> {
         if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text == "0") {
           return std::nullopt;
         }
         return std::stoi(text);
       },
       [](const int& n) { return nlohmann::json(n); })
      .expected("an integer >= 1");
  t.mapping("motor", motor_table(), &Batch::motor).keys_given([](Batch& b, std::vector<std::string> keys) {
    b.motor_keys = std::move(keys);
  });
  t.list("spares", motor_table(), &Batch::spares).required().expected("a non-empty list of motors");
  return t;
}

std::string read_batch(const std::string& yaml, Batch& b) {
  ConfigSource raw;
  const YAML::Node root = load_yaml_text(yaml, "b.yaml", raw);
  auto source = std::make_shared<const ConfigSource>(raw);
  try {
    ConfigMap m(root, "", source);
    schema::Context ctx;
    ctx.dim = 2;
    batch_table().read_all(m, b, ctx);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Schema, OneOrListKeepsWhereEachValueWasWritten) {
  Batch b;
  ASSERT_EQ(read_batch("label: x\nsizes:\n  - 3\n  - 5\nspares: [{}]\n", b), "");
  ASSERT_EQ(b.sizes.values, (std::vector<int>{3, 5}));
  EXPECT_TRUE(b.sizes.list);
  ASSERT_EQ(b.sizes.origins.size(), 2u);
  EXPECT_EQ(b.sizes.origins[1].key, "sizes.1");
  EXPECT_EQ(b.sizes.origins[1].where, "b.yaml:4");
  EXPECT_EQ(b.sizes.origin.where, "b.yaml:3");
  EXPECT_EQ(b.origin.where, "b.yaml:1");
  EXPECT_EQ(b.label_origin.key, "label");
  EXPECT_EQ(b.label_origin.where, "b.yaml:1");
  EXPECT_EQ(batch_table().to_json(b)["sizes"], nlohmann::json::parse("[3, 5]"));

  Batch one;
  ASSERT_EQ(read_batch("spares: [{}]\nsizes: 7\n", one), "");
  EXPECT_EQ(one.sizes.values, (std::vector<int>{7}));
  EXPECT_FALSE(one.sizes.list);
  EXPECT_EQ(one.sizes.origins[0].key, "sizes");
  EXPECT_EQ(one.sizes.origins[0].where, "b.yaml:2");
  EXPECT_EQ(one.label_origin.key, "");  // absent: the mapping's own
  EXPECT_EQ(batch_table().to_json(one)["sizes"], 7);
  try {
    one.sizes.origins[0].fail("a size the machine has");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "b.yaml:2: sizes: expected a size the machine has");
  }

  Batch absent;
  ASSERT_EQ(read_batch("spares: [{}]\n", absent), "");
  EXPECT_FALSE(absent.sizes.given());
  EXPECT_FALSE(batch_table().to_json(absent).contains("sizes"));
}

TEST(Schema, OneOrListRefusesWithTheEntryThatIsWrong) {
  Batch b;
  EXPECT_EQ(read_batch("spares: [{}]\nsizes: 0\n", b), "b.yaml:2: sizes: expected an integer >= 1, got '0'");
  EXPECT_EQ(read_batch("spares: [{}]\nsizes:\n  - 2\n  - x\n", b),
            "b.yaml:4: sizes.1: expected an integer >= 1, got 'x'");
  EXPECT_EQ(read_batch("spares: [{}]\nsizes: [2, [3]]\n", b),
            "b.yaml:2: sizes.1: expected an integer >= 1, got a list of 1");
  EXPECT_EQ(read_batch("spares: [{}]\nsizes: []\n", b),
            "b.yaml:2: sizes: expected an integer >= 1 or a non-empty list of them, got a list of 0");
  EXPECT_EQ(read_batch("spares: [{}]\nsizes: {\n  a:\n    1}\n", b),
            "b.yaml:2: sizes: expected an integer >= 1 or a non-empty list of them, got a mapping");
}

TEST(Schema, AMappingTellsWhichKeysItGaveAndARequiredListIsRequired) {
  Batch b;
  ASSERT_EQ(read_batch("spares: [{}]\nmotor: {\n  poles:\n    6, gain : 3}\n", b), "");
  EXPECT_EQ(b.motor_keys, (std::vector<std::string>{"poles", "gain"}));
  EXPECT_EQ(b.motor.poles, 6);
  EXPECT_EQ(read_batch("label: x\n", b), "b.yaml:1: spares: expected a non-empty list of motors (required)");
  EXPECT_EQ(read_batch("spares: []\n", b), "b.yaml:1: spares: expected a non-empty list of motors, got a list of 0");
}

TEST(ScenarioSchema, TheGainTableIsTheListOfPmaGains) {
  const schema::TableDoc doc = pma_table().doc();
  ASSERT_GE(doc.fields.size(), kPmaGains.size());
  for (std::size_t i = 0; i < kPmaGains.size(); ++i) {
    EXPECT_EQ(doc.fields[i].key, kPmaGains[i].key);
    EXPECT_EQ(doc.fields[i].allowed, "> 0");
    EXPECT_TRUE(doc.fields[i].tunable);
    EXPECT_EQ(parse_pma_gain(kPmaGains[i].key), kPmaGains[i].gain);
  }
  EXPECT_EQ(pma_gain_names(), "kp, ki, k_alpha, k_beta");
  EXPECT_EQ(parse_pma_gain("kd"), std::nullopt);
  PmaGains g{1.0, 2.0, 3.0, 4.0};
  gain_of(g, PmaGain::k_alpha) = 30.0;
  EXPECT_EQ(g, (PmaGains{1.0, 2.0, 30.0, 4.0}));
  EXPECT_EQ(gain_of(std::as_const(g), PmaGain::k_beta), 4.0);
}

TEST(ScenarioSchema, OnlyThePmaGainsAreTunable) {
  std::vector<std::string> tunable;
  const auto collect = [&](const auto& self, const schema::TableDoc& t) -> void {
    for (const schema::FieldDoc& f : t.fields) {
      if (f.tunable) tunable.push_back(t.prefix + f.key);
    }
    for (const schema::TableDoc& s : t.sections) self(self, s);
  };
  for (const schema::TableDoc& t : scenario_parameter_docs()) collect(collect, t);
  EXPECT_EQ(tunable,
            (std::vector<std::string>{"controller.kp", "controller.ki", "controller.k_alpha", "controller.k_beta",
                                      "controller.per_axis[i].kp", "controller.per_axis[i].ki",
                                      "controller.per_axis[i].k_alpha", "controller.per_axis[i].k_beta"}));
}

TEST(ScenarioSchema, TheClfMatrixIsCheckedWhereItIsRead) {
  TempDir dir;
  try {
    load_scenario(dir.write("c.yaml", "controller:\n  type: clf\n  p: [[1, 2], [2, 1]]\n"));
    FAIL() << "an indefinite P was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.yaml:3: controller.p: expected a symmetric positive definite matrix"));
  }
  schema::Context ctx;
  ctx.dim = 2;
  ClfParams clf;
  clf.p = Eigen::Matrix2d::Identity();
  EXPECT_FALSE(controller_table().validate(ControllerSpec(clf), ctx).has_value());
  clf.p(0, 1) = 3.0;  // not symmetric
  const auto v = controller_table().validate(ControllerSpec(clf), ctx);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->key, "p");
}

TEST(ScenarioSchema, ControllerJsonHoldsTheChosenLawsKeysOnly) {
  TempDir dir;
  const Scenario s = load_scenario(dir.write("p.yaml", "controller: {type: pid, kp: 3, u_max: 2}\n"));
  EXPECT_EQ(controller_type(s.controller), "pid");
  // u_min is unbounded (infinite), which a file cannot hold: it is left out.
  EXPECT_EQ(scenario_to_json(s)["controller"],
            nlohmann::json::parse(R"({"type": "pid", "kp": 3.0, "ki": 0.0, "kd": 0.0, "u_max": 2.0})"));
  EXPECT_EQ(std::get<PidParams>(s.controller).h, s.h);  // the scenario's step reaches the law
}

TEST(ScenarioSchema, TheLawsRefuseGainsOfTheWrongSignWithTheirRange) {
  TempDir dir;
  const auto error = [&](const std::string& yaml) {
    try {
      (void)load_scenario(dir.write("g.yaml", yaml));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string f = (dir.path() / "g.yaml").string();
  EXPECT_EQ(error("controller:\n  type: pma\n  k_beta: -0.1\n"),
            f + ":3: controller.k_beta: expected a number > 0, got '-0.1'");
  EXPECT_EQ(error("controller:\n  type: pma\n  kp: 0\n"), f + ":3: controller.kp: expected a number > 0, got '0'");
  EXPECT_EQ(error("controller:\n  type: pma\n  per_axis: [{ki: 20}, {ki: -20}]\n"),
            f + ":3: controller.per_axis.1.ki: expected a number > 0, got '-20'");
  EXPECT_EQ(error("controller: {type: pma, k_alpha: -100}\n"),
            f + ":1: controller.k_alpha: expected a number > 0, got '-100'");
  EXPECT_EQ(error("controller:\n  type: pid\n  kd: -1\n"), f + ":3: controller.kd: expected a number >= 0, got '-1'");
  EXPECT_EQ(error("controller:\n  type: ipi\n  ki: -0.5\n"),
            f + ":3: controller.ki: expected a number >= 0, got '-0.5'");
  // Zero is a gain the PID and the iPI may have (their defaults have some), but not the PMA.
  EXPECT_EQ(error("controller: {type: pid, kp: 0, ki: 0, kd: 0}\n"), "accepted");
  EXPECT_EQ(error("controller: {type: ipi, kp: 0}\n"), "accepted");
  // An unsigned key of the plant: the GMR fit's seed.
  const std::filesystem::path demos = dir.path() / "demos.csv";
  std::ofstream(demos) << "demo,t,x0,x1\n0,0,0,0\n0,0.1,0.5,0.2\n0,0.2,1,0.6\n";
  EXPECT_EQ(error("plant:\n  model: gmr\n  demonstrations: demos.csv\n  seed: -1\n"),
            f + ":4: plant.seed: expected an integer >= 0, got '-1'");
}

TEST(ScenarioSchema, LiveGainsAreCheckedByTheTableOfTheFile) {
  TempDir dir;
  const Scenario s = load_scenario(dir.write("s.yaml", "name: live\n"));
  const auto refusal = [&](const std::vector<PmaGains>& gains) {
    try {
      check_pma_gains(s, gains);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal({PmaGains{1.5, 25.0, 100.0, 0.1}}), "accepted");
  EXPECT_EQ(refusal({PmaGains{1.0, 20.0, 100.0, 0.1}, PmaGains{2.0, 10.0, 50.0, 0.2}}), "accepted");
  EXPECT_EQ(refusal({PmaGains{1.0, 20.0, 100.0, -0.1}}), "controller.k_beta: expected a number > 0, got -0.1");
  EXPECT_EQ(refusal({PmaGains{1.0, 20.0, 100.0, 0.1}, PmaGains{0.0, 10.0, 50.0, 0.2}}),
            "controller.per_axis.1.kp: expected a number > 0, got 0");
  EXPECT_EQ(refusal({PmaGains{1.0, NAN, 100.0, 0.1}}), "PMA: every gain (kp, ki, k_alpha, k_beta) must be finite");
  EXPECT_EQ(refusal({PmaGains{}, PmaGains{}, PmaGains{}}), "PMA: expected 1 or 2 gain sets, got 3");
  const Scenario open = load_scenario(dir.write("o.yaml", "controller: {type: open_loop}\n"));
  EXPECT_THROW(check_pma_gains(open, {PmaGains{}}), std::invalid_argument);
}

}  // namespace
}  // namespace pma
