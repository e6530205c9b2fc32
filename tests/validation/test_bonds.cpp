// Parallel bonds (paper eqs 5-8).
//  - Axial: a chain of N bonds of length l pulled by F stretches N F / (Sn A), within 5 %.
//  - Cantilever: a clamped chain with a tip load F deflects F L^3 / (3 E I) (Euler-Bernoulli) with
//    the bond's E I = Sn l (J/2); the discrete chain differs by 1/(4 N^2) plus shear N F/(St A), far
//    below the 5 % tolerance.
//  - Breakage: a bond stretched (sheared) at constant speed breaks when its normal (shear) stress
//    reaches the critical stress, within 1 %.
//  - The contact beside the bond (BondedContact::parallel, the default): a bonded pair pressed together
//    feels the bond's Sn A d plus the Hertz force of its overlap, 4/3 E* sqrt(R*) d^1.5, within 2 %
//    (the damping terms are below 0.5 % at the speed used). A pair bonded where it was placed
//    overlapping by d0 feels no force there, and Hertz of d - d0 beyond it. A bond formed between
//    touching spheres under a load leaves their overlap as it was (0.5 %); without the contact beside
//    bonds, the bond alone carries the load and the overlap grows by F / (Sn A).
//  - Without the contact beside bonds (BondedContact::none), after the bond breaks the ordinary contact
//    law takes over: an overlapped pair then feels the Hertz force of its whole overlap (2 %).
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

Chain make_chain(int spheres, double damping, double sigma_c = 1e12, double tau_c = 1e12,
                 BondedContact contact = BondedContact::parallel, double sn = kSn) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.global_damping = damping;
  s.bonded_contact = contact;
  Chain c{World(s), spheres};
  const int m = c.world.add_material(test_material("stem", 1e7, 0.3, 1000.0));
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = 0.5;
  BondParams bp;
  bp.normal_stiffness = sn;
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

TEST(Bonds, WithoutContactBesideBondsContactTakesOverAtBreakage) {
  const double tau_c = 1e5;  // Pa
  Chain c = make_chain(2, 0.0, 1e12, tau_c, BondedContact::none);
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

namespace {

// E* of two spheres of test_material("stem", 1e7, 0.3, ...) and the Hertz force of an overlap, N.
double hertz_force(double overlap) {
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / 1e7);
  return 4.0 / 3.0 * e_star * std::sqrt(0.5 * kR) * std::pow(overlap, 1.5);
}

// Two bonded spheres, the first placed `rest` into the second, pressed a further `press` together at
// 1e-4 m/s; returns the compressive force on the first, N. A bond of Sn = 1e8 N/m^3 carries Sn A d, of
// the order of the Hertz force at these overlaps, so either term missing shows.
double pressed(BondedContact contact, double rest, double press) {
  constexpr double kSoft = 1e8;
  Chain c = make_chain(2, 0.0, 1e12, 1e12, contact, kSoft);
  Particles& p = c.world.particles_mutable();
  p.x[1] = Vec3(2.0 * kR - rest, 0, 0);
  p.motion[1] = Motion::prescribed;
  const double speed = 1e-4;
  p.v[1] = Vec3(-speed, 0, 0);
  c.world.initialize();
  EXPECT_LT(std::abs(c.world.particles().f[0].x()), 1e-3 * hertz_force(std::max(rest, 1e-6)))
      << "a pair bonded where it was placed is unloaded there";
  c.world.run_until(press / speed);
  const double d = 2.0 * kR - rest - c.world.particles().x[1].x();  // the press made, m
  EXPECT_NEAR(d / press, 1.0, 0.01);
  return -c.world.particles().f[0].x();
}

}  // namespace

TEST(Bonds, ContactActsBesideTheBond) {
  const double press = 1e-5, area = M_PI * kR * kR;
  const double f = pressed(BondedContact::parallel, 0.0, press);
  const double expected = 1e8 * area * press + hertz_force(press);
  EXPECT_NEAR(f / expected, 1.0, 0.02) << "force " << f << " N, bond + Hertz " << expected << " N";
  const double bond_only = pressed(BondedContact::none, 0.0, press);
  EXPECT_NEAR(bond_only / (1e8 * area * press), 1.0, 0.02) << "without the contact, the bond alone";
}

TEST(Bonds, APairBondedOverlappingActsBeyondItsOverlap) {
  const double rest = 2e-5, press = 1e-5, area = M_PI * kR * kR;
  const double f = pressed(BondedContact::parallel, rest, press);
  const double expected = 1e8 * area * press + hertz_force(press);
  EXPECT_NEAR(f / expected, 1.0, 0.02) << "force " << f << " N, bond + Hertz of the press " << expected
                                       << " N; Hertz of the whole overlap would be "
                                       << hertz_force(rest + press) << " N";
}

// Sphere 1 pressed on the clamped sphere 0 by a constant force settles at its Hertz overlap; a bond then
// forms between them (contact radii 1.1 r).
double overlap_after_bond(BondedContact contact) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.global_damping = 300.0;
  s.bond_formation_time = 0.05;
  s.bonded_contact = contact;
  World w(s);
  const int m = w.add_material(test_material("stem", 1e7, 0.3, 1000.0));
  InteractionParams ip;
  ip.restitution = 0.5;
  BondParams bp;
  bp.normal_stiffness = bp.shear_stiffness = 1e8;
  bp.critical_normal_stress = bp.critical_shear_stress = 1e12;
  ip.bond = bp;
  w.interactions().set(m, m, ip);
  for (int k = 0; k < 2; ++k) {
    SphereDef d = sphere(m, kR, Vec3(2.0 * kR * k, 0, 0));
    d.contact_radius = 1.1 * kR;
    if (k == 0) d.motion = Motion::prescribed;
    d.external_force = k == 1 ? Vec3(-5e-3, 0, 0) : Vec3::Zero();
    w.add_sphere(d);
  }
  w.initialize();
  w.run_until(0.049);
  const double before = 2.0 * kR - w.particles().x[1].x();
  EXPECT_EQ(w.bond_counts().intact, 0);
  w.run_until(0.1);
  EXPECT_EQ(w.bond_counts().intact, 1);
  EXPECT_LT(w.particles().v[1].norm() * 0.01, before) << "not settled";
  return (2.0 * kR - w.particles().x[1].x()) / before;
}

TEST(Bonds, ABondFormedOnAContactLeavesItAsItWas) {
  // Hertz at 5e-3 N: d = (3 F / (4 E* sqrt(R*)))^(2/3), 9.8e-6 m. Without the contact the bond, unloaded
  // where it formed, alone carries F: a further F / (Sn A) = 1.3e-5 m (its radius is the contact
  // radius, 1.1 r).
  EXPECT_NEAR(overlap_after_bond(BondedContact::parallel), 1.0, 0.005);
  const double d_hertz = std::pow(3.0 * 5e-3 / (4.0 * (1.0 / (2.0 * 0.91 / 1e7)) * std::sqrt(0.5 * kR)), 2.0 / 3.0);
  const double d_bond = 5e-3 / (1e8 * M_PI * 1.21 * kR * kR);
  EXPECT_NEAR(overlap_after_bond(BondedContact::none), 1.0 + d_bond / d_hertz, 0.01 * (1.0 + d_bond / d_hertz));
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
