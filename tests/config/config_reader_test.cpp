#include "config/config_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "config/config_error.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

ConfigMap root_of(const std::filesystem::path& f, const std::vector<std::string>& sets = {}) {
  ConfigSource src;
  YAML::Node n = load_yaml_with_overrides(f, sets, src);
  return ConfigMap(n, "", std::make_shared<const ConfigSource>(src));
}

std::string error_of(const std::function<void()>& f) { return testing_support::error_of<ConfigError>(f); }

TEST(ConfigReader, TypedValuesWithLineNumbers) {
  TempDir dir;
  const auto f = dir.write("c.yaml", "a: 1.5\nb: text\nc: [1, 2]\nd:\n  e: 3\n");
  ConfigMap m = root_of(f);
  EXPECT_EQ(m.number("a"), 1.5);
  EXPECT_EQ(m.string("b"), "text");
  EXPECT_EQ(m.vector("c", 2), Eigen::Vector2d(1, 2));
  ConfigMap d = m.map("d");
  EXPECT_EQ(d.integer("e"), 3);
  EXPECT_EQ(m.number("missing", 7.0), 7.0);
  EXPECT_THAT(error_of([&] { m.number("b"); }), HasSubstr("c.yaml:2: b: expected a number, got 'text'"));
  EXPECT_THAT(error_of([&] { d.boolean("e"); }), HasSubstr("c.yaml:5: d.e: expected true or false, got '3'"));
  EXPECT_THAT(error_of([&] { m.vector("c", 3); }), HasSubstr("c: expected a list of 3 finite numbers"));
  EXPECT_THAT(error_of([&] { m.number("nothing_here"); }), HasSubstr("nothing_here: expected a number (required)"));
}

TEST(ConfigReader, UnknownKeyListsTheAllowedOnes) {
  TempDir dir;
  ConfigMap m = root_of(dir.write("c.yaml", "kp: 1\nkpp: 2\n"));
  m.number("kp");
  m.allow("ki");
  EXPECT_THAT(error_of([&] { m.finish(); }), HasSubstr("c.yaml:2: kpp: unknown key; expected one of: ki, kp"));
}

TEST(ConfigReader, OverridesReplaceCreateAndAreNamedInErrors) {
  TempDir dir;
  const auto f = dir.write("c.yaml", "a: 1\nlist: [{x: 1}, {x: 2}]\n");
  ConfigMap m = root_of(f, {"a=2.5", "new.deep=abc", "list.1.x=9", "v=[1,2,3]"});
  EXPECT_EQ(m.number("a"), 2.5);
  EXPECT_EQ(m.map("new").string("deep"), "abc");
  EXPECT_EQ(m.map_list("list")[1].number("x"), 9.0);
  EXPECT_EQ(m.vector("v").size(), 3);
  ConfigMap again = root_of(f, {"a=abc"});
  EXPECT_THAT(error_of([&] { again.number("a"); }), HasSubstr("--set a=abc: a: expected a number, got 'abc'"));
  EXPECT_THAT(error_of([&] { root_of(f, {"novalue"}); }), HasSubstr("--set novalue: expected key=value"));
  EXPECT_THAT(error_of([&] { root_of(f, {"list.5.x=1"}); }), HasSubstr("expected a list index below 2"));
  EXPECT_THAT(error_of([&] { root_of(f, {"a.b=1"}); }), HasSubstr("not a mapping"));
}

TEST(ConfigReader, FileErrors) {
  TempDir dir;
  EXPECT_THAT(error_of([&] { root_of(dir.path() / "none.yaml"); }), HasSubstr("none.yaml: expected a readable"));
  EXPECT_THAT(error_of([&] { root_of(dir.write("bad.yaml", "a: [1, 2\nb: 3\n")); }), HasSubstr("bad.yaml:"));
  EXPECT_THAT(error_of([&] { root_of(dir.write("list.yaml", "- 1\n- 2\n")); }),
              HasSubstr("list.yaml: expected a YAML mapping at the top level"));
}

