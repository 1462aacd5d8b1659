#include "disturb/core/disturbance_schedule.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "allocation_counter.hpp"

namespace pma {
namespace {

constexpr double kH = 0.01;
const StepWindow kPaperWindow{175, 180};

std::vector<double> at(const DisturbanceSchedule& s, std::int64_t k) {
  std::vector<double> d(s.dim(), -1.0);  // -1 shows an entry value() forgot to write
  s.value(k, d);
  return d;
}

TEST(DisturbanceSchedule, EmptyScheduleIsExactlyZero) {
  const DisturbanceSchedule s(3, kH);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.dim(), 3u);
  EXPECT_EQ(s.h(), kH);
  EXPECT_FALSE(s.last_step().has_value());
  for (const std::int64_t k : {std::int64_t{-1}, std::int64_t{0}, std::int64_t{177}}) {
    const std::vector<double> d = at(s, k);
    for (const double v : d) {
      EXPECT_EQ(v, 0.0);
      EXPECT_FALSE(std::signbit(v));
    }
  }
}

TEST(DisturbanceSchedule, AxisMaskAppliesToListedAxesOnly) {
  DisturbanceSchedule s(3, kH);
  s.add({kPaperWindow, LinearProfile{}, {0, 2}});
  EXPECT_EQ(at(s, 174), (std::vector<double>{0.0, 0.0, 0.0}));
  const std::vector<double> d = at(s, 176);
  EXPECT_NEAR(d[0], 0.2, 1e-15);
  EXPECT_EQ(d[1], 0.0);
  EXPECT_NEAR(d[2], 0.2, 1e-15);
  EXPECT_EQ(at(s, 181), (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(DisturbanceSchedule, EmptyMaskMeansAllAxes) {
  DisturbanceSchedule s(2, kH);
  s.add({kPaperWindow, StepProfile{0.3}, {}});
  EXPECT_EQ(at(s, 175), (std::vector<double>{0.3, 0.3}));
  EXPECT_TRUE(s.events()[0].axes.empty());  // kept as given
}

TEST(DisturbanceSchedule, OverlappingEventsSum) {
  // linear on 175..180 (all axes) + step 0.5 on 174..181 (axis 1 only).
  DisturbanceSchedule s(2, kH);
  s.add({kPaperWindow, LinearProfile{}, {}});
  s.add({StepWindow{174, 181}, StepProfile{0.5}, {1}});
  EXPECT_EQ(at(s, 173), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(at(s, 174), (std::vector<double>{0.0, 0.5}));
  std::vector<double> d = at(s, 175);
  EXPECT_NEAR(d[0], 0.1, 1e-15);
  EXPECT_NEAR(d[1], 0.6, 1e-15);
  d = at(s, 180);
  EXPECT_NEAR(d[0], 0.6, 1e-15);
  EXPECT_NEAR(d[1], 1.1, 1e-15);
  EXPECT_EQ(at(s, 181), (std::vector<double>{0.0, 0.5}));
  EXPECT_EQ(at(s, 182), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(s.events().size(), 2u);
  EXPECT_EQ(s.last_step(), 181);
}

TEST(DisturbanceSchedule, DisjointEventsAndTheGapBetweenThem) {
  DisturbanceSchedule s(1, kH);
  s.add({StepWindow{10, 11}, StepProfile{1.0}, {}});
  s.add({StepWindow{20, 21}, StepProfile{2.0}, {}});
  EXPECT_EQ(at(s, 11)[0], 1.0);
  EXPECT_EQ(at(s, 15)[0], 0.0);  // inside the union of the windows, outside both
  EXPECT_EQ(at(s, 20)[0], 2.0);
  EXPECT_EQ(s.last_step(), 21);
  s.add({StepWindow{0, 0}, StepProfile{3.0}, {}});
  EXPECT_EQ(at(s, 0)[0], 3.0);
  EXPECT_EQ(s.last_step(), 21);
}

TEST(DisturbanceSchedule, FromStepWindow) {
  DisturbanceSchedule s(1, kH);
  s.add({step_window(1.74, 1.81, kH, WindowMode::inclusive), StepProfile{1.0}, {}});
  EXPECT_EQ(at(s, 173)[0], 0.0);
  EXPECT_EQ(at(s, 174)[0], 1.0);
  EXPECT_EQ(at(s, 181)[0], 1.0);
  EXPECT_EQ(at(s, 182)[0], 0.0);
}

TEST(DisturbanceSchedule, ValueNeverAllocates) {
  DisturbanceSchedule s(2, kH);
  s.add({kPaperWindow, LinearProfile{}, {}});
  s.add({StepWindow{0, 1000}, NoiseProfile{1.0, 3}, {1}});
  std::array<double, 2> d{};
  const std::size_t before = test::allocation_count();
  double sum = 0.0;
  for (std::int64_t k = -5; k < 1100; ++k) {
    s.value(k, d);
    sum += d[0] + d[1];
  }
  EXPECT_EQ(test::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(sum));
  // The counter does count: a vector allocates.
  std::vector<double> v(4);
  EXPECT_GT(test::allocation_count(), before);
}

TEST(DisturbanceSchedule, ValueChecksTheSize) {
  DisturbanceSchedule s(2, kH);
  std::array<double, 3> wrong{};
  EXPECT_THROW(s.value(0, wrong), std::invalid_argument);
}

TEST(DisturbanceSchedule, RejectsBadAxes) {
  DisturbanceSchedule s(2, kH);
  try {
    s.add({kPaperWindow, StepProfile{1.0}, {2}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 175);
    EXPECT_STREQ(e.what(), "step profile: axis 2 out of range, expected < 2");
  }
  EXPECT_THROW(s.add({kPaperWindow, StepProfile{1.0}, {1, 1}}), DisturbanceError);
  EXPECT_TRUE(s.empty());
}

TEST(DisturbanceSchedule, RejectsEmptyOrNegativeWindows) {
  DisturbanceSchedule s(1, kH);
  EXPECT_THROW(s.add({StepWindow{}, StepProfile{1.0}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({step_window(1.741, 1.749, kH, WindowMode::strict), StepProfile{1.0}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({StepWindow{-2, 3}, StepProfile{1.0}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({StepWindow{0, std::numeric_limits<std::int64_t>::max()}, StepProfile{1.0}, {}}),
               DisturbanceError);
  EXPECT_TRUE(s.empty());
}

TEST(DisturbanceSchedule, RefusedEventLeavesTheScheduleUnchanged) {
  DisturbanceSchedule s(1, kH);
  s.add({StepWindow{10, 12}, StepProfile{1.0}, {}});
  EXPECT_THROW(s.add({StepWindow{5, 30}, LogProfile{1.1, LogSemantics::strict}, {}}), DisturbanceError);
  EXPECT_EQ(s.events().size(), 1u);
  EXPECT_EQ(s.last_step(), 12);
  EXPECT_EQ(at(s, 5)[0], 0.0);
  EXPECT_EQ(at(s, 11)[0], 1.0);
}

TEST(DisturbanceSchedule, DisturbanceErrorIsAnInvalidArgument) {
  DisturbanceSchedule s(1, kH);
  EXPECT_THROW(s.add({kPaperWindow, LogProfile{1.1, LogSemantics::strict}, {}}), std::invalid_argument);
}

TEST(DisturbanceSchedule, ValidatesConstruction) {
  EXPECT_THROW(DisturbanceSchedule(0, kH), std::invalid_argument);
  EXPECT_THROW(DisturbanceSchedule(2, 0.0), std::invalid_argument);
  EXPECT_THROW(DisturbanceSchedule(2, -0.01), std::invalid_argument);
  EXPECT_THROW(DisturbanceSchedule(2, std::nan("")), std::invalid_argument);
  EXPECT_THROW(DisturbanceSchedule(2, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace pma
