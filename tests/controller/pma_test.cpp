#include "controller/core/pma.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace pma {
namespace {

// One axis, h = 0.01, (K_p, K_i, k_alpha, k_beta) = (1, 20, 100, 0.1); samples (y*, y) = (0.5, 0.1), (0.6, 0.2).
PmaParams paper_params() {
  PmaParams p;
  p.gains = {PmaGains{1.0, 20.0, 100.0, 0.1}};
  p.h = 0.01;
  return p;
}

std::array<double, 2> two_steps(PmaController& c) {
  std::array<double, 2> out{};
  std::array<double, 1> u{};
  c.update(0, std::array{0.5}, std::array{0.1}, u);
  out[0] = u[0];
  c.update(1, std::array{0.6}, std::array{0.2}, u);
  out[1] = u[0];
  return out;
}

TEST(Pma, FirstStepsByHand) {
  PmaController c(1, paper_params());
  const auto u = two_steps(c);
  // k=0: S = 0.01*20*0.4 = 0.08, U = 100*e^0 - 0.1 = 99.9, u = 7.992
  EXPECT_NEAR(u[0], 7.992, 1e-13);
  // k=1: S = 0.16, U = 99.9 + 100 e^-0.1 - 0.2 = 190.18374180359595, u = 30.429398688575358
  EXPECT_NEAR(u[1], 30.429398688575358, 1e-12);
}

TEST(Pma, TimeClockUsesKTimesH) {
  PmaParams p = paper_params();
  p.decay_clock = PmaDecayClock::time;
  PmaController c(1, p);
  // k=1: U = 99.9 + 100 e^{-0.1*0.01} - 0.2, u = 0.16 U
  EXPECT_NEAR(two_steps(c)[1], 31.936007997334002, 1e-12);
}

TEST(Pma, TrapezoidalIntegral) {
  PmaParams p = paper_params();
  p.integral = IntegralRule::trapezoidal;
  PmaController c(1, p);
  const auto u = two_steps(c);
  EXPECT_NEAR(u[0], 0.04 * 99.9, 1e-13);         // S = h K_i (0.4 + 0) / 2
  EXPECT_NEAR(u[1], 22.822049016431517, 1e-12);  // S = 0.04 + h K_i (0.4 + 0.4) / 2 = 0.12
}

TEST(Pma, MeasurementDelayOneUsesThePreviousSamplePair) {
  PmaParams p = paper_params();
  p.measurement_delay = 1;
  PmaController c(1, p);
  const auto u = two_steps(c);
  EXPECT_EQ(u[0], 0.0);  // u_0 = 0: no earlier sample
  // k=1 from eps_0 = y*_0 - y_0 = 0.5 - 0.1 and y_0 = 0.1, with the exponent of step 1:
  // S = 0.01*20*0.4 = 0.08, U = 100 e^-0.1 - 0.1 = 90.38374180359595, u = 0.08 U
  EXPECT_NEAR(u[1], 7.230699344287676, 1e-12);
  // A third step uses (y*_1, y_1) = (0.6, 0.2): S = 0.08 + 0.01*20*0.4 = 0.16, U += 100 e^-0.2 - 0.2.
  std::array<double, 1> u2{};
  c.update(2, std::array{0.9}, std::array{0.7}, u2);
  EXPECT_NEAR(u2[0], 0.16 * (90.38374180359595 + 100.0 * std::exp(-0.2) - 0.2), 1e-11);
}

TEST(Pma, OutputScaleDivides) {
  PmaParams p = paper_params();
  p.output_scale = 4.0;
  PmaController c(1, p);
  EXPECT_NEAR(two_steps(c)[0], 7.992 / 4.0, 1e-13);
}

TEST(Pma, ZeroFromRestAndResetRestarts) {
  PmaController c(2, paper_params());
  std::array<double, 2> u{1.0, 1.0};
  c.update(0, std::array{0.0, 0.0}, std::array{0.0, 0.0}, u);  // xi_0 = xi*_0 = 0 gives u_0 = 0 (docs/math.md §2)
  EXPECT_EQ(u[0], 0.0);
  EXPECT_EQ(u[1], 0.0);
  const auto first = two_steps(*std::make_unique<PmaController>(1, paper_params()));
  PmaController single(1, paper_params());
  two_steps(single);
  single.reset();
  EXPECT_EQ(two_steps(single), first);
}

TEST(Pma, PerAxisGains) {
  PmaParams p = paper_params();
  p.gains = {PmaGains{1.0, 20.0, 100.0, 0.1}, PmaGains{2.0, 20.0, 100.0, 0.1}};
  PmaController c(2, p);
  std::array<double, 2> u{};
  c.update(0, std::array{0.5, 0.5}, std::array{0.1, 0.1}, u);
  EXPECT_NEAR(u[0], 7.992, 1e-13);
  EXPECT_NEAR(u[1], 0.08 * 2.0 * 99.9, 1e-13);  // U = K_p (100 - 0.1)
}

TEST(Pma, NonFiniteCommandIsHeld) {
  PmaParams p = paper_params();
  p.gains = {PmaGains{1.0, 20.0, 100.0, -1000.0}};  // exp(+1000 k) overflows from k = 1
  PmaController c(1, p);
  std::array<double, 1> u{};
  EXPECT_EQ(c.update(0, std::array{0.5}, std::array{0.1}, u), UpdateStatus::ok);
  EXPECT_NEAR(u[0], 7.992, 1e-13);
  EXPECT_EQ(c.update(1, std::array{0.6}, std::array{0.2}, u), UpdateStatus::held_non_finite);
  EXPECT_NEAR(u[0], 7.992, 1e-13);
  EXPECT_EQ(c.fault_count(), 1);
  c.reset();
  EXPECT_EQ(c.fault_count(), 0);
}

TEST(Pma, SetGainsValidatesAndApplies) {
  PmaController c(2, paper_params());
  EXPECT_THROW(c.set_gains({PmaGains{}, PmaGains{}, PmaGains{}}), std::invalid_argument);
  EXPECT_THROW(c.set_gains({PmaGains{std::nan(""), 1.0, 1.0, 1.0}}), std::invalid_argument);
  EXPECT_EQ(c.params().gains.front(), paper_params().gains.front());  // unchanged after refusals
  c.set_gains({PmaGains{3.0, 20.0, 100.0, 0.1}});
  std::array<double, 2> u{};
  c.update(0, std::array{0.5, 0.5}, std::array{0.1, 0.1}, u);
  EXPECT_NEAR(u[1], 0.08 * 3.0 * 99.9, 1e-12);
}

TEST(Pma, RejectsBadParams) {
  PmaParams p = paper_params();
  EXPECT_THROW(PmaController(0, p), std::invalid_argument);
  p.h = 0.0;
  EXPECT_THROW(PmaController(1, p), std::invalid_argument);
  p = paper_params();
  p.output_scale = 0.0;
  EXPECT_THROW(PmaController(1, p), std::invalid_argument);
  p = paper_params();
  p.measurement_delay = 2;
  EXPECT_THROW(PmaController(1, p), std::invalid_argument);
  p = paper_params();
  p.gains = {PmaGains{}, PmaGains{}};
  EXPECT_THROW(PmaController(3, p), std::invalid_argument);
}

}  // namespace
}  // namespace pma
