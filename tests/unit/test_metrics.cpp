// Curve metrics against values computed by hand or by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "analysis/metrics.hpp"

using namespace plantdem::analysis;

namespace {
/// A breakout-like pulse: rise, peak of 200 N at t0 + 0.3 s, decay to 20 N (SYNTHETIC).
double pulse(double t, double t0) {
  const double u = t - t0;
  if (u < 0) return 0.0;
  return 20.0 + 180.0 * (u / 0.3) * std::exp(1.0 - u / 0.3);
}
Series curve(double t0, double dt, double t_end, double offset = 0.0) {
  Series s;
  for (double t = 0; t <= t_end + 1e-12; t += dt) s.t.push_back(t), s.y.push_back(pulse(t, t0) + offset);
  return s;
}
}  // namespace

TEST(Metrics, PearsonOfLinearRelationsIsPlusMinusOne) {
  EXPECT_NEAR(pearson({1, 2, 3, 4}, {3, 5, 7, 9}), 1.0, 1e-15);
  EXPECT_NEAR(pearson({1, 2, 3, 4}, {-1, -2, -3, -4}), -1.0, 1e-15);
  // Hand-computed: x = 1,2,3; y = 1,3,2 -> cov 0.5, var 1 and 1 -> r = 0.5.
  EXPECT_NEAR(pearson({1, 2, 3}, {1, 3, 2}), 0.5, 1e-15);
  EXPECT_EQ(pearson({1, 1, 1}, {1, 2, 3}), 0.0);
}

TEST(Metrics, ImpulseOfAConstantForce) {
  Series s{{0, 0.5, 1.0, 2.0}, {10, 10, 10, 10}};
  EXPECT_NEAR(impulse(s), 20.0, 1e-12);  // 10 N for 2 s
}

TEST(Metrics, ShiftAndOffsetAreRecovered) {
  // Measured starts pulling 0.137 s later and reads 4 N before the pull (load-cell zero offset),
  // sampled at 1 kHz; the simulation at 200 Hz (the paper's 0.005 s save interval).
  const Series measured = curve(0.237, 1e-3, 2.0, 4.0);
  const Series simulated = curve(0.100, 5e-3, 2.0);
  AlignOptions opt;
  opt.baseline_samples = 100;
  const auto c = compare_curves(measured, simulated, opt);
  EXPECT_NEAR(c.offset, 4.0, 1e-9);         // exact: the first 100 samples are pre-pull
  EXPECT_NEAR(c.shift, 0.137, 2e-3);        // within 2 shift steps of 1 ms
  EXPECT_GT(c.pearson_r, 0.999);            // identical curves once aligned (interpolation only)
  EXPECT_LT(c.nrmse, 0.01);
  EXPECT_NEAR(c.peak_error, 0.0, 0.005);    // the 200 Hz simulated samples straddle the peak
}

TEST(Metrics, ScaledCurveHasTheScaleAsPeakAndImpulseError) {
  Series measured = curve(0.1, 1e-3, 2.0);
  Series simulated = measured;
  for (auto& v : simulated.y) v *= 0.77;  // "23 % low"
  AlignOptions opt;
  opt.max_shift = 0.0;
  const auto c = compare_curves(measured, simulated, opt);
  EXPECT_NEAR(c.peak_error, -0.23, 1e-12);
  EXPECT_NEAR(c.impulse_error, -0.23, 1e-12);
  EXPECT_NEAR(c.pearson_r, 1.0, 1e-12);  // correlation ignores scale: why the paper's index is not enough
}
