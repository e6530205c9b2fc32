// Physics validation of the effects library (effects/): each kernel against its closed form, with the
// tolerance and its reason stated at each case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "effects/effect_table.hpp"

using namespace plantdem::effects;

namespace {
constexpr double kPi = std::numbers::pi;
}

// ---- root_anchorage: Daniels' fibre bundle --------------------------------------------------------

TEST(RootAnchorageValidation, MonteCarloBundleFollowsDanielsMeanField) {
  // N = 2000 roots with the measured Weibull strains. At each extension the number of intact fibres is
  // binomial(N, S(x)), so the Monte Carlo force differs from N k x S(x) by a relative standard deviation
  // sqrt((1 - S) / (N S)); the tolerance is 4 of those (and at most 5 %) where S >= 0.2.
  RootAnchorageParams p;
  p.fibres = 2000;
  auto b = make_fibre_bundle(p, 2024);
  const double x_scale = p.length * p.strain_scale;
  double peak_mc = 0.0;
  for (int i = 1; i <= 400; ++i) {
    const double x = 2.0 * x_scale * i / 400.0;
    const double f_mc = stretch(b, x).force;
    peak_mc = std::max(peak_mc, f_mc);
    const double s = std::exp(-std::pow(x / x_scale, p.strain_shape));
    if (s < 0.2) continue;
    const double f_mf = mean_field_force(p, x);
    const double tol = std::min(0.05, 4.0 * std::sqrt((1.0 - s) / (p.fibres * s)));
    EXPECT_NEAR(f_mc / f_mf, 1.0, tol) << "x = " << x << " m, S = " << s;
  }
  // Peak (bundle strength): at (x*/L/scale)^k = 1/k, F* = N k x* exp(-1/k). Daniels: the strength per
  // fibre is Gaussian about the mean-field value with relative spread sqrt(P / ((1 - P) N)) = 1.3 % here
  // (P = 1 - exp(-1/k)); 5 % is about 4 of those.
  const double xs = mean_field_peak_extension(p);
  const double f_star = p.fibres * root_stiffness(p) * xs * std::exp(-1.0 / p.strain_shape);
  EXPECT_NEAR(mean_field_force(p, xs) / f_star, 1.0, 1e-12);  // the same formula, rounding only
  EXPECT_NEAR(peak_mc / f_star, 1.0, 0.05);
  // And it is the maximum of the mean-field curve: 1 % either side is lower (to rounding).
  EXPECT_LT(mean_field_force(p, 0.99 * xs), mean_field_force(p, xs));
  EXPECT_LT(mean_field_force(p, 1.01 * xs), mean_field_force(p, xs));
}

TEST(RootAnchorageValidation, BundleStrengthAveragedOverSeedsIsDaniels) {
  // The strength (largest force) of one bundle, read just below each fibre's breaking extension, over
  // 20 seeds of N = 2000. Daniels: Gaussian about the mean-field peak with relative spread 1.3 % per
  // bundle, so 0.3 % for the mean of 20, plus a positive bias of order N^(-2/3) = 0.6 % (Smith 1982,
  // Ann. Probab. 10:137); 1.5 % covers both.
  RootAnchorageParams p;
  p.fibres = 2000;
  const double f_star = mean_field_force(p, mean_field_peak_extension(p));
  double sum = 0.0;
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    auto b = make_fibre_bundle(p, seed);
    std::vector<double> ext = b.breaking_extension;
    std::sort(ext.begin(), ext.end());
    double strength = 0.0;
    for (double e : ext) strength = std::max(strength, stretch(b, e * (1.0 - 1e-12)).force);
    sum += strength / f_star;
  }
  EXPECT_NEAR(sum / 20.0, 1.0, 0.015);
}

TEST(RootAnchorageValidation, EveryFibreBreaksEventually) {
  // Past the largest breaking extension no root is left and the force is exactly 0.
  RootAnchorageParams p;
  auto b = make_fibre_bundle(p, 1);
  const double x_max = *std::max_element(b.breaking_extension.begin(), b.breaking_extension.end());
  const auto r = stretch(b, 1.0001 * x_max);
  EXPECT_EQ(r.intact, 0u);
  EXPECT_EQ(r.breaking.size(), static_cast<std::size_t>(p.fibres));
  EXPECT_EQ(r.force, 0.0);
}

// ---- capillary_cohesion ---------------------------------------------------------------------------

