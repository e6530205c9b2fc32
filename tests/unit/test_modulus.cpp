// Three-point bending modulus (paper eqs 2-3) and the elastic-slope fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/modulus.hpp"
#include "solver/error.hpp"

using namespace plantdem::analysis;

TEST(Modulus, HollowCircleSecondMoment) {
  // Solid rod when the wall reaches the axis: pi d^4 / 64.
  EXPECT_NEAR(hollow_circle_second_moment(0.01, 0.005), std::numbers::pi * 1e-8 / 64, 1e-22);
  // d = 12 mm, h = 2 mm: pi (12^4 - 8^4) / 64 mm^4 = 816.81 mm^4 (hand-computed).
  EXPECT_NEAR(hollow_circle_second_moment(0.012, 0.002), 816.814e-12, 0.001e-12);
}

TEST(Modulus, SyntheticCurveGivesItsModulus) {
  // SYNTHETIC load-deflection curve: a seating toe, a straight elastic part of slope k = 48 E I / L^3
  // for E = 16.69 MPa (paper's petiole), then yielding; 50 Hz at 60 mm/min (1 mm/s, the paper's rig),
  // with 0.02 N Gaussian noise (1 % of the instrument's 0-1000 N range is far larger; 0.02 N is a
  // quiet load cell at this load).
  const double E = 16.69e6, L = 0.04, d = 0.012, h = 0.002;
  const double I = hollow_circle_second_moment(d, h);
  const double k = 48 * E * I / (L * L * L);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<double> s, f;
  for (int i = 0; i < 400; ++i) {
    const double x = i * 0.02e-3;  // 0.02 mm per sample
    double y;
    if (x < 0.5e-3) y = k * x * x / (2 * 0.5e-3);                 // toe: stiffening contact
    else if (x < 4e-3) y = k * (x - 0.25e-3);                      // elastic, tangent to the toe
    else y = k * (4e-3 - 0.25e-3) + 0.2 * k * (x - 4e-3);          // past the elastic limit
    s.push_back(x);
    f.push_back(y + noise(rng));
  }
  const auto fit = fit_elastic_slope(s, f, "synthetic");
  // The steepest straight window lies in the elastic part: slope within 1 % (noise is 0.02 N on
  // forces of 1-10 N over 80-sample windows).
  EXPECT_NEAR(fit.slope, k, 0.01 * k);
  EXPECT_NEAR(three_point_bending_modulus(fit.slope, L, I), E, 0.01 * E);
  // The elastic limit is found near 4 mm, where the curve bends (one window of tolerance).
  EXPECT_NEAR(fit.elastic_limit_deflection, 4e-3, 0.3e-3);
}

TEST(Modulus, TooFewSamplesIsAnInputError) {
  EXPECT_THROW(fit_elastic_slope({0, 1e-3, 2e-3}, {0, 1, 2}, "short.csv"), plantdem::InputError);
}
