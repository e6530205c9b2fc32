// Parallel bonds (paper eqs 5-8).
//  - Axial: a chain of N bonds of length l pulled by F stretches N F / (Sn A), within 5 %.
//  - Cantilever: a clamped chain with a tip load F deflects F L^3 / (3 E I) (Euler-Bernoulli) with
//    the bond's E I = Sn l (J/2); the discrete chain differs by 1/(4 N^2) plus shear N F/(St A), far
//    below the 5 % tolerance.
//  - Breakage: a bond stretched (sheared) at constant speed breaks when its normal (shear) stress
//    reaches the critical stress, within 1 %.
//  - After the bond breaks, the ordinary contact law takes over: an overlapped pair then feels the
//    Hertz force of its overlap (2 %).
// Quasi-static cases settle under viscous background damping (WorldSettings::global_damping).
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

constexpr double kR = 0.001;      // m, sphere and bond radius
constexpr double kSn = 1e10;      // N/m^3
constexpr double kSt = 1e10;      // N/m^3

struct Chain {
  World world;
  int n = 0;
};

Chain make_chain(int spheres, double damping, double sigma_c = 1e12, double tau_c = 1e12) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.global_damping = damping;
  Chain c{World(s), spheres};
  const int m = c.world.add_material(test_material("stem", 1e7, 0.3, 1000.0));
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = 0.5;
  BondParams bp;
  bp.normal_stiffness = kSn;
  bp.shear_stiffness = kSt;
  bp.critical_normal_stress = sigma_c;
  bp.critical_shear_stress = tau_c;
  ip.bond = bp;
  c.world.interactions().set(m, m, ip);
  for (int k = 0; k < spheres; ++k) {
    SphereDef d = sphere(m, kR, Vec3(2.0 * kR * k, 0, 0));
    if (k == 0) d.motion = Motion::prescribed;  // clamped: no translation, no rotation
    c.world.add_sphere(d);
  }
  for (int k = 0; k + 1 < spheres; ++k) c.world.add_bond(k, k + 1);
  return c;
}

}  // namespace

TEST(Bonds, AxialChainStiffness) {
  Chain c = make_chain(6, 2e4);
  const double force = 0.01;
  c.world.particles_mutable().f_ext[5] = Vec3(force, 0, 0);
  c.world.initialize();
  c.world.run_steps(20000);
  const double area = M_PI * kR * kR;
  const double expected = 5.0 * force / (kSn * area);
  const double stretch = c.world.particles().x[5].x() - 10.0 * kR;
  EXPECT_NEAR(stretch / expected, 1.0, 0.05) << "stretch " << stretch << " m, theory " << expected;
}

TEST(Bonds, CantileverEulerBernoulli) {
  const int nb = 10;
  Chain c = make_chain(nb + 1, 3e3);
  const double force = 1e-4;
  c.world.particles_mutable().f_ext[nb] = Vec3(0, 0, -force);
  c.world.initialize();
  c.world.run_steps(100000);
  const double l = 2.0 * kR, length = nb * l;
  const double ei = kSn * l * (0.25 * M_PI * std::pow(kR, 4));
  const double expected = force * std::pow(length, 3) / (3.0 * ei);
  const double deflection = -c.world.particles().x[nb].z();
  EXPECT_NEAR(deflection / expected, 1.0, 0.05) << "deflection " << deflection << " m, theory " << expected;
  EXPECT_LT(c.world.particles().v[nb].norm() * 1e-2, expected) << "not settled";
}

TEST(Bonds, BreaksAtCriticalNormalStress) {
  const double sigma_c = 2e5;  // Pa
  Chain c = make_chain(2, 0.0, sigma_c, 1e12);
  c.world.particles_mutable().motion[1] = Motion::prescribed;
  c.world.particles_mutable().v[1] = Vec3(1e-3, 0, 0);
  c.world.initialize();
  const double area = M_PI * kR * kR;
  double sigma_last = 0.0;
  for (int k = 0; k < 1000000 && c.world.bond_counts().broken == 0; ++k) {
    sigma_last = c.world.particles().f[0].x() / area;  // tension pulls sphere 0 towards +x
    c.world.step();
  }
  ASSERT_EQ(c.world.bond_counts().broken, 1);
  EXPECT_NEAR(sigma_last / sigma_c, 1.0, 0.01);
  EXPECT_EQ(c.world.particles().f[0].norm(), 0.0);  // apart: no force once broken
}

TEST(Bonds, BreaksAtCriticalShearStressThenContactTakesOver) {
  const double tau_c = 1e5;  // Pa
  Chain c = make_chain(2, 0.0, 1e12, tau_c);
  Particles& p = c.world.particles_mutable();
  const double overlap = 2e-5;
  p.x[1] = Vec3(2.0 * kR - overlap, 0, 0);  // bonded while overlapping: the bond alone acts
  p.motion[1] = Motion::prescribed;
  p.v[1] = Vec3(0, 1e-3, 0);
  c.world.initialize();
  const double area = M_PI * kR * kR;
  double tau_last = 0.0;
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / 1e7);
  const double hertz0 = 4.0 / 3.0 * e_star * std::sqrt(0.5 * kR) * std::pow(overlap, 1.5);
  // While bonded the overlap exerts no Hertz force: the bond's load starts from zero.
  EXPECT_LT(c.world.particles().f[0].norm(), 1e-3 * hertz0);
  for (int k = 0; k < 1000000 && c.world.bond_counts().broken == 0; ++k) {
    const Vec3 f = c.world.particles().f[0];
    tau_last = std::hypot(f.y(), f.z()) / area;
    c.world.step();
  }
  ASSERT_EQ(c.world.bond_counts().broken, 1);
  EXPECT_NEAR(tau_last / tau_c, 1.0, 0.01);
  c.world.particles_mutable().v[1] = Vec3::Zero();
  c.world.step();
  const Vec3 d = c.world.particles().x[1] - c.world.particles().x[0];
  const double ov = 2.0 * kR - d.norm();
  const double hertz = 4.0 / 3.0 * e_star * std::sqrt(0.5 * kR) * std::pow(ov, 1.5);
  EXPECT_NEAR(-c.world.particles().f[0].dot(d.normalized()) / hertz, 1.0, 0.02);
}

TEST(Bonds, FormWhereContactRadiiOverlap) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.bond_formation_time = 1e-5;
  World w(s);
  const int m = w.add_material(test_material());
  InteractionParams ip;
  BondParams bp;
  bp.normal_stiffness = bp.shear_stiffness = 1e9;
  bp.critical_normal_stress = bp.critical_shear_stress = 1e6;
  ip.bond = bp;
  w.interactions().set(m, m, ip);
  // Gaps of 0.1 r, 0.3 r: contact radius 1.1 r bonds the first pair only.
  for (double x : {0.0, 2.1e-3, 4.5e-3}) {
    SphereDef d = sphere(m, 1e-3, Vec3(x, 0, 0));
    d.contact_radius = 1.1e-3;
    w.add_sphere(d);
  }
  w.initialize();
  EXPECT_EQ(w.bond_counts().intact, 0);
  w.run_until(2e-5);
  EXPECT_EQ(w.bond_counts().intact, 1);
}