TEST(CapillaryCohesionValidation, ForceAtContactIsTwoPiRGammaCosTheta) {
  // At contact the closed form reduces to 2 pi R gamma cos(theta) for equal spheres of radius R; the
  // kernel evaluates that product, so 1e-9 relative is rounding with margin.
  for (double theta : {0.0, 0.3, 0.9}) {
    const double r = 1.0e-3, gamma = 0.0728;
    const double v = bridge_volume({}, r);
    const double f = capillary_force(r, r, 0.0, v, gamma, theta);
    EXPECT_NEAR(f / (2.0 * kPi * r * gamma * std::cos(theta)), 1.0, 1e-9);
    // A vanishing gap tends to the same value (continuity; 1e-5 at D = 1e-9 R since 1 - F/F0 ~ D/(2 d)).
    const double f_near = capillary_force(r, r, 1.0e-12, v, gamma, theta);
    EXPECT_NEAR(f_near / f, 1.0, 1e-5);
  }
}

TEST(CapillaryCohesionValidation, UnequalSpheresUseTheHarmonicMeanRadius) {
  // R = 2 R1 R2 / (R1 + R2): spheres of 1 mm and 3 mm act like two of 1.5 mm (1e-12: same arithmetic).
  const double v = 1.0e-12;
  EXPECT_NEAR(capillary_force(1e-3, 3e-3, 2e-5, v, 0.07, 0.2) / capillary_force(1.5e-3, 1.5e-3, 2e-5, v, 0.07, 0.2),
              1.0, 1e-12);
}

TEST(CapillaryCohesionValidation, AgreesWithWillettFitAndFallsWithGap) {
  // Willett et al. (2000), equal spheres, theta small: F / (2 pi R gamma) = 1 / (1 + 2.1 s + 10 s^2),
  // s = (D/2) sqrt(R/V). Two independent closed forms of the same toroidal-bridge solutions; Willett's
  // fit is quoted to a few per cent, so 3 % for s <= 0.3.
  const double r = 0.5e-3, gamma = 0.0728;
  const double v = bridge_volume({}, r);
  double last = capillary_force(r, r, 0.0, v, gamma, 0.0);
  for (double s = 0.01; s <= 0.3; s += 0.01) {
    const double gap = 2.0 * s * std::sqrt(v / r);
    const double f = capillary_force(r, r, gap, v, gamma, 0.0);
    const double willett = 2.0 * kPi * r * gamma / (1.0 + 2.1 * s + 10.0 * s * s);
    EXPECT_NEAR(f / willett, 1.0, 0.03) << "s = " << s;
    EXPECT_LT(f, last) << "force must fall with the gap";
    last = f;
  }
}

TEST(CapillaryCohesionValidation, RuptureDistanceIsLian1993) {
  // D_rup = (1 + theta/2) V^(1/3): just inside the bridge holds, at it the force is 0 (exact).
  const double r = 1.0e-3, theta = 0.4;
  const double v = bridge_volume({}, r);
  const double d_rup = rupture_distance(v, theta);
  EXPECT_NEAR(d_rup, (1.0 + 0.2) * std::cbrt(v), 1e-15);
  EXPECT_GT(capillary_force(r, r, 0.999 * d_rup, v, 0.0728, theta), 0.0);
  EXPECT_EQ(capillary_force(r, r, d_rup, v, 0.0728, theta), 0.0);
  EXPECT_EQ(capillary_force(r, r, 2.0 * d_rup, v, 0.0728, theta), 0.0);
}

TEST(CapillaryCohesionValidation, BridgeVolumeFromSaturation) {
  // V = 2 S n / (1 - n) (4/3 pi r^3) / Z: with S = 0.1, n = 0.4, Z = 6 a bridge holds 2/90 of a
  // particle's volume; linear in S (1e-12: the same arithmetic).
  const double r = 1.0e-3, vp = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(bridge_volume({}, r) / vp, 2.0 * 0.1 * 0.4 / 0.6 / 6.0, 1e-12);
  CapillaryCohesionParams wet;
  wet.saturation = 0.2;
  EXPECT_NEAR(bridge_volume(wet, r) / bridge_volume({}, r), 2.0, 1e-12);
}

// ---- viscous_drag -----------------------------------------------------------------------------------

