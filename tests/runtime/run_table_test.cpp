#include "runtime/run_table.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

namespace pma {
namespace {

TEST(RunFilter, ServesTheListedIdsAndPrefixesOrEverything) {
  EXPECT_TRUE(RunFilter{}.serves("anything"));
  const RunFilter f{{"exact"}, {"a-", "b-"}};
  EXPECT_TRUE(f.serves("exact"));
  EXPECT_TRUE(f.serves("a-1"));
  EXPECT_TRUE(f.serves("b-"));
  EXPECT_FALSE(f.serves("exact2"));
  EXPECT_FALSE(f.serves("c-1"));
  EXPECT_FALSE(f.serves("a"));
}

TEST(FinishedRuns, ForgetsTheOldestBeyondCapacity) {
  FinishedRuns f(3);
  for (const char* id : {"a", "b", "c"}) f.insert(id);
  f.insert("b");  // again: no effect, b stays the second oldest
  EXPECT_EQ(f.size(), 3u);
  f.insert("d");
  EXPECT_FALSE(f.contains("a"));
  EXPECT_TRUE(f.contains("b"));
  EXPECT_TRUE(f.contains("d"));
  f.insert("e");
  EXPECT_FALSE(f.contains("b"));
  EXPECT_TRUE(f.contains("c"));
  EXPECT_TRUE(f.contains("e"));
  EXPECT_EQ(f.size(), 3u);
  EXPECT_THROW(FinishedRuns(0), std::invalid_argument);
}

struct Sample {
  int step;
  friend bool operator==(const Sample&, const Sample&) = default;
};

using Table = RunTable<std::string, Sample>;

TEST(RunTable, AStartIsNewOnlyOnceAndAFinishedRunNeverStartsAgain) {
  Table t(RunFilter{{}, {"w-"}});
  EXPECT_EQ(t.standing("x"), RunStanding::not_served);
  EXPECT_EQ(t.standing("w-1"), RunStanding::unknown);
  t.start("w-1", "state of w-1");
  EXPECT_EQ(t.standing("w-1"), RunStanding::live);  // a second START: a duplicate
  ASSERT_NE(t.find("w-1"), nullptr);
  EXPECT_EQ(*t.find("w-1"), "state of w-1");
  EXPECT_THROW(t.start("w-1", "again"), std::logic_error);
  const auto ended = t.finish("w-1");
  ASSERT_TRUE(ended.has_value());
  EXPECT_EQ(*ended, "state of w-1");
  EXPECT_EQ(t.find("w-1"), nullptr);
  EXPECT_EQ(t.standing("w-1"), RunStanding::finished);  // a re-delivered START: ignored
  EXPECT_THROW(t.start("w-1", "re-delivered"), std::logic_error);
  EXPECT_FALSE(t.finish("w-1").has_value());
  // Ending a run never started (its summary came first) keeps a START delivered later from starting it.
  EXPECT_FALSE(t.finish("w-2").has_value());
  EXPECT_EQ(t.standing("w-2"), RunStanding::finished);
  EXPECT_TRUE(t.live().empty());
}

TEST(RunTable, RemembersTheLastFinishedRunsOnly) {
  RunTableLimits limits;
  limits.finished = 2;
  Table t(RunFilter{}, limits);
  for (const char* id : {"r1", "r2", "r3"}) {
    t.start(id, id);
    t.finish(id);
  }
  EXPECT_EQ(t.standing("r1"), RunStanding::unknown);  // forgotten: a START of it would start it again
  EXPECT_EQ(t.standing("r2"), RunStanding::finished);
  EXPECT_EQ(t.standing("r3"), RunStanding::finished);
  EXPECT_EQ(t.finished().size(), 2u);
}

TEST(RunTable, EarlySamplesAreDeliveredAtStartInArrivalOrderAndBounded) {
  RunTableLimits limits;
  limits.early_runs = 2;
  limits.early_samples = 3;
  Table t(RunFilter{}, limits);
  EXPECT_TRUE(t.hold_early("a", Sample{2}));
  EXPECT_TRUE(t.hold_early("a", Sample{0}));
  EXPECT_TRUE(t.hold_early("a", Sample{1}));
  EXPECT_FALSE(t.hold_early("a", Sample{3}));  // the run's bound
  EXPECT_EQ(t.early_count("a"), 3u);
  const auto started = t.start("a", "run a");
  EXPECT_EQ(started.run, "run a");
  EXPECT_EQ(started.early, (std::vector<Sample>{{2}, {0}, {1}}));
  EXPECT_EQ(t.early_count("a"), 0u);
  EXPECT_FALSE(t.hold_early("a", Sample{4})) << "a live run's samples go to the run";
  t.finish("a");
  EXPECT_FALSE(t.hold_early("a", Sample{5})) << "a finished run's samples are late";
  EXPECT_EQ(t.early_count("a"), 0u);
}

TEST(RunTable, TheRunThatWaitedFirstLosesItsEarlySamplesFirst) {
  RunTableLimits limits;
  limits.early_runs = 2;
  Table t(RunFilter{}, limits);
  t.hold_early("z", Sample{0});  // first to wait, though last in id order
  t.hold_early("a", Sample{0});
  t.hold_early("z", Sample{1});
  t.hold_early("m", Sample{0});  // a third run: z's samples go
  EXPECT_EQ(t.early_count("z"), 0u);
  EXPECT_EQ(t.early_count("a"), 1u);
  EXPECT_EQ(t.early_count("m"), 1u);
  t.drop_early("a");  // a STOP of a run that never started
  EXPECT_EQ(t.early_count("a"), 0u);
  t.hold_early("b", Sample{0});
  EXPECT_EQ(t.early_count("m"), 1u) << "room was made by the drop";
  EXPECT_EQ(t.early_count("b"), 1u);
  t.finish("m");  // ended before it started: its samples are dropped
  EXPECT_EQ(t.early_count("m"), 0u);
  EXPECT_TRUE(t.start("b", "run b").early == std::vector<Sample>{{0}});
}

TEST(RunTable, HeldSamplesExpireWithTheAgeOfTheRunsFirstOne) {
  using namespace std::chrono_literals;
  const Table::Clock::time_point t0{};
  Table t(RunFilter{});
  EXPECT_EQ(t.limits().early_runs, RunTableLimits{}.early_runs);
  t.hold_early("a", Sample{0}, t0 + 1s);
  t.hold_early("b", Sample{0}, t0 + 10s);
  t.hold_early("a", Sample{1}, t0 + 20s);  // a later sample: a has still waited since 1 s
  t.hold_early("c", Sample{0}, t0 + 5s);   // arrival times need not be in order
  EXPECT_TRUE(t.expire_early(t0 + 1s).empty()) << "a began waiting at the cutoff, not before it";
  EXPECT_EQ(t.expire_early(t0 + 10s), (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(t.early_count("a"), 0u);
  EXPECT_EQ(t.early_count("c"), 0u);
  EXPECT_EQ(t.early_count("b"), 1u);
  EXPECT_EQ(t.standing("a"), RunStanding::unknown) << "an expired run may still start";
  EXPECT_TRUE(t.start("a", "run a").early.empty());
  t.hold_early("c", Sample{7}, t0 + 30s);  // c waits anew
  EXPECT_EQ(t.expire_early(t0 + 30s), (std::vector<std::string>{"b"}));
  EXPECT_EQ(t.start("c", "run c").early, (std::vector<Sample>{{7}}));
  EXPECT_TRUE(t.expire_early(t0 + 1h).empty());
}

TEST(RunTable, ARunNoLongerWaitingNeverExpires) {
  using namespace std::chrono_literals;
  const Table::Clock::time_point t0{};
  RunTableLimits limits;
  limits.early_runs = 2;
  Table t(RunFilter{}, limits);
  t.hold_early("old", Sample{0}, t0);
  t.hold_early("started", Sample{0}, t0);
  t.hold_early("new", Sample{0}, t0 + 1s);  // a third run: old's samples go, by count
  EXPECT_EQ(t.start("started", "run").early, (std::vector<Sample>{{0}}));
  t.hold_early("ended", Sample{0}, t0);
  t.finish("ended");  // its end came before its START
  EXPECT_EQ(t.expire_early(t0 + 1h), (std::vector<std::string>{"new"}))
      << "neither the run dropped by count, nor the started one, nor the finished one waits any more";
  EXPECT_EQ(t.standing("started"), RunStanding::live);
  EXPECT_EQ(t.standing("ended"), RunStanding::finished);
  EXPECT_EQ(t.early_count("new"), 0u);
}

TEST(RunTable, SamplesOfRunsNotServedAreNeverHeld) {
  Table t(RunFilter{{"mine"}, {}});
  EXPECT_FALSE(t.hold_early("other", Sample{0}));
  EXPECT_EQ(t.early_count("other"), 0u);
  EXPECT_TRUE(t.hold_early("mine", Sample{0}));
}

TEST(StrayAcks, KeepsTheLastAndHandsBackTheOneThatFallsOut) {
  StrayAcks<int> acks(2);
  EXPECT_FALSE(acks.push(1).has_value());
  EXPECT_FALSE(acks.push(2).has_value());
  EXPECT_EQ(acks.push(3), 1);
  EXPECT_EQ(acks.push(4), 2);
  EXPECT_EQ(acks.size(), 2u);
}

}  // namespace
}  // namespace pma
