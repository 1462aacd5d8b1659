// The web view's snapshot: decimation by doubling strides, the ISE equal to the recorder's accumulator, disturbance
// windows from d, the observed period, bounds.
#include "web/live_runs.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "metrics/metrics.hpp"

namespace pma::web {
namespace {

using namespace std::chrono_literals;

RunStart two_axes(const std::string& id, std::int64_t steps = 1000) {
  return {id, "lockstep", "s", 2, 0.01, steps, {1.0, 0.5}};
}

TEST(LiveRuns, KeepsEveryStrideThStepAndTheNewestWithinItsBound) {
  LiveRunsLimits limits;
  limits.points = 8;
  LiveRuns live(limits);
  live.start(two_axes("r"));
  for (std::int64_t k = 0; k < 100; ++k) {
    const double x = static_cast<double>(k);
    const std::vector<double> xi{0.01 * x, 0.0}, ref{0.0, 0.0};
    live.add_row("r", k, xi, ref, {});
  }
  const auto v = live.view("r", -1);
  ASSERT_TRUE(v);
  // 8 points reached at k = 7 (stride 2), 14 (4), 28 (8), 56 (16): multiples of 16 up to 96, then the newest.
  EXPECT_EQ(v->stride, 16);
  std::vector<std::int64_t> ks;
  for (const SeriesPoint& p : v->points) ks.push_back(p.k);
  EXPECT_EQ(ks, (std::vector<std::int64_t>{0, 16, 32, 48, 64, 80, 96, 99}));
  EXPECT_EQ(v->row.step, 99);
  // After a step: only later points.
  const auto later = live.view("r", 80);
  ASSERT_EQ(later->points.size(), 2u);
  EXPECT_EQ(later->points[0].k, 96);
  EXPECT_TRUE(live.view("r", 99)->points.empty());
  EXPECT_FALSE(live.view("nope", -1));
}

TEST(LiveRuns, TheIseSoFarIsTheMetricsAccumulatorsBitForBit) {
  LiveRuns live;
  live.start(two_axes("r"));
  MetricsAccumulator expected(0.01, Eigen::Vector2d(1.0, 0.5));
  for (std::int64_t k = 0; k <= 50; ++k) {
    const double x = static_cast<double>(k);
    const std::vector<double> xi{std::sin(0.1 * x), std::cos(0.3 * x)}, ref{0.02 * x, 0.5};
    live.add_row("r", k, xi, ref, {});
    expected.add(k, xi, ref);
    EXPECT_EQ(live.view("r", k - 1)->points.back().ise, expected.result().ise) << k;
  }
  EXPECT_EQ(live.table().at(0).ise, expected.result().ise);
  // A row out of order or of the wrong dimension changes nothing.
  const std::vector<double> one{1.0};
  live.add_row("r", 50, std::vector<double>{9, 9}, std::vector<double>{0, 0}, {});
  live.add_row("r", 51, one, one, {});
  EXPECT_EQ(live.table().at(0).step, 50);
  EXPECT_EQ(live.table().at(0).ise, expected.result().ise);
}

TEST(LiveRuns, MarksTheStepsWhereDIsNotZeroAndTheGainsSteps) {
  LiveRuns live;
  live.start(two_axes("r"));
  const std::vector<double> xi{0, 0}, zero{0, 0}, pushed{0, -0.5};
  for (std::int64_t k = 0; k < 30; ++k) {
    const bool on = (k >= 10 && k <= 14) || k == 20;
    live.add_row("r", k, xi, xi, on ? pushed : zero);
  }
  live.gains_applied("r", 17);
  const auto v = live.view("r", -1);
  ASSERT_EQ(v->disturbances.size(), 2u);
  EXPECT_EQ(v->disturbances[0].first, 10);
  EXPECT_EQ(v->disturbances[0].last, 14);
  EXPECT_EQ(v->disturbances[1].first, 20);
  EXPECT_EQ(v->disturbances[1].last, 20);
  EXPECT_EQ(v->gains_steps, (std::vector<std::int64_t>{17}));
}

TEST(LiveRuns, ObservedPeriodWhileLiveThenThePlantsOnceFinished) {
  LiveRuns live;
  live.start(two_axes("r"));
  const std::vector<double> xi{0, 0};
  const auto t0 = LiveRuns::Clock::time_point{} + 1s;
  for (std::int64_t k = 0; k <= 100; ++k) live.add_row("r", k, xi, xi, {}, t0 + k * 10ms + (k == 50 ? 5ms : 0ms));
  RunRow row = live.table().at(0);
  EXPECT_TRUE(row.live);
  EXPECT_TRUE(row.period_observed);
  EXPECT_DOUBLE_EQ(*row.period_p50_us, 10000.0);
  EXPECT_DOUBLE_EQ(*row.period_p99_us, 10000.0);  // 98 of the 100 intervals are 10 ms (one 15, one 5)
  live.finish("r", {.status = "ok",
                    .steps = 100,
                    .ise = 1.5,
                    .faults = 2,
                    .late_commands = 3,
                    .missing_commands = 4,
                    .period_p50_us = 7.0,
                    .period_p99_us = 9.0});
  row = live.table().at(0);
  EXPECT_FALSE(row.live);
  EXPECT_EQ(row.status, "ok");
  EXPECT_FALSE(row.period_observed);
  EXPECT_EQ(*row.period_p50_us, 7.0);
  EXPECT_EQ(*row.late_commands, 3u);
  EXPECT_EQ(*row.missing_commands, 4u);
  EXPECT_EQ(row.faults, 2u);
  // A finished run takes no more rows.
  live.add_row("r", 101, xi, xi, {});
  EXPECT_EQ(live.table().at(0).step, 100);
}

TEST(LiveRuns, DropsTheOldestFinishedRunFirstAndIgnoresUnknownRuns) {
  LiveRunsLimits limits;
  limits.runs = 2;
  LiveRuns live(limits);
  live.start(two_axes("a"));
  live.start(two_axes("b"));
  live.finish("b", {.status = "ok"});
  live.start(two_axes("c"));  // over the bound: b (finished) goes, a (live, older) stays
  std::vector<std::string> ids;
  for (const RunRow& r : live.table()) ids.push_back(r.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"a", "c"}));
  const auto before = live.version();
  live.add_row("zz", 0, std::vector<double>{0, 0}, std::vector<double>{0, 0}, {});
  live.gains_applied("zz", 1);
  live.finish("zz", {});
  EXPECT_EQ(live.version(), before);
  live.start({"bad", "lockstep", "s", 0, 0.01, 10, {}});  // d = 0: not a run
  EXPECT_FALSE(live.view("bad", -1));
}

}  // namespace
}  // namespace pma::web