TEST(ConfigReader, KeyGivenTwiceIsRefusedWithBothLines) {
  TempDir dir;
  EXPECT_EQ(
      error_of([&] { root_of(dir.write("top.yaml", "kp: 1\nki: 2\nkp: 3\n")); }),
      dir.path().string() + "/top.yaml:3: kp: expected each key once in a mapping, got it again (first on line 1)");
  EXPECT_THAT(error_of([&] { root_of(dir.write("deep.yaml", "a: 1\nb:\n  x: 1\n  y: 2\n  x: 3\n")); }),
              HasSubstr("deep.yaml:5: b.x: expected each key once in a mapping, got it again (first on line 3)"));
  EXPECT_THAT(error_of([&] { root_of(dir.write("list.yaml", "l:\n  - {p: 1}\n  - {p: 1, q: 2, p: 3}\n")); }),
              HasSubstr("list.yaml:3: l.1.p: expected each key once in a mapping, got it again (first on line 3)"));
  // The same key in two different mappings is no repeat.
  ConfigMap m = root_of(dir.write("ok.yaml", "a: {x: 1}\nb: {x: 2}\n"));
  EXPECT_EQ(m.map("b").number("x"), 2.0);
  // A --set value and a text received from elsewhere are held to the same rule.
  EXPECT_EQ(error_of([&] { root_of(dir.path() / "ok.yaml", {"c={k: 1, k: 2}"}); }),
            "--set c={k: 1, k: 2}: c.k: expected each key once in a mapping, got it again");
  ConfigSource source;
  EXPECT_EQ(error_of([&] { load_yaml_text("{\"h\": 0.01, \"h\": 0.02}", "resolved", source); }),
            "resolved:1: h: expected each key once in a mapping, got it again (first on line 1)");
}

TEST(ConfigReader, ComplexKeyIsRefusedWhereItStands) {
  // Found by the campaign fuzz target: a mapping used as a key reached the unknown-key check, which asked
  // yaml-cpp for its text and died on the exception. It is refused at load, at its line, in every file.
  TempDir dir;
  EXPECT_EQ(error_of([&] { root_of(dir.write("flow.yaml", "studies:\n  - {scenario: a.yaml}: 1\n")); }),
            dir.path().string() + "/flow.yaml:2: studies.0: expected a plain name as a key, got a mapping as a key");
  EXPECT_THAT(error_of([&] { root_of(dir.write("list.yaml", "a: 1\n? [x, y]\n: 2\n")); }),
              HasSubstr("list.yaml:2: (top level): expected a plain name as a key, got a list as a key"));
  EXPECT_THAT(error_of([&] { root_of(dir.write("ok.yaml", "a: 1\n"), {"b={[1]: 2}"}); }),
              HasSubstr("b: expected a plain name as a key, got a list as a key"));
}

TEST(ConfigReader, SecondDocumentIsRefusedAtItsMarker) {
  TempDir dir;
  EXPECT_EQ(error_of([&] { root_of(dir.write("two.yaml", "a: 1\n---\nb: 2\n")); }),
            dir.path().string() +
                "/two.yaml:2: expected one YAML document, got a second one (a line '---' starts another document)");
  EXPECT_THAT(error_of([&] { root_of(dir.write("opened.yaml", "---\na: 1\n---\nb: 2\n")); }),
              HasSubstr("opened.yaml:3: expected one YAML document, got a second one"));
  EXPECT_THAT(error_of([&] { root_of(dir.write("trailing.yaml", "# c\na: 1\n--- \n")); }),
              HasSubstr("trailing.yaml:3: expected one YAML document, got a second one"));
  // One document, opened and closed by its markers, is fine.
  EXPECT_EQ(root_of(dir.write("one.yaml", "---\na: 1\n...\n")).number("a"), 1.0);
  ConfigSource source;
  EXPECT_THAT(error_of([&] { load_yaml_text("a: 1\n---\na: 2\n", "resolved", source); }),
              HasSubstr("resolved:2: expected one YAML document"));
}

}  // namespace
}  // namespace pma
