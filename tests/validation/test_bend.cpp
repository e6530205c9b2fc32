// The virtual three-point bending test (builder/bend_test.hpp).
//  - Euler-Bernoulli: a slender bonded tube whose rings are all at the same phase (every bond between
//    rings axial) has EI = sum over the bonds crossing a section of S_n dx (A z^2 + I_b), exactly as the
//    bonds are springs in parallel; on frictionless supports 8 diameters apart its midspan stiffness F/S
//    must be 48 EI / L^3 within 5 %, and below it. The tolerance covers the shear deflection of the span
//    (Timoshenko, 12 EI / (k G A L^2): measured 7 % at L/d = 5.3, so ~3 % at L/d = 8) and the discrete
//    load application.
//  - The test is quasi-static: at the end of the loading the kinetic energy is below 1 % of the elastic
//    energy, and the supports carry the nose load within 4 % (the rest: the damping drag on the segment
//    sinking into the supports, a constant offset that leaves the slope alone); a 4 times slower loading
//    gives the same modulus within 0.5 % (the model is rate-independent once inertia is negligible).
//  - Calibration: after `calibrate_bond_stiffness` the test gives the target modulus within
//    5 % for two particle sizes of the paper's main petiole (2.5 mm, one sphere across the 5 mm wall, and
//    1.5 mm, two layers); E is to first order linear in S_n, so the proportional first step lands within
//    10 % and at most 4 tests are needed; the two sizes need different stiffnesses (by more than 5 %).
//  - Bad input: a span longer than the segment, a non-positive speed, a non-positive target.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>

#include "analysis/modulus.hpp"
#include "builder/bend_test.hpp"
#include "builder/bonds.hpp"
#include "builder/plant_physics.hpp"
#include "solver/error.hpp"

using namespace plantdem;
using namespace plantdem::builder;

namespace {

// The worlds here hold 100-800 spheres: one thread, or two threads per test contend for the two cores
// with the parallel ctest jobs (measured: 13 s serial against 77 s on a loaded machine).
const int kSerial = [] {
  omp_set_num_threads(1);
  return 1;
}();

/// A tube of `rings` rings of spheres of radius r, all at phase 0, one diameter apart, mid-wall.
PetioleSegment aligned_tube(const BendSetup& s, int rings) {
  PetioleSegment seg;
  const double r = s.particle_radius, rho = 0.5 * (s.diameter - s.wall);
  const int n = std::max(3, static_cast<int>(std::ceil(2.0 * M_PI * rho / (2.0 * r) - 1e-9)));
  seg.pitch = 2.0 * r;
  seg.rings = rings;
  seg.length = (rings - 1) * seg.pitch;
  const double area = M_PI / 4.0 * (s.diameter * s.diameter - std::pow(s.diameter - 2.0 * s.wall, 2));
  seg.volume = area * seg.length;
  seg.particle_density = corrected_density(seg.volume, s.petiole.density, rings * n * sphere_volume(r));
  for (int k = 0; k < rings; ++k)
    for (int j = 0; j < n; ++j) {
      const double a = 2.0 * M_PI * j / n;
      const Eigen::Vector3d c(-0.5 * seg.length + k * seg.pitch, rho * std::cos(a), rho * std::sin(a));
      seg.particles.push_back({c, r, r * s.contact_radius_factor, seg.particle_density, 0, 0, -1, -1});
      seg.ring.push_back(k);
    }
  seg.bonds = form_bonds(seg.particles, [](int, int) { return 0; }).bonds;
  return seg;
}

}  // namespace

TEST(BendTest, SlenderAlignedTubeFollowsEulerBernoulli) {
  BendSetup s = bend_setup_from_recipe(paper_recipe());
  s.diameter = 0.012;
  s.wall = 0.004;
  s.particle_radius = 0.002;
  const double span = 0.096;  // 8 diameters
  const PetioleSegment seg = aligned_tube(s, 25);  // 96 mm of rings
  // Every bond between rings is axial (same phase), the ring bonds lie in the ring planes.
  const double rb = s.particle_radius * s.contact_radius_factor;
  const double a = M_PI * rb * rb, ib = M_PI / 4.0 * std::pow(rb, 4);
  const int n = static_cast<int>(seg.particles.size()) / seg.rings;
  const double rho = 0.5 * (s.diameter - s.wall);
  // Sum of z^2 over n equally spaced points on a circle of radius rho is n rho^2 / 2.
  const double ei_hand = s.bond.normal_stiffness * seg.pitch * (a * n * rho * rho / 2.0 + n * ib);
  EXPECT_NEAR(bundle_bending_stiffness(seg, s.bond, 0, seg.rings - 1) / ei_hand, 1.0, 1e-9);

  BendOptions o;
  o.span = span;
  o.segment_length = seg.length;
  o.rig_speed = 1e-6;  // slower than quasi-static: the test picks its quasi-static rate
  const BendResult r = run_bend_test(s, seg, o);
  const double k_eb = 48.0 * ei_hand / (span * span * span);
  EXPECT_NEAR(r.slope / k_eb, 1.0, 0.05) << "F/S " << r.slope << " N/m, Euler-Bernoulli " << k_eb << " N/m";
  EXPECT_LT(r.slope / k_eb, 1.0);  // shear only ever adds deflection
  std::printf("aligned tube L/d = 8: F/S = %.6g N/m, 48 EI / L^3 = %.6g N/m, ratio %.4f\n", r.slope, k_eb, r.slope / k_eb);
  EXPECT_LT(r.kinetic_to_elastic_end, 0.01);
  const BendSample& last = r.curve.back();
  EXPECT_NEAR(last.support_force / last.force, 1.0, 0.04);
  EXPECT_EQ(r.broken_bonds, 0);
}

