#include "optimizer/core/search_space.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace pma::optimizer {
namespace {

std::string error_of(std::vector<Parameter> p) {
  try {
    SearchSpace s(std::move(p));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no exception";
}

TEST(SearchSpace, InvalidBoundsNameTheParameterAndTheProblem) {
  EXPECT_EQ(error_of({{"kp", 100.0, 0.01, true}}),
            "parameter 'kp': expected lower bound < upper bound, got lower 100 >= upper 0.01");
  EXPECT_EQ(error_of({{"ki", 2.0, 2.0, false}}),
            "parameter 'ki': expected lower bound < upper bound, got lower 2 >= upper 2");
  EXPECT_EQ(error_of({{"k_beta", 0.0, 10.0, true}}),
            "parameter 'k_beta': a log-scaled parameter needs a lower bound > 0, got 0");
  EXPECT_EQ(error_of({{"k_alpha", -1.0, 10.0, true}}),
            "parameter 'k_alpha': a log-scaled parameter needs a lower bound > 0, got -1");
  EXPECT_NE(error_of({{"x", 0.0, INFINITY, false}}).find("parameter 'x': expected finite bounds"), std::string::npos);
  EXPECT_NE(error_of({{"x", NAN, 1.0, false}}).find("parameter 'x': expected finite bounds"), std::string::npos);
  EXPECT_EQ(error_of({{"kp", 0.1, 1.0, false}, {"kp", 0.1, 1.0, false}}), "parameter 'kp': given twice");
  EXPECT_EQ(error_of({}), "search space: expected at least one parameter to tune");
  EXPECT_EQ(error_of({{"", 0.0, 1.0, false}}), "search space: expected every parameter to have a name");
  // Negative bounds are fine without log.
  EXPECT_EQ(error_of({{"x", -3.0, -1.0, false}}), "no exception");
}

TEST(SearchSpace, LinearAndLogMaps) {
  const SearchSpace s({{"lin", -2.0, 6.0, false}, {"log", 1e-2, 1e2, true}});
  const auto u = s.to_unit(std::vector<double>{2.0, 1.0});
  EXPECT_DOUBLE_EQ(u[0], 0.5);
  EXPECT_DOUBLE_EQ(u[1], 0.5);  // log10(1) is half-way between -2 and 2
  const auto x = s.from_unit(std::vector<double>{0.25, 0.75});
  EXPECT_DOUBLE_EQ(x[0], 0.0);
  EXPECT_NEAR(x[1], 10.0, 1e-12);
  const auto centre = s.from_unit(s.centre());
  EXPECT_DOUBLE_EQ(centre[0], 2.0);
  EXPECT_NEAR(centre[1], 1.0, 1e-15);  // the geometric mean of the bounds
}

TEST(SearchSpace, EndsOfTheCubeAreTheBoundsExactly) {
  const SearchSpace s({{"a", 0.1, 2000.0, true}, {"b", 1e-3, 10.0, true}, {"c", -0.3, 0.7, false}});
  EXPECT_EQ(s.from_unit(std::vector<double>{0.0, 0.0, 0.0}), (std::vector<double>{0.1, 1e-3, -0.3}));
  EXPECT_EQ(s.from_unit(std::vector<double>{1.0, 1.0, 1.0}), (std::vector<double>{2000.0, 10.0, 0.7}));
  // Outside the cube: projected.
  EXPECT_EQ(s.from_unit(std::vector<double>{-3.0, 7.0, 1.5}), (std::vector<double>{0.1, 10.0, 0.7}));
  // Every point of a fine sweep maps into the box, whatever the rounding of 10^x.
  for (int i = 0; i <= 10000; ++i) {
    const double t = i / 10000.0;
    ASSERT_TRUE(s.contains(s.from_unit(std::vector<double>{t, 1.0 - t, t}))) << t;
  }
}

TEST(SearchSpace, RoundTrip) {
  const SearchSpace s({{"kp", 0.01, 100.0, true}, {"x", -1.0, 1.0, false}});
  for (const double kp : {0.01, 0.37, 1.0, 42.0, 100.0}) {
    const auto back = s.from_unit(s.to_unit(std::vector<double>{kp, 0.25}));
    EXPECT_NEAR(back[0] / kp, 1.0, 1e-13);
    EXPECT_NEAR(back[1], 0.25, 1e-15);
  }
  // A start point outside the box is projected onto it.
  EXPECT_EQ(s.to_unit(std::vector<double>{1e6, -5.0}), (std::vector<double>{1.0, 0.0}));
  EXPECT_THROW((void)s.to_unit(std::vector<double>{1.0}), std::invalid_argument);
}

TEST(SearchSpace, Contains) {
  const SearchSpace s({{"a", 0.0, 1.0, false}});
  EXPECT_TRUE(s.contains(std::vector<double>{0.0}));
  EXPECT_TRUE(s.contains(std::vector<double>{1.0}));
  EXPECT_FALSE(s.contains(std::vector<double>{1.0000001}));
  EXPECT_FALSE(s.contains(std::vector<double>{NAN}));
  EXPECT_FALSE(s.contains(std::vector<double>{0.5, 0.5}));
}

}  // namespace
}  // namespace pma::optimizer
