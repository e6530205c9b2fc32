// Plackett-Burman 12-run design: orthogonality and balance, and recovery of known effects.
#include <gtest/gtest.h>

#include <random>

#include "analysis/designs.hpp"
#include "solver/error.hpp"

using namespace plantdem::analysis;

TEST(PlackettBurman, ColumnsAreBalancedAndOrthogonal) {
  const auto d = plackett_burman_12();
  ASSERT_EQ(d.size(), 12u);
  for (std::size_t a = 0; a < 11; ++a) {
    int sum = 0;
    for (std::size_t r = 0; r < 12; ++r) sum += d[r][a];
    EXPECT_EQ(sum, 0) << "column " << a;  // six runs high, six low: exact by construction
    for (std::size_t b = a + 1; b < 11; ++b) {
      int dot = 0;
      for (std::size_t r = 0; r < 12; ++r) dot += d[r][a] * d[r][b];
      EXPECT_EQ(dot, 0) << a << "," << b;  // the defining property of a Plackett-Burman design
    }
  }
}

TEST(PlackettBurman, KnownEffectsAreRecoveredAndJudged) {
  // SYNTHETIC response: y = 0.8 + 0.10 x1 - 0.06 x3 + noise(sd 0.005); x2, x4, x5 inert.
  // The effect (high minus low) of a coefficient c is 2c.
  const auto d = plackett_burman_12();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 0.005);
  std::vector<double> y;
  for (const auto& run : d) y.push_back(0.8 + 0.10 * run[0] - 0.06 * run[2] + n(rng));
  // alpha = 0.01: with three inert factors a 5 % test would flag one of them about one time in seven.
  const auto e = plackett_burman_effects({"X1", "X2", "X3", "X4", "X5"}, y, 0.01);
  // Each effect is a difference of two means of 6 runs: sd = 0.005 sqrt(2/6) = 0.0029; 4 sd tolerance.
  EXPECT_NEAR(e[0].effect, 0.20, 0.012);
  EXPECT_NEAR(e[2].effect, -0.12, 0.012);
  EXPECT_NEAR(e[1].effect, 0.0, 0.012);
  EXPECT_TRUE(e[0].significant);
  EXPECT_TRUE(e[2].significant);
  EXPECT_FALSE(e[1].significant);
  EXPECT_FALSE(e[3].significant);
  EXPECT_FALSE(e[4].significant);
}

TEST(PlackettBurman, ElevenFactorsLeaveNoErrorEstimateAndAreRefused) {
  std::vector<std::string> names;
  for (int i = 1; i <= 11; ++i) names.push_back("X" + std::to_string(i));
  EXPECT_THROW(plackett_burman_effects(names, std::vector<double>(12, 1.0)), plantdem::InputError);
}
