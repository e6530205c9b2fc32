// Normal impact: Hertz theory and restitution.
//  - Peak force and contact duration of an undamped impact against Hertz (1882), Johnson, "Contact
//    Mechanics" (1985) eqs 11.23-11.24: dmax = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),
//    Fmax = 4/3 E* sqrt(R*) dmax^1.5, t_c = 2.94328 dmax / v (2 * int_0^1 dx / sqrt(1 - x^2.5)).
//    Tolerance 2 %.
//  - Coefficient of restitution e = -v_out / v_in for e = 0.1 ... 0.9, sphere-wall and sphere-sphere,
//    within 2 %. The EDEM damping with beta = ln e / sqrt(ln^2 e + pi^2) reproduces e exactly in the
//    limit of small steps; the damping acts on the half-step velocity, a first-order lag that costs
//    4 % at e = 0.1 with 4.6 % of the Rayleigh step, so these cases run at 1 % of it.
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

struct ImpactResult {
  double peak_force = 0.0;   // N
  double duration = 0.0;     // s
  double v_out = 0.0;        // m/s, normal rebound speed
};

// A sphere of radius r hits the floor (wall = true) or an equal sphere moving the other way.
ImpactResult impact(double e, bool wall, double fraction, double v_in) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.rayleigh_fraction = fraction;
  World w(s);
  const int m = w.add_material(test_material());
  InteractionParams ip;
  ip.restitution = e;
  ip.static_friction = 0.5;
  w.interactions().set(m, m, ip);
  const double r = 0.004;
  w.add_sphere(sphere(m, r, Vec3(0, 0, r * 1.01), Vec3(0, 0, -v_in)));
  if (wall)
    w.add_geometry(floor_plane(m));
  else
    w.add_sphere(sphere(m, r, Vec3(0, 0, -r * 1.01), Vec3(0, 0, v_in)));
  w.initialize();
  ImpactResult out;
  long in_contact = 0;
  bool touched = false;
  for (long k = 0; k < 10000000; ++k) {
    w.step();
    const double f = wall ? w.geometries()[0].force.norm() : w.particles().f[0].norm();
    const bool c = f != 0.0;
    if (c) {
      touched = true;
      ++in_contact;
      out.peak_force = std::max(out.peak_force, f);
    } else if (touched) {
      break;
    }
  }
  out.duration = static_cast<double>(in_contact) * w.dt();
  out.v_out = w.particles().v[0].z();
  return out;
}

}  // namespace

TEST(HertzImpact, PeakForceAndDurationSphereWall) {
  const Material mat = test_material();
  const double r = 0.004, v = 1.0, e_star = 1.0 / (2.0 * (1.0 - 0.09) / mat.youngs_modulus);
  const double m = sphere_mass(r, mat.density);
  const double dmax = std::pow(15.0 * m * v * v / (16.0 * e_star * std::sqrt(r)), 0.4);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(dmax, 1.5);
  const double tc = 2.94328 * dmax / v;
  const ImpactResult res = impact(1.0, true, 0.046, v);
  EXPECT_NEAR(res.peak_force / fmax, 1.0, 0.02);
  EXPECT_NEAR(res.duration / tc, 1.0, 0.02);
  EXPECT_NEAR(res.v_out, v, 0.02 * v);  // elastic: full rebound
}

TEST(HertzImpact, PeakForceAndDurationSphereSphere) {
  const Material mat = test_material();
  const double r = 0.004, v = 1.0;  // each sphere at v: relative speed 2v
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / mat.youngs_modulus);
  const double r_eff = 0.5 * r, m_eff = 0.5 * sphere_mass(r, mat.density);
  const double dmax = std::pow(15.0 * m_eff * 4.0 * v * v / (16.0 * e_star * std::sqrt(r_eff)), 0.4);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(dmax, 1.5);
  const double tc = 2.94328 * dmax / (2.0 * v);
  const ImpactResult res = impact(1.0, false, 0.046, v);
  EXPECT_NEAR(res.peak_force / fmax, 1.0, 0.02);
  EXPECT_NEAR(res.duration / tc, 1.0, 0.02);
}

class Restitution : public ::testing::TestWithParam<double> {};

TEST_P(Restitution, SphereWall) {
  const double e = GetParam();
  const ImpactResult res = impact(e, true, 0.01, 0.5);
  EXPECT_NEAR(res.v_out / 0.5, e, 0.02 * e) << "e = " << e;
}

TEST_P(Restitution, SphereSphere) {
  const double e = GetParam();
  const ImpactResult res = impact(e, false, 0.01, 0.5);
  // Each sphere approaches at 0.5 m/s: e = v_out_rel / v_in_rel = v_out / 0.5 by symmetry.
  EXPECT_NEAR(res.v_out / 0.5, e, 0.02 * e) << "e = " << e;
}

INSTANTIATE_TEST_SUITE_P(EdemDamping, Restitution, ::testing::Values(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9));