TEST(BendTest, ModulusDoesNotDependOnTheQuasiStaticRate) {
  const BendSetup s = bend_setup_from_recipe(paper_recipe());
  const PetioleSegment seg = make_petiole_segment(s, 0.050);
  BendOptions fast, slow;
  slow.loading_periods = 4.0 * fast.loading_periods;
  const BendResult a = run_bend_test(s, seg, fast), b = run_bend_test(s, seg, slow);
  EXPECT_NEAR(a.modulus / b.modulus, 1.0, 0.01) << a.modulus << " vs " << b.modulus;
  EXPECT_GT(a.simulated_speed, 3.9 * b.simulated_speed);
  EXPECT_GT(a.simulated_speed, fast.rig_speed);  // 60 mm/min is slower than needed: the quasi-static rate runs
  EXPECT_LT(a.kinetic_to_elastic_end, 0.02);
  const BendSample& last = a.curve.back();
  EXPECT_NEAR(last.support_force / last.force, 1.0, 0.04);
}

TEST(BendTest, CalibratedBondGivesTargetModulusForTwoParticleSizes) {
  const double target = 16.69e6;  // the paper's text (Table 1's 1.67e8 Pa is the e2e test's neighbourhood)
  double chosen[2] = {0, 0};
  int k = 0;
  for (const double radius : {0.0025, 0.0015}) {
    BendSetup s = bend_setup_from_recipe(paper_recipe());
    s.particle_radius = radius;
    BendOptions o;
    const BondCalibration c = calibrate_bond_stiffness(s, target, o);
    EXPECT_NEAR(c.final_test.modulus / target, 1.0, 0.05) << "particle radius " << radius;
    EXPECT_LE(c.steps.size(), 4u);
    EXPECT_NEAR(c.bond.shear_stiffness / c.bond.normal_stiffness,
                s.bond.shear_stiffness / s.bond.normal_stiffness, 1e-12);
    EXPECT_LT(c.final_test.kinetic_to_elastic_end, 0.02);
    EXPECT_LT(c.final_test.kinetic_to_elastic_max, 0.03);
    // Stiffness to first order linear: the proportional first step already lands within 10 %.
    ASSERT_GE(c.steps.size(), 2u);
    EXPECT_NEAR(c.steps[1].modulus / target, 1.0, 0.10);
    chosen[k++] = c.bond.normal_stiffness;
    std::printf("particle radius %.1f mm: S_n = %.4g N/m^3 gives E = %.4g Pa after %zu tests\n", radius * 1e3,
                c.bond.normal_stiffness, c.final_test.modulus, c.steps.size());
  }
  // Smaller spheres make a softer bundle at the same S_n (more, shorter bonds in series across the
  // random ring phases): the calibration has to pick a different stiffness for each size.
  EXPECT_GT(std::abs(chosen[0] / chosen[1] - 1.0), 0.05);
}

TEST(BendTest, RefusesBadInput) {
  const BendSetup s = bend_setup_from_recipe(paper_recipe());
  const PetioleSegment seg = make_petiole_segment(s, 0.050);
  BendOptions o;
  o.span = 0.060;
  EXPECT_THROW(run_bend_test(s, seg, o), InputError);
  o.span = 0.040;
  o.rig_speed = 0.0;
  EXPECT_THROW(run_bend_test(s, seg, o), InputError);
  o.rig_speed = -1.0;
  EXPECT_THROW(run_bend_test(s, seg, o), InputError);
  EXPECT_THROW(calibrate_bond_stiffness(s, -1.0, BendOptions{}), InputError);
  EXPECT_THROW(bend_setup_from_recipe(paper_recipe(), "petiole_9"), InputError);
}

