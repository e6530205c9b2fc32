// Phase segmentation on SYNTHETIC pull curves (tests/unit/pull_fixtures.hpp) whose phase edges are
// known by construction; the expected times are solved here from the noise-free curve definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "analysis/phases.hpp"
#include "pull_fixtures.hpp"
#include "solver/error.hpp"

using namespace plantdem::analysis;
using plantdem::test::SynthPull;

namespace {

Series sample(const std::function<double(double)>& f, double rate, double t_end, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Series s;
  for (int i = 0; i <= static_cast<int>(std::lround(t_end * rate)); ++i) {
    const double t = i / rate;
    s.t.push_back(t);
    s.y.push_back(f(t) + noise * n01(rng));
  }
  return s;
}

/// First t in [a, b] with g(t) >= 0 for increasing g, by bisection.
double solve_rising(const std::function<double(double)>& g, double a, double b) {
  for (int k = 0; k < 60; ++k) {
    const double m = 0.5 * (a + b);
    (g(m) >= 0 ? b : a) = m;
  }
  return 0.5 * (a + b);
}

void expect_contiguous(const PhaseSegmentation& seg) {
  const PhaseWindow* prev = nullptr;
  for (const auto& w : seg.windows) {
    if (!w.found) continue;
    EXPECT_LT(w.t_begin, w.t_end) << phase_name(w.phase);
    if (prev) {
      EXPECT_DOUBLE_EQ(prev->t_end, w.t_begin) << phase_name(prev->phase) << " -> " << phase_name(w.phase);
    }
    prev = &w;
  }
}

}  // namespace

TEST(Phases, FixedClampForceCurveHasAllPhasesWhereConstructed) {
  SynthPull p;  // 0.3 m/s, F_C at 300 N before the pull starts at 0.25 s
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, 2.5, 1.0, 7);
  const Series fc = sample([&](double t) { return p.f_c(t); }, 1000, 2.5, 1.0, 8);
  const auto seg = find_phases(fl, &fc, nullptr, PhaseOptions{}, "synthetic");
  expect_contiguous(seg);
  for (Phase ph : kPhases) EXPECT_TRUE(seg[ph].found) << phase_name(ph);

  const double peak = p.f_l(p.t_pull + p.tau());  // the pulse peaks at tau (weight curve adds a little later)
  const double t_rise5 = solve_rising([&](double t) { return p.f_l(t) - 0.05 * peak; }, p.t_pull, p.t_pull + p.tau());
  EXPECT_NEAR(seg[Phase::clamping].t_end, t_rise5, 0.01);
  EXPECT_NEAR(seg.t_peak, p.t_pull + p.tau(), 0.01);
  // F_C held its set value before the pull: the slip edge falls back to the half rise of F_L.
  EXPECT_EQ(seg.slip_rule, "F_L half rise");
  const double t_half = solve_rising([&](double t) { return p.f_l(t) - 0.5 * peak; }, p.t_pull, p.t_pull + p.tau());
  EXPECT_NEAR(seg[Phase::slip].t_end, t_half, 0.01);
  EXPECT_LT(seg[Phase::breakout].t_begin, seg.t_peak);
  EXPECT_GT(seg[Phase::breakout].t_end, seg.t_peak);
  EXPECT_NEAR(seg.hanging_level, p.weight, 0.5);
  // Hanging starts once the pulse is within 5 % of its height of the weight: x^2 e^{2(1-x)} = 0.05 at x ~ 3.3.
  EXPECT_GT(seg[Phase::hanging].t_begin, p.t_pull + 2.5 * p.tau());
  EXPECT_LT(seg[Phase::hanging].t_begin, p.t_pull + 5.0 * p.tau());
}

TEST(Phases, RisingClampForceEndsSlipWhereThePlatesHold) {
  SynthPull p;
  p.until_no_slip = true;  // F_C keeps rising until t_pull + 0.1 s
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, 2.5, 0.5, 3);
  const Series fc = sample([&](double t) { return p.f_c(t); }, 1000, 2.5, 0.5, 4);
  const auto seg = find_phases(fl, &fc, nullptr, PhaseOptions{}, "synthetic");
  EXPECT_EQ(seg.slip_rule, "F_C plateau");
  const double t95 = solve_rising([&](double t) { return p.f_c(t) - 0.95 * p.clamp_force; }, p.t_clamp0, p.t_grip());
  // t95 lies before the F_L peak at 0.3 m/s (tau ~ 0.087 s): the window is not clipped.
  ASSERT_LT(t95, p.t_pull + p.tau());
  EXPECT_NEAR(seg[Phase::slip].t_end, t95, 0.012);
  expect_contiguous(seg);
}

TEST(Phases, EtaEndsSlipWhenItFallsToOne) {
  SynthPull p;
  const double t_stick = p.t_pull + 0.04;
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, 2.5, 0.5, 5);
  const Series eta = sample([&](double t) { return t > p.t_pull && t < t_stick ? 1.6 : 1.0; }, 1000, 2.5, 0.0, 6);
  const auto seg = find_phases(fl, nullptr, &eta, PhaseOptions{}, "synthetic");
  EXPECT_EQ(seg.slip_rule, "eta");
  EXPECT_NEAR(seg[Phase::slip].t_end, t_stick, 0.012);
}

TEST(Phases, RecordEndingAtThePeakHasNoExtractionOrHanging) {
  SynthPull p;
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, p.t_pull + p.tau() + 0.005, 0.2, 9);
  const auto seg = find_phases(fl, nullptr, nullptr, PhaseOptions{}, "synthetic");
  EXPECT_TRUE(seg[Phase::breakout].found);
  EXPECT_FALSE(seg[Phase::extraction].found);
  EXPECT_FALSE(seg[Phase::hanging].found);
  EXPECT_DOUBLE_EQ(seg[Phase::breakout].t_end, fl.t.back());
}

TEST(Phases, FlatForceIsNotAPull) {
  const Series flat = sample([](double) { return 5.0; }, 1000, 1.0, 0.3, 2);
  try {
    find_phases(flat, nullptr, nullptr, PhaseOptions{}, "flat.csv");
    FAIL() << "no error";
  } catch (const plantdem::InputError& e) {
    EXPECT_EQ(e.where(), "flat.csv");
    EXPECT_NE(std::string(e.what()).find("never rises"), std::string::npos) << e.what();
  }
}

TEST(Phases, NoiseSigmaOfWhiteNoiseOnASmoothCurve) {
  SynthPull p;
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, 2.5, 1.5, 11);
  EXPECT_NEAR(noise_sigma(fl.y), 1.5, 0.1);
}

TEST(Phases, PhaseAtFollowsTheWindows) {
  SynthPull p;
  const Series fl = sample([&](double t) { return p.f_l(t); }, 1000, 2.5, 0.0, 1);
  const auto seg = find_phases(fl, nullptr, nullptr, PhaseOptions{}, "synthetic");
  EXPECT_EQ(phase_at(seg, 0.0), Phase::clamping);
  EXPECT_EQ(phase_at(seg, seg.t_peak), Phase::breakout);
  EXPECT_EQ(phase_at(seg, fl.t.back()), Phase::hanging);
  EXPECT_FALSE(phase_at(seg, -1.0).has_value());
}
