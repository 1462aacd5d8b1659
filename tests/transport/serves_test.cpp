// ParticipantHealth.serves (transport/health.hpp): the run filter a service advertises, and who serves a run by it.
#include <gtest/gtest.h>

#include <string>

#include "transport/health.hpp"

namespace pma::net {
namespace {

TEST(Serves, NoFilterServesEveryRun) {
  EXPECT_EQ(serves_text(RunFilter{}), "*");
  EXPECT_TRUE(serves_run("*", "03_pma_reference_1"));
  EXPECT_TRUE(serves_run("*", "a"));
}

TEST(Serves, RunIdsAndPrefixesAreSpaceSeparatedPrefixesEndingInAStar) {
  const RunFilter filter{{"run_b", "run_a"}, {"w1-", "w2-"}};
  EXPECT_EQ(serves_text(filter), "run_a run_b w1-* w2-*");
  const std::string text = serves_text(filter);
  EXPECT_TRUE(serves_run(text, "run_a"));
  EXPECT_TRUE(serves_run(text, "run_b"));
  EXPECT_TRUE(serves_run(text, "w2-0017"));
  EXPECT_TRUE(serves_run(text, "w1-"));
  EXPECT_FALSE(serves_run(text, "run_"));     // a run id is matched whole
  EXPECT_FALSE(serves_run(text, "run_ab"));   // not as a prefix
  EXPECT_FALSE(serves_run(text, "w3-0017"));  // no such prefix
  EXPECT_FALSE(serves_run(text, "w1"));       // shorter than the prefix
}

TEST(Serves, AnEmptyTextServesNoRun) {
  EXPECT_FALSE(serves_run("", "a"));
  EXPECT_FALSE(serves_run("  ", "a"));
}

TEST(Serves, ALongFilterIsCutAtATokensEndWithinTheFieldsBound) {
  RunFilter filter;
  for (int i = 0; i < 40; ++i) filter.runs.insert("run_" + std::to_string(100 + i));  // 7 characters each
  const std::string text = serves_text(filter);
  EXPECT_LE(text.size(), 256u);
  EXPECT_EQ(text.size(), 32u * 8u - 1u);  // 32 whole ids and their separators
  EXPECT_TRUE(serves_run(text, "run_131"));
  EXPECT_FALSE(serves_run(text, "run_132"));
}

}  // namespace
}  // namespace pma::net