TEST(ViscousDragValidation, LinearAndPowerLaw) {
  // n = 1: F = -c v exactly linear and odd; n = 0.5: F(4 v) = 2 F(v). 1e-12 relative: rounding.
  const ViscousDragParams lin{.coefficient = 12.0, .exponent = 1.0};
  for (double v : {0.1, 0.3, 0.5}) {
    EXPECT_NEAR(drag_force(lin, v), -12.0 * v, 1e-12 * 12.0 * v);
    EXPECT_EQ(drag_force(lin, -v), -drag_force(lin, v));
  }
  EXPECT_NEAR(drag_force(lin, 0.5) / drag_force(lin, 0.1), 5.0, 1e-12);
  const ViscousDragParams thin{.coefficient = 12.0, .exponent = 0.5};
  EXPECT_NEAR(drag_force(thin, 0.4) / drag_force(thin, 0.1), 2.0, 1e-12);
  EXPECT_NEAR(drag_force(thin, -0.25), 12.0 * 0.5, 1e-12);
  EXPECT_EQ(drag_force(ViscousDragParams{}, 0.5), 0.0);  // off by default: c = 0
}

// ---- petiole_viscoelasticity --------------------------------------------------------------------------

TEST(PetioleViscoelasticityValidation, HeldStrainRelaxesAsTheClosedForm) {
  // Step to x0 at t = 0, hold: F(t) = F0 (E_inf + (E0 - E_inf) exp(-t/tau)) / E0. The update is exact
  // for piecewise-linear extension, so 1e-12 relative at any step (here 1 ms and 50 ms).
  const PetioleViscoelasticityParams p{.relaxed_ratio = 0.6, .relaxation_time = 0.8};
  const double k0 = 2.5e3, x0 = 2.0e-3, f0 = k0 * x0;
  for (double dt : {1e-3, 5e-2}) {
    MaxwellState s;
    EXPECT_NEAR(viscoelastic_step(p, k0, s, 0.0, x0, 0.0), f0, 1e-12 * f0);
    double t = 0.0;
    while (t < 4.0) {
      const double f = viscoelastic_step(p, k0, s, x0, x0, dt);
      t += dt;
      const double closed = f0 * (0.6 + 0.4 * std::exp(-t / 0.8));
      ASSERT_NEAR(f / closed, 1.0, 1e-12) << "t = " << t;
      ASSERT_NEAR(f / f0, relaxation_fraction(p, t), 1e-12);
    }
  }
}

TEST(PetioleViscoelasticityValidation, ConstantRateLoadingIsExact) {
  // x = r t: F = k_inf r t + k_arm r tau (1 - exp(-t/tau)); at rates fast against tau the element is
  // stiff (k0), slow against tau it is k_inf. 1e-11 relative: 2000 exact updates, rounding only.
  const PetioleViscoelasticityParams p{.relaxed_ratio = 0.5, .relaxation_time = 0.2};
  const double k0 = 1.0e3, rate = 0.01, dt = 1e-3;
  MaxwellState s;
  double f = 0.0;
  for (int i = 0; i < 2000; ++i) f = viscoelastic_step(p, k0, s, rate * i * dt, rate * (i + 1) * dt, dt);
  const double t = 2.0;
  const double closed = 0.5 * k0 * rate * t + 0.5 * k0 * rate * 0.2 * (1.0 - std::exp(-t / 0.2));
  EXPECT_NEAR(f / closed, 1.0, 1e-11);
  // Default (relaxed_ratio 1): a plain spring, no relaxation.
  MaxwellState s2;
  viscoelastic_step({}, k0, s2, 0.0, 1e-3, 0.0);
  EXPECT_NEAR(viscoelastic_step({}, k0, s2, 1e-3, 1e-3, 10.0), 1.0, 1e-12);
}

// ---- velocity_friction -------------------------------------------------------------------------------

TEST(VelocityFrictionValidation, StribeckLimits) {
  // mu(0) = mu_s, mu(v_c) = mu_k + (mu_s - mu_k)/e, mu(v >> v_c) -> mu_k (at 40 v_c within
  // exp(-40) (mu_s - mu_k) ~ 1e-18), even in v, monotone falling; 1e-14: rounding.
  const VelocityFrictionParams p{.kinetic_friction = 0.35, .stribeck_velocity = 0.02};
  const double mu_s = 0.6135;
  EXPECT_NEAR(friction_coefficient(p, mu_s, 0.0), mu_s, 1e-14);
  EXPECT_NEAR(friction_coefficient(p, mu_s, 0.02), 0.35 + (mu_s - 0.35) / std::exp(1.0), 1e-14);
  EXPECT_NEAR(friction_coefficient(p, mu_s, 0.8), 0.35, 1e-14);
  double last = mu_s + 1.0;
  for (double v = 0.0; v < 0.2; v += 0.005) {
    const double mu = friction_coefficient(p, mu_s, v);
    EXPECT_EQ(mu, friction_coefficient(p, mu_s, -v));
    EXPECT_LT(mu, last);
    last = mu;
  }
  // Default: mu_k = the paper's mu_s, so the default changes nothing.
  EXPECT_NEAR(friction_coefficient({}, mu_s, 0.3), mu_s, 1e-15);
}

