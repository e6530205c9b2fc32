// Root tensile data for the root-anchorage effect: the Weibull fit, and the defaults against the real
// measured table (skipped where ../shared/data is absent).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "analysis/root_data.hpp"

using namespace plantdem::analysis;

TEST(RootData, WeibullFitRecoversItsParameters) {
  // 4000 draws from Weibull(shape 3.6, scale 0.154): the MLE's relative sd is about 1.3 %/sqrt(n/100)
  // for the shape; 3 % and 1 % tolerances are several standard errors.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x;
  for (int i = 0; i < 4000; ++i) x.push_back(0.154 * std::pow(-std::log(1.0 - u(rng)), 1.0 / 3.6));
  const auto w = fit_weibull(x);
  EXPECT_NEAR(w.shape, 3.6, 0.03 * 3.6);
  EXPECT_NEAR(w.scale, 0.154, 0.01 * 0.154);
}

TEST(RootData, DefaultsMatchTheMeasuredTable) {
  const std::filesystem::path f = std::string(PLANTDEM_SHARED_DATA) + "/roots/data_rootproperties.csv";
  if (!std::filesystem::exists(f)) GTEST_SKIP() << "real root data absent: " << f;
  const auto m = read_root_properties(f);
  const auto d = default_root_properties();
  EXPECT_EQ(m.samples, 45u);
  // Defaults are the measured values rounded to 3 significant figures: within 0.5 %.
  EXPECT_NEAR(d.modulus_median, m.modulus_median, 0.005 * m.modulus_median);
  EXPECT_NEAR(d.ultimate_strain.shape, m.ultimate_strain.shape, 0.005 * m.ultimate_strain.shape);
  EXPECT_NEAR(d.ultimate_strain.scale, m.ultimate_strain.scale, 0.005 * m.ultimate_strain.scale);
  EXPECT_NEAR(d.ultimate_strength.shape, m.ultimate_strength.shape, 0.005 * m.ultimate_strength.shape);
  EXPECT_NEAR(d.ultimate_strength.scale, m.ultimate_strength.scale, 0.005 * m.ultimate_strength.scale);
  EXPECT_NEAR(d.diameter_median, m.diameter_median, 0.005 * m.diameter_median);
  // The data set's own example (PROVENANCE.md): sample 554 failed at 11.05 MPa; the median strength of
  // all 45 roots lies within a factor 2 of it.
  EXPECT_GT(m.ultimate_strength.median(), 11.05e6 / 2);
  EXPECT_LT(m.ultimate_strength.median(), 11.05e6 * 2);
}
