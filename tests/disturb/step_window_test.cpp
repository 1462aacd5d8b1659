#include "disturb/core/step_window.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pma {
namespace {

TEST(StepWindow, PaperWindowStrict) {
  // (1.74, 1.81), h = 0.01: t_174 = 1.74 and t_181 = 1.81 are on the bounds, hence out.
  const StepWindow w = step_window(1.74, 1.81, 0.01, WindowMode::strict);
  EXPECT_EQ(w.first, 175);
  EXPECT_EQ(w.last, 180);
  EXPECT_EQ(w.size(), 6);
  EXPECT_FALSE(w.contains(174));
  EXPECT_TRUE(w.contains(175));
  EXPECT_TRUE(w.contains(180));
  EXPECT_FALSE(w.contains(181));
}

TEST(StepWindow, PaperWindowInclusive) {
  const StepWindow w = step_window(1.74, 1.81, 0.01, WindowMode::inclusive);
  EXPECT_EQ(w.first, 174);
  EXPECT_EQ(w.last, 181);
  EXPECT_EQ(w.size(), 8);
}

TEST(StepWindow, BoundNotExactlyRepresentable) {
  // 0.3 / 0.1 = 2.9999999999999996 and 0.6 / 0.1 = 5.999999999999999: t_3 = 0.3 and t_6 = 0.6 are the bounds.
  ASSERT_LT(0.3 / 0.1, 3.0);
  ASSERT_LT(0.6 / 0.1, 6.0);
  const StepWindow strict = step_window(0.3, 0.6, 0.1, WindowMode::strict);
  EXPECT_EQ(strict.first, 4);  // a naive floor(2.99..) + 1 = 3 would disturb t = 0.3
  EXPECT_EQ(strict.last, 5);
  const StepWindow inclusive = step_window(0.3, 0.6, 0.1, WindowMode::inclusive);
  EXPECT_EQ(inclusive.first, 3);
  EXPECT_EQ(inclusive.last, 6);  // a naive floor(5.99..) = 5 would drop t = 0.6
}

TEST(StepWindow, FinerStepScalesTheWindow) {
  const StepWindow strict = step_window(1.74, 1.81, 0.001, WindowMode::strict);
  EXPECT_EQ(strict.first, 1741);
  EXPECT_EQ(strict.last, 1809);
  EXPECT_EQ(strict.size(), 69);
  const StepWindow inclusive = step_window(1.74, 1.81, 0.001, WindowMode::inclusive);
  EXPECT_EQ(inclusive.first, 1740);
  EXPECT_EQ(inclusive.last, 1810);
}

TEST(StepWindow, ToleranceIsNarrow) {
  // 1e-7 h past a step is far beyond the 1e-9 h tolerance: the step is strictly inside.
  const StepWindow w = step_window(1.74 - 1e-9, 1.81 + 1e-9, 0.01, WindowMode::strict);
  EXPECT_EQ(w.first, 174);
  EXPECT_EQ(w.last, 181);
  const StepWindow v = step_window(1.74 + 1e-9, 1.81 - 1e-9, 0.01, WindowMode::inclusive);
  EXPECT_EQ(v.first, 175);
  EXPECT_EQ(v.last, 180);
}

TEST(StepWindow, WindowFromTimeZero) {
  const StepWindow inclusive = step_window(0.0, 0.05, 0.01, WindowMode::inclusive);
  EXPECT_EQ(inclusive.first, 0);
  EXPECT_EQ(inclusive.last, 5);
  const StepWindow strict = step_window(0.0, 0.05, 0.01, WindowMode::strict);
  EXPECT_EQ(strict.first, 1);
  EXPECT_EQ(strict.last, 4);
}

TEST(StepWindow, NarrowerThanOneStepIsEmpty) {
  const StepWindow w = step_window(1.741, 1.749, 0.01, WindowMode::strict);
  EXPECT_EQ(w.first, 175);
  EXPECT_EQ(w.last, 174);
  EXPECT_EQ(w.size(), 0);
  EXPECT_FALSE(w.contains(174));
  EXPECT_FALSE(w.contains(175));
  // Two adjacent steps, strict: nothing lies strictly between them.
  EXPECT_EQ(step_window(1.74, 1.75, 0.01, WindowMode::strict).size(), 0);
  EXPECT_EQ(step_window(1.74, 1.75, 0.01, WindowMode::inclusive).size(), 2);
}

TEST(StepWindow, DefaultIsEmpty) {
  const StepWindow w;
  EXPECT_EQ(w.size(), 0);
  EXPECT_FALSE(w.contains(0));
}

TEST(StepWindow, RejectsInvalidInput) {
  const double nan = std::nan("");
  const double inf = std::numeric_limits<double>::infinity();
  for (const WindowMode mode : {WindowMode::strict, WindowMode::inclusive}) {
    EXPECT_THROW((void)step_window(nan, 1.81, 0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.74, inf, 0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.74, 1.81, nan, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.74, 1.81, 0.0, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.74, 1.81, -0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.81, 1.74, 0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(1.74, 1.74, 0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(-0.01, 1.81, 0.01, mode), std::invalid_argument);
    EXPECT_THROW((void)step_window(0.0, 1e300, 1e-300, mode), std::invalid_argument);  // t_beta / h overflows
  }
}

}  // namespace
}  // namespace pma