// ---- measurement_chain --------------------------------------------------------------------------------

TEST(MeasurementChainValidation, LowPassStepReaches63PercentAtTau) {
  // Unit step; at t = tau the exact response is 1 - 1/e = 63.2 %. Samples every 0.1 ms, tau = 15.9 ms:
  // the nearest sample is at most 0.05 ms off, which changes the response by < 0.12 %; tolerance 0.5 %.
  const double fc = 10.0, tau = 1.0 / (2.0 * kPi * fc), dt = 1e-4;
  std::vector<double> u(2000, 1.0);
  u[0] = 0.0;  // at rest, step applied from the first sample on
  const auto y = low_pass(u, dt, fc);
  const auto k = static_cast<std::size_t>(std::lround(tau / dt)) + 1;  // y[k] is (k - 1) dt after the step
  EXPECT_NEAR(y[k] / (1.0 - std::exp(-1.0)), 1.0, 0.005);
  // At the samples the response is 1 - exp(-t/tau) to rounding (exact discretisation).
  for (std::size_t i = 1; i < y.size(); ++i)
    ASSERT_NEAR(y[i], 1.0 - std::exp(-static_cast<double>(i - 1) * dt / tau), 1e-12);
}

namespace {
/// Steady-state amplitude of the resonance filter for a unit sine at f (last 0.5 s of 3 s).
double sine_gain(double f, double dt, double fn, double zeta) {
  const auto n = static_cast<std::size_t>(3.0 / dt);
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) u[i] = std::sin(2.0 * kPi * f * static_cast<double>(i) * dt);
  const auto y = resonance(u, dt, fn, zeta);
  double amp = 0.0;
  for (std::size_t i = n - static_cast<std::size_t>(0.5 / dt); i < n; ++i) amp = std::max(amp, std::abs(y[i]));
  return amp;
}
}  // namespace

TEST(MeasurementChainValidation, ResonancePeaksAtNaturalFrequency) {
  // f_n = 50 Hz, zeta = 0.05 sampled at 10 kHz. The continuous peak is at f_n sqrt(1 - 2 zeta^2) =
  // 49.87 Hz with gain 1 / (2 zeta sqrt(1 - zeta^2)) = 10.01. The prewarped bilinear filter keeps f_n
  // exactly and warps elsewhere by < 0.1 % here; transients decay as exp(-zeta w t) ~ 1e-20 by 2.5 s.
  // Sweep 40-60 Hz in 0.25 Hz steps: the peak within one step (0.5 %) of 49.87 Hz, gain within 2 %
  // (the grid misses the peak by <= 0.125 Hz, where the gain is 0.4 % lower, plus the amplitude read
  // off samples: 1 - cos(pi 50 / 10000) ~ 1e-4).
  const double fn = 50.0, zeta = 0.05, dt = 1e-4;
  double best_f = 0.0, best_g = 0.0;
  for (double f = 40.0; f <= 60.0; f += 0.25) {
    const double g = sine_gain(f, dt, fn, zeta);
    if (g > best_g) best_g = g, best_f = f;
  }
  EXPECT_NEAR(best_f, fn * std::sqrt(1.0 - 2.0 * zeta * zeta), 0.25);
  EXPECT_NEAR(best_g / (1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta))), 1.0, 0.02);
  // Far below f_n it passes (gain 1 to 1 %: (f/f_n)^2 = 1e-4 at 0.5 Hz); far above it attenuates as
  // (f_n/f)^2 (at 500 Hz: 0.01, within 15 % for the bilinear warping near a tenth of Nyquist).
  EXPECT_NEAR(sine_gain(0.5, dt, fn, zeta), 1.0, 0.01);
  EXPECT_NEAR(sine_gain(500.0, dt, fn, zeta) / 0.01, 1.0, 0.15);
}

TEST(MeasurementChainValidation, DriftAddsRateTimesTime) {
  // Zero force, drift 0.2 N/s: after 2 s the record shows 0.4 N (the filters at rest pass zero);
  // 1e-12: rounding.
  MeasurementChainParams p;
  p.drift = 0.2;
  const std::vector<double> f(2001, 0.0);
  const auto y = apply_measurement_chain(p, f, 1e-3);
  EXPECT_NEAR(y.back(), 0.4, 1e-12);
  EXPECT_NEAR(y[1000], 0.2, 1e-12);
}
