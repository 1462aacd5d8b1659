// The bounds on a YAML text (config/config_reader.hpp: kMaxYamlBytes, kMaxYamlNodes, UTF-8, alias cycles): each
// input that once took unbounded time or memory fails fast, naming the file, the line and the key.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>

#include "config/config_error.hpp"
#include "config/config_reader.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;
using testing_support::TempDir;

std::string error_of(const std::function<void()>& f) { return testing_support::error_of<ConfigError>(f); }

std::string text_error(const std::string& text) {
  return error_of([&] {
    ConfigSource source;
    load_yaml_text(text, "t.yaml", source);
  });
}

TEST(YamlLimits, ALongListFailsFastNamingItsKey) {
  // 3 million entries once took 6.2 s and 1.4 GB before their error; within the byte bound, the node bound stops a
  // list of 200 000 before any node is built.
  std::string list = "plant:\n  a: [";
  for (int i = 0; i < 200000; ++i) list += "0,";
  list += "0]\n";
  ASSERT_LE(list.size(), kMaxYamlBytes);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(text_error(list), HasSubstr("t.yaml:2: plant.a.99995: expected at most 100000 YAML nodes"));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));  // generous: no timing claim
}

TEST(YamlLimits, ExactlyTheNodeBoundIsRead) {
  // The top mapping, the key and the list are 3 nodes, so kMaxYamlNodes - 3 entries make kMaxYamlNodes.
  std::string list = "v: [";
  for (std::size_t i = 0; i + 3 < kMaxYamlNodes; ++i) list += "1,";
  list.back() = ']';
  ConfigSource source;
  EXPECT_EQ(load_yaml_text(list, "t.yaml", source)["v"].size(), kMaxYamlNodes - 3);
  EXPECT_THAT(text_error(list.substr(0, list.size() - 1) + ",1]"),
              HasSubstr("t.yaml:1: v.99997: expected at most 100000 YAML"));
}

TEST(YamlLimits, AliasesCountAsTheNodesTheyName) {
  // Each level names the one before ten times: 10^6 nodes for the tree walks behind 7 lines of text.
  std::string text = "a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n";
  for (int level = 1; level <= 6; ++level) {
    const std::string prev = "*a" + std::to_string(level - 1);
    text += "a" + std::to_string(level) + ": &a" + std::to_string(level) + " [";
    for (int i = 0; i < 10; ++i) text += prev + (i < 9 ? ", " : "]\n");
  }
  EXPECT_THAT(text_error(text), HasSubstr("a4.7: expected at most 100000 YAML nodes"));
}

TEST(YamlLimits, AnAliasInsideItsOwnNodeIsRefused) {
  EXPECT_THAT(text_error("a: 1\nloop: &x [1, *x]\n"),
              HasSubstr("t.yaml:2: loop.1: expected an alias outside the node its anchor names"));
}

TEST(YamlLimits, TextThatIsNotUtf8IsRefusedWithItsLine) {
  EXPECT_THAT(text_error("name: ok\n# a comment \xFF\xFF\n"),
              HasSubstr("t.yaml:2: expected UTF-8 text, got the byte 0xFF (byte 21)"));
  EXPECT_THAT(text_error("name: \xC3\n"), HasSubstr("t.yaml:1: expected UTF-8 text, got the byte 0xC3"));
  EXPECT_THAT(text_error("name: \xED\xA0\x80\n"), HasSubstr("expected UTF-8 text"));  // a surrogate
  EXPECT_THAT(text_error("name: \xC0\xAF\n"), HasSubstr("expected UTF-8 text"));      // an overlong '/'
  ConfigSource source;
  EXPECT_EQ(load_yaml_text("name: \xC3\xA9t\xC3\xA9 \xF0\x9F\x98\x80\n", "t.yaml", source)["name"].Scalar(),
            "\xC3\xA9t\xC3\xA9 \xF0\x9F\x98\x80");
}

TEST(YamlLimits, AFileLargerThanTheByteBoundIsRefusedBeforeItIsRead) {
  TempDir dir;
  const auto big = dir.write("big.yaml", "a: 1\n# " + std::string(kMaxYamlBytes, 'x') + "\n");
  EXPECT_THAT(error_of([&] { load_yaml_file(big); }),
              HasSubstr("big.yaml: expected at most 1048576 bytes of YAML, got 1048584"));
  EXPECT_THAT(text_error(std::string(kMaxYamlBytes + 1, ' ')), HasSubstr("t.yaml: expected at most 1048576 bytes"));
}

TEST(YamlLimits, AnOverrideIsBoundedAndNamedToo) {
  TempDir dir;
  ConfigSource source;
  const auto f = dir.write("c.yaml", "a: 1\n");
  EXPECT_THAT(error_of([&] { load_yaml_with_overrides(f, {"a=\xFF"}, source); }),
              HasSubstr("--set a=\xFF: a: expected UTF-8 text"));
}

}  // namespace
}  // namespace pma
