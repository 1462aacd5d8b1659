#include "controller/core/pid.hpp"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>

namespace pma {
namespace {

TEST(Pid, SaturatesAndDoesNotWindUp) {
  PidParams p;
  p.kp = 2.0;
  p.ki = 1.0;
  p.kd = 0.5;
  p.u_min = -1.0;
  p.u_max = 1.0;
  p.h = 0.1;
  PidController c(1, p);
  std::array<double, 1> u{};
  c.update(0, std::array{1.0}, std::array{0.0}, u);
  // e = 1: 2 + 0.1 + 0 = 2.1 saturates at 1; integrating would wind up further, so I stays 0
  EXPECT_EQ(u[0], 1.0);
  c.update(1, std::array{1.0}, std::array{0.5}, u);
  // e = 0.5: 1 + (0 + 0.05) + 0.5 (0.5 - 1)/0.1 = -1.45 saturates at -1; e > 0 does not wind it up: I = 0.05
  EXPECT_EQ(u[0], -1.0);
  c.update(2, std::array{1.0}, std::array{0.5}, u);
  // e = 0.5: 1 + 0.1 + 0 = 1.1 -> 1
  EXPECT_EQ(u[0], 1.0);
  c.update(3, std::array{1.0}, std::array{0.6}, u);
  // e = 0.4: I = 0.05 + 0.04 (the k=0 and k=2 steps wound up and were dropped), D = 0.5 (0.4 - 0.5)/0.1:
  // 0.8 + 0.09 - 0.5 = 0.39 (with windup I would be 0.24 and u 0.54)
  EXPECT_NEAR(u[0], 0.39, 1e-12);
}

TEST(Pid, UnlimitedIsPlainPid) {
  PidParams p;
  p.kp = 2.0;
  p.ki = 1.0;
  p.kd = 0.0;
  p.h = 0.1;
  PidController c(1, p);
  std::array<double, 1> u{};
  c.update(0, std::array{1.0}, std::array{0.0}, u);
  EXPECT_NEAR(u[0], 2.1, 1e-15);
  c.update(1, std::array{1.0}, std::array{0.5}, u);
  EXPECT_NEAR(u[0], 1.0 + 0.15, 1e-15);
}

TEST(Pid, RejectsBadLimits) {
  PidParams p;
  p.u_min = 1.0;
  p.u_max = -1.0;
  EXPECT_THROW(PidController(1, p), std::invalid_argument);
}

}  // namespace
}  // namespace pma
