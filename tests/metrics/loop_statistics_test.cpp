#include "metrics/loop_statistics.hpp"

#include <gtest/gtest.h>

namespace pma {
namespace {

TEST(LoopStatistics, NearestRankPercentilesByHand) {
  DurationSeries s;
  for (int i = 100; i >= 1; --i) s.add(static_cast<double>(i));  // 1..100, added out of order
  const SeriesSummary r = s.summary();
  EXPECT_EQ(r.count, 100u);
  EXPECT_DOUBLE_EQ(r.mean, 50.5);
  EXPECT_EQ(r.p50, 50.0);  // rank ceil(0.5 * 100) = 50
  EXPECT_EQ(r.p99, 99.0);  // rank ceil(0.99 * 100) = 99
  EXPECT_EQ(r.max, 100.0);
}

TEST(LoopStatistics, SmallAndEmptySeries) {
  DurationSeries one;
  one.add(7.0);
  EXPECT_EQ(one.summary().p99, 7.0);
  EXPECT_EQ(one.summary().p50, 7.0);
  DurationSeries three;
  for (const double v : {3.0, 1.0, 2.0}) three.add(v);
  EXPECT_EQ(three.summary().p50, 2.0);  // rank ceil(1.5) = 2
  EXPECT_EQ(three.summary().p99, 3.0);
  EXPECT_EQ(DurationSeries{}.summary().count, 0u);
  EXPECT_EQ(DurationSeries{}.summary().max, 0.0);
}

}  // namespace
}  // namespace pma
