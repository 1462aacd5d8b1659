// The values of every profile, by hand, through DisturbanceSchedule (which is where profiles are evaluated).
#include "disturb/core/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "disturb/core/disturbance_schedule.hpp"
#include "disturb/core/step_window.hpp"

namespace pma {
namespace {

constexpr double kH = 0.01;
const StepWindow kPaperWindow{175, 180};  // strict (1.74, 1.81), h = 0.01

std::vector<double> at(const DisturbanceSchedule& s, std::int64_t k) {
  std::vector<double> d(s.dim(), -1.0);  // -1 shows an entry value() forgot to write
  s.value(k, d);
  return d;
}

DisturbanceSchedule schedule_of(DisturbanceProfile profile, std::size_t dim = 1, StepWindow w = kPaperWindow,
                                std::vector<std::size_t> axes = {}) {
  DisturbanceSchedule s(dim, kH);
  s.add({w, std::move(profile), std::move(axes)});
  return s;
}

TEST(Profile, Names) {
  EXPECT_EQ(profile_name(LinearProfile{}), "linear");
  EXPECT_EQ(profile_name(LogProfile{}), "log");
  EXPECT_EQ(profile_name(StepProfile{}), "step");
  EXPECT_EQ(profile_name(PulseProfile{}), "pulse");
  EXPECT_EQ(profile_name(RampProfile{}), "ramp");
  EXPECT_EQ(profile_name(SinusoidProfile{}), "sinusoid");
  EXPECT_EQ(profile_name(NoiseProfile{}), "noise");
  EXPECT_EQ(profile_name(ValuesProfile{}), "values");
}

TEST(Profile, DefaultsAreThePaperCases) {
  const LinearProfile linear;
  EXPECT_EQ(linear.initial, 0.1);
  EXPECT_EQ(linear.increment, 0.1);
  const LogProfile log;
  EXPECT_EQ(log.initial, 1.1);
  EXPECT_EQ(log.semantics, LogSemantics::abs);
}

TEST(LinearProfile, PaperCaseOne) {
  const DisturbanceSchedule s = schedule_of(LinearProfile{});
  EXPECT_EQ(at(s, 174)[0], 0.0);
  const double expected[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (std::int64_t k = 175; k <= 180; ++k) EXPECT_NEAR(at(s, k)[0], expected[k - 175], 1e-15) << "k = " << k;
  EXPECT_EQ(at(s, 181)[0], 0.0);
  // The recurrence as the paper's MATLAB runs it: 0.1 + 0.1 + 0.1 is 0.30000000000000004.
  EXPECT_EQ(at(s, 177)[0], 0.1 + 0.1 + 0.1);
}

TEST(LinearProfile, OwnInitialAndIncrement) {
  const DisturbanceSchedule s = schedule_of(LinearProfile{-1.0, 0.25}, 1, StepWindow{10, 13});
  EXPECT_EQ(at(s, 10)[0], -1.0);
  EXPECT_EQ(at(s, 11)[0], -0.75);
  EXPECT_EQ(at(s, 12)[0], -0.5);
  EXPECT_EQ(at(s, 13)[0], -0.25);
  EXPECT_EQ(at(s, 14)[0], 0.0);
}

TEST(LogProfile, AbsSequenceByHand) {
  const DisturbanceSchedule s = schedule_of(LogProfile{}, 2);
  // 1.1, ln 1.1, ln(ln 1.1), then ln|.|: hand values to 16 digits.
  const double expected[] = {1.1,
                             0.09531017980432493,   // ln 1.1
                             -2.3506186555132937,   // ln 0.0953...
                             0.8546785511750803,    // ln 2.3506...
                             -0.1570298442753045,   // ln 0.8546...
                             -1.8513194007733134};  // ln 0.1570...
  for (std::int64_t k = 175; k <= 180; ++k) {
    const std::vector<double> d = at(s, k);
    EXPECT_NEAR(d[0], expected[k - 175], 1e-12) << "k = " << k;
    EXPECT_EQ(d[1], d[0]) << "k = " << k;
  }
  EXPECT_EQ(at(s, 181)[0], 0.0);
}

TEST(LogProfile, StrictRefusesTheFirstLogOfANegativeNumber) {
  DisturbanceSchedule s(2, kH);
  try {
    s.add({kPaperWindow, LogProfile{1.1, LogSemantics::strict}, {}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 178);  // j = 3: ln(-2.3506)
    EXPECT_STREQ(e.what(), "log profile (strict): ln(-2.3506) at step 178 is not real");
  }
  EXPECT_TRUE(s.empty());
}

TEST(LogProfile, StrictAcceptsAWindowThatEndsBeforeTheNegativeLog) {
  // Steps 175..177 apply 1.1, 0.0953, -2.35: the log of the negative value is never taken.
  const DisturbanceSchedule s = schedule_of(LogProfile{1.1, LogSemantics::strict}, 1, StepWindow{175, 177});
  EXPECT_NEAR(at(s, 177)[0], -2.3506186555132937, 1e-12);
}

TEST(LogProfile, LogOfZeroIsAlwaysRefused) {
  // d_0 = 1 at 175, d_1 = ln 1 = 0 at 176, d_2 = ln 0 at 177.
  for (const LogSemantics semantics : {LogSemantics::abs, LogSemantics::strict}) {
    DisturbanceSchedule s(1, kH);
    try {
      s.add({kPaperWindow, LogProfile{1.0, semantics}, {}});
      FAIL() << "expected DisturbanceError";
    } catch (const DisturbanceError& e) {
      EXPECT_EQ(e.step(), 177);
      EXPECT_STREQ(e.what(), "log profile: ln(0) at step 177 is not finite");
    }
  }
  // -1: ln|-1| = 0 at 176, then ln 0 at 177 in abs mode; strict already refuses ln(-1) at 176.
  DisturbanceSchedule s(1, kH);
  try {
    s.add({kPaperWindow, LogProfile{-1.0, LogSemantics::abs}, {}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 177);
  }
  try {
    s.add({kPaperWindow, LogProfile{-1.0, LogSemantics::strict}, {}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 176);
  }
}

TEST(StepProfile, ConstantOverTheWindow) {
  const DisturbanceSchedule s = schedule_of(StepProfile{-0.7}, 1);
  EXPECT_EQ(at(s, 174)[0], 0.0);
  for (std::int64_t k = 175; k <= 180; ++k) EXPECT_EQ(at(s, k)[0], -0.7) << "k = " << k;
  EXPECT_EQ(at(s, 181)[0], 0.0);
}

TEST(PulseProfile, HandPattern) {
  // width 2, period 3 from step 10: on on off on on off on.
  const DisturbanceSchedule s = schedule_of(PulseProfile{0.5, 2, 3}, 1, StepWindow{10, 16});
  const double expected[] = {0.5, 0.5, 0.0, 0.5, 0.5, 0.0, 0.5};
  for (std::int64_t k = 10; k <= 16; ++k) EXPECT_EQ(at(s, k)[0], expected[k - 10]) << "k = " << k;
  EXPECT_EQ(at(s, 17)[0], 0.0);
}

TEST(PulseProfile, DefaultAlternates) {
  const DisturbanceSchedule s = schedule_of(PulseProfile{}, 1, StepWindow{3, 6});
  EXPECT_EQ(at(s, 3)[0], 1.0);
  EXPECT_EQ(at(s, 4)[0], 0.0);
  EXPECT_EQ(at(s, 5)[0], 1.0);
  EXPECT_EQ(at(s, 6)[0], 0.0);
}

TEST(PulseProfile, RejectsBadWidthAndPeriod) {
  DisturbanceSchedule s(1, kH);
  EXPECT_THROW(s.add({kPaperWindow, PulseProfile{1.0, 0, 2}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, PulseProfile{1.0, 1, 0}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, PulseProfile{1.0, -1, 2}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, PulseProfile{1.0, 3, 2}, {}}), DisturbanceError);
  try {
    s.add({kPaperWindow, PulseProfile{1.0, 0, 2}, {}});
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 175);
  }
  EXPECT_TRUE(s.empty());
}

TEST(RampProfile, StartsAtOffsetOnTheFirstStep) {
  // offset + slope (t_k - t_175) = 0.5 + 2 * 0.01 j
  const DisturbanceSchedule s = schedule_of(RampProfile{2.0, 0.5}, 1, StepWindow{175, 178});
  EXPECT_EQ(at(s, 174)[0], 0.0);
  EXPECT_NEAR(at(s, 175)[0], 0.50, 1e-15);
  EXPECT_NEAR(at(s, 176)[0], 0.52, 1e-15);
  EXPECT_NEAR(at(s, 177)[0], 0.54, 1e-15);
  EXPECT_NEAR(at(s, 178)[0], 0.56, 1e-15);
  EXPECT_EQ(at(s, 179)[0], 0.0);
}

TEST(SinusoidProfile, AbsoluteTimeHandValues) {
  // f = 25 Hz, h = 0.01: the argument advances by pi/2 a step; t_10 = 0.1 gives 2 pi 25 0.1 = 5 pi.
  //   k = 10: 2 sin(5 pi + 0.5)   = -2 sin 0.5
  //   k = 11: 2 sin(5.5 pi + 0.5) = -2 cos 0.5
  //   k = 12: 2 sin(6 pi + 0.5)   =  2 sin 0.5
  //   k = 13: 2 sin(6.5 pi + 0.5) =  2 cos 0.5
  const DisturbanceSchedule s = schedule_of(SinusoidProfile{2.0, 25.0, 0.5}, 1, StepWindow{10, 13});
  const double sin05 = 0.479425538604203;
  const double cos05 = 0.8775825618903728;
  EXPECT_NEAR(at(s, 10)[0], -2.0 * sin05, 1e-12);
  EXPECT_NEAR(at(s, 11)[0], -2.0 * cos05, 1e-12);
  EXPECT_NEAR(at(s, 12)[0], 2.0 * sin05, 1e-12);
  EXPECT_NEAR(at(s, 13)[0], 2.0 * cos05, 1e-12);
  EXPECT_EQ(at(s, 9)[0], 0.0);
  EXPECT_EQ(at(s, 14)[0], 0.0);
}

TEST(NoiseProfile, SameSeedSameValuesOtherSeedOtherValues) {
  const DisturbanceSchedule a = schedule_of(NoiseProfile{0.5, 42}, 2);
  const DisturbanceSchedule b = schedule_of(NoiseProfile{0.5, 42}, 2);
  const DisturbanceSchedule c = schedule_of(NoiseProfile{0.5, 43}, 2);
  for (std::int64_t k = 175; k <= 180; ++k) {
    EXPECT_EQ(at(a, k), at(b, k)) << "k = " << k;
    EXPECT_NE(at(a, k)[0], at(c, k)[0]) << "k = " << k;
    EXPECT_NE(at(a, k)[1], at(c, k)[1]) << "k = " << k;
  }
  // stddev times the documented generator (golden values in white_noise_test.cpp).
  EXPECT_NEAR(at(a, 175)[0], 0.5 * 1.8756659825927977, 1e-14);
  EXPECT_NEAR(at(a, 175)[1], 0.5 * -0.6631827512945608, 1e-14);
  EXPECT_EQ(at(a, 174), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(at(a, 181), (std::vector<double>{0.0, 0.0}));
}

TEST(NoiseProfile, StatisticsOfALongWindow) {
  // N = 40000 steps, 2 axes, stddev 0.5. Tolerances are 4 standard errors:
  //   mean:        4 sigma / sqrt(N)            = 0.01
  //   std:         4 sigma / sqrt(2 N)          = 0.0071
  //   P(|d| < sigma) = 0.6827:  4 sqrt(p (1 - p) / N) = 0.0093 (a uniform of the same std gives 0.577)
  //   correlation across axes and lag-1:  4 / sqrt(N) = 0.02
  constexpr std::int64_t kN = 40000;
  constexpr double kSigma = 0.5;
  const DisturbanceSchedule s = schedule_of(NoiseProfile{kSigma, 2024}, 2, StepWindow{0, kN - 1});
  double sum[2] = {0, 0}, sum_sq[2] = {0, 0}, cross = 0, lag = 0, prev = 0;
  int within[2] = {0, 0};
  std::vector<double> d(2);
  for (std::int64_t k = 0; k < kN; ++k) {
    s.value(k, d);
    for (int i = 0; i < 2; ++i) {
      sum[i] += d[i];
      sum_sq[i] += d[i] * d[i];
      within[i] += std::abs(d[i]) < kSigma ? 1 : 0;
    }
    cross += d[0] * d[1];
    if (k > 0) lag += d[0] * prev;
    prev = d[0];
  }
  const double n = static_cast<double>(kN);
  for (int i = 0; i < 2; ++i) {
    const double mean = sum[i] / n;
    EXPECT_NEAR(mean, 0.0, 0.01) << "axis " << i;
    EXPECT_NEAR(std::sqrt(sum_sq[i] / n - mean * mean), kSigma, 0.0071) << "axis " << i;
    EXPECT_NEAR(within[i] / n, 0.6827, 0.0093) << "axis " << i;
  }
  const double var = kSigma * kSigma;
  EXPECT_NEAR(cross / n / var, 0.0, 0.02);
  EXPECT_NEAR(lag / (n - 1) / var, 0.0, 0.02);
}

TEST(NoiseProfile, AxesAreIndependentNotCopies) {
  const DisturbanceSchedule s = schedule_of(NoiseProfile{1.0, 5}, 3, kPaperWindow);
  for (std::int64_t k = 175; k <= 180; ++k) {
    const std::vector<double> d = at(s, k);
    EXPECT_NE(d[0], d[1]);
    EXPECT_NE(d[1], d[2]);
    EXPECT_NE(d[0], d[2]);
  }
}

TEST(NoiseProfile, MaskedAxisKeepsItsOwnStream) {
  // Axis 1 alone gets the same sample as axis 1 of an unmasked event: a mask never reshuffles the noise.
  const DisturbanceSchedule all = schedule_of(NoiseProfile{1.0, 5}, 3);
  const DisturbanceSchedule one = schedule_of(NoiseProfile{1.0, 5}, 3, kPaperWindow, {1});
  const std::vector<double> d = at(one, 177);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_EQ(d[1], at(all, 177)[1]);
  EXPECT_EQ(d[2], 0.0);
}

TEST(NoiseProfile, RejectsNegativeOrNonFiniteStddev) {
  DisturbanceSchedule s(1, kH);
  EXPECT_THROW(s.add({kPaperWindow, NoiseProfile{-0.1, 1}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, NoiseProfile{std::nan(""), 1}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, NoiseProfile{std::numeric_limits<double>::infinity(), 1}, {}}), DisturbanceError);
  s.add({kPaperWindow, NoiseProfile{0.0, 1}, {}});  // stddev 0 is a (silent) valid noise
  EXPECT_EQ(at(s, 177)[0], 0.0);
}

TEST(ValuesProfile, BroadcastRowsToTheMaskedAxes) {
  const DisturbanceSchedule s = schedule_of(ValuesProfile{{{1.5}, {-2.0}, {0.25}}}, 3, StepWindow{20, 22}, {0, 2});
  EXPECT_EQ(at(s, 20), (std::vector<double>{1.5, 0.0, 1.5}));
  EXPECT_EQ(at(s, 21), (std::vector<double>{-2.0, 0.0, -2.0}));
  EXPECT_EQ(at(s, 22), (std::vector<double>{0.25, 0.0, 0.25}));
  EXPECT_EQ(at(s, 23), (std::vector<double>{0.0, 0.0, 0.0}));
}

TEST(ValuesProfile, PerAxisRowsAndExtraRowsIgnored) {
  // The third row lies beyond the window; a per-axis row only feeds the masked axes.
  const DisturbanceSchedule s = schedule_of(ValuesProfile{{{1.0, 2.0}, {3.0, 4.0}, {9.0, 9.0}}}, 2, StepWindow{5, 6});
  EXPECT_EQ(at(s, 5), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(at(s, 6), (std::vector<double>{3.0, 4.0}));
  EXPECT_EQ(at(s, 7), (std::vector<double>{0.0, 0.0}));
  const DisturbanceSchedule masked = schedule_of(ValuesProfile{{{1.0, 2.0}, {3.0, 4.0}}}, 2, StepWindow{5, 6}, {1});
  EXPECT_EQ(at(masked, 5), (std::vector<double>{0.0, 2.0}));
  EXPECT_EQ(at(masked, 6), (std::vector<double>{0.0, 4.0}));
}

TEST(ValuesProfile, RejectsTooFewRowsWrongWidthAndNonFinite) {
  DisturbanceSchedule s(2, kH);
  try {
    s.add({kPaperWindow, ValuesProfile{{{1.0}, {2.0}}}, {}});  // 2 rows for 6 steps
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 175);
  }
  try {
    s.add({StepWindow{5, 7}, ValuesProfile{{{1.0}, {1.0, 2.0, 3.0}, {1.0}}}, {}});  // 3 values, dim 2
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 6);
  }
  EXPECT_THROW(s.add({StepWindow{5, 6}, ValuesProfile{{{1.0}, {}}}, {}}), DisturbanceError);
  try {
    s.add({StepWindow{5, 7}, ValuesProfile{{{1.0}, {1.0}, {0.0, std::nan("")}}}, {}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 7);
  }
  EXPECT_TRUE(s.empty());
}

TEST(Profile, NonFiniteParametersAreRefused) {
  DisturbanceSchedule s(1, kH);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(s.add({kPaperWindow, LinearProfile{inf, 0.1}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, LinearProfile{0.1, std::nan("")}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, LogProfile{inf, LogSemantics::abs}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, StepProfile{inf}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, PulseProfile{inf, 1, 2}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, RampProfile{inf, 0.0}, {}}), DisturbanceError);
  EXPECT_THROW(s.add({kPaperWindow, SinusoidProfile{1.0, inf, 0.0}, {}}), DisturbanceError);
  EXPECT_TRUE(s.empty());
}

TEST(Profile, OverflowingValueIsRefusedAtItsStep) {
  // 1e308 + 1e308 = inf at j = 1.
  DisturbanceSchedule s(1, kH);
  try {
    s.add({kPaperWindow, LinearProfile{1e308, 1e308}, {}});
    FAIL() << "expected DisturbanceError";
  } catch (const DisturbanceError& e) {
    EXPECT_EQ(e.step(), 176);
    EXPECT_STREQ(e.what(), "linear profile: value inf at step 176 is not finite");
  }
}

}  // namespace
}  // namespace pma
