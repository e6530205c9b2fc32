// Unit tests of the pure contact kernels (solver/contact/*.hpp), the rigid-body rotation step and the
// Rayleigh step: each against its formula, without building a world.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "solver/contact/hertz_mindlin.hpp"
#include "solver/contact/jkr.hpp"
#include "solver/contact/law_table.hpp"
#include "solver/contact/parallel_bond.hpp"
#include "solver/contact/rolling_cdt.hpp"
#include "solver/rigid_body.hpp"
#include "solver/timestep.hpp"

using namespace plantdem::dem;

namespace {
PairParams params(double e = 0.5, double mu = 0.3) {
  plantdem::Material m{"m", 2600.0, 7.5e7, 0.3};
  PairParams p;
  p.e_star = effective_modulus(m, m);
  p.g_star = effective_shear_modulus(m, m);
  p.beta = damping_beta(e);
  p.mu_s = mu;
  return p;
}
}  // namespace

TEST(EffectiveValues, DesignFormulas) {
  plantdem::Material a{"a", 1000, 1e7, 0.3}, b{"b", 1000, 2e8, 0.5};
  EXPECT_NEAR(effective_modulus(a, b), 1.0 / ((1 - 0.09) / 1e7 + (1 - 0.25) / 2e8), 1e-6);
  EXPECT_NEAR(effective_shear_modulus(a, b), 1.0 / (2 * 1.7 * 1.3 / 1e7 + 2 * 1.5 * 1.5 / 2e8), 1e-6);
}

TEST(HertzMindlin, NormalForceStiffnessAndEnergy) {
  const PairParams p = params(1.0);
  ContactGeometry g{1e-5, 2e-3, 1e-3, 0.0};
  const NormalForce n = hertz_mindlin_normal(p, g);
  EXPECT_NEAR(n.force, 4.0 / 3.0 * p.e_star * std::sqrt(2e-3) * std::pow(1e-5, 1.5), 1e-12);
  EXPECT_NEAR(n.stiffness, 2.0 * p.e_star * std::sqrt(2e-3 * 1e-5), 1e-9);
  EXPECT_NEAR(n.st, 8.0 * p.g_star * std::sqrt(2e-3 * 1e-5), 1e-9);
  EXPECT_NEAR(n.energy, 8.0 / 15.0 * p.e_star * std::sqrt(2e-3) * std::pow(1e-5, 2.5), 1e-15);
}

TEST(HertzMindlin, DampingOpposesApproachWithEdemCoefficient) {
  const PairParams p = params(0.5);
  ContactGeometry g{1e-5, 2e-3, 1e-3, -0.1};  // approaching
  const NormalForce n = hertz_mindlin_normal(p, g);
  const double expected = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(n.stiffness * 1e-3) * 0.1;
  EXPECT_GT(n.force, n.elastic);
  EXPECT_NEAR(n.force - n.elastic, expected, 1e-12);
  EXPECT_NEAR(damping_beta(0.5), std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + M_PI * M_PI), 1e-15);
  EXPECT_EQ(damping_beta(1.0), 0.0);
}

TEST(HertzMindlin, TangentialSpringThenCoulombCap) {
  const PairParams p = params(1.0, 0.3);
  Vec3 xi = Vec3::Zero();
  const double st = 1e4, load = 1.0, dt = 1e-6;
  const Vec3 vt(1e-3, 0, 0);
  Vec3 f = mindlin_tangential(p, st, 1e-3, vt, load, dt, xi);
  EXPECT_NEAR(f.x(), -st * 1e-9, 1e-15);  // elastic: -St xi
  for (int k = 0; k < 100000; ++k) f = mindlin_tangential(p, st, 1e-3, vt, load, dt, xi);
  EXPECT_NEAR(f.norm(), 0.3 * load, 1e-12);  // capped at mu Fn
  EXPECT_NEAR(st * xi.norm(), 0.3 * load, 1e-12);  // the spring stays on the cap
  EXPECT_LT(f.x(), 0.0);
}

TEST(RollingCdt, ConstantTorqueAgainstRotation) {
  const Vec3 t = rolling_cdt_torque(0.1, 2.0, 0.004, Vec3(0, 5.0, 0));
  EXPECT_NEAR(t.y(), -0.1 * 2.0 * 0.004, 1e-15);
  EXPECT_EQ(rolling_cdt_torque(0.1, 2.0, 0.004, Vec3::Zero()), Vec3::Zero());
}

TEST(Jkr, InversionMinimumAndSeparation) {
  PairParams p = params(1.0);
  p.law = ContactLaw::hertz_mindlin_jkr;
  p.surface_energy = 0.3;
  set_jkr_constants(p);
  const double r = 2e-3;
  // The separation point from the pair's precomputed constants: a_s^1.5 = sqrt(pi gamma / E*) R* / 2,
  // dn_s = dn(a_s), and a_s is where dn(a) is smallest (to rounding: the roots are taken in another order).
  const double a_s = jkr_separation_radius(p.surface_energy, p.e_star, r);
  EXPECT_NEAR(std::pow(a_s, 1.5) / (0.5 * std::sqrt(M_PI * p.surface_energy / p.e_star) * r), 1.0, 1e-13);
  EXPECT_NEAR(jkr_separation_overlap(p.surface_energy, p.e_star, r) / jkr_overlap(a_s, p.surface_energy, p.e_star, r),
              1.0, 1e-13);
  EXPECT_GT(jkr_overlap(1.001 * a_s, p.surface_energy, p.e_star, r), jkr_overlap(a_s, p.surface_energy, p.e_star, r));
  EXPECT_GT(jkr_overlap(0.999 * a_s, p.surface_energy, p.e_star, r), jkr_overlap(a_s, p.surface_energy, p.e_star, r));
  // dn(a) round trip, cold and from a warm start on either side of the root.
  for (double a : {4e-5, 1e-4, 3e-4}) {  // above a_s = 2.8e-5 m: the stable branch
    const double dn = jkr_overlap(a, p.surface_energy, p.e_star, r);
    EXPECT_NEAR(jkr_contact_radius(dn, p.surface_energy, p.e_star, r, 0.0) / a, 1.0, 1e-13);
    for (double start : {0.99 * a, 1.01 * a})
      EXPECT_NEAR(jkr_contact_radius(dn, p.surface_energy, p.e_star, r, start) / a, 1.0, 1e-13);
  }
  // The minimum of F over the stable branch is -3 pi gamma R*.
  double fmin = 0.0;
  // From a hair inside dn_s: whether a contact at dn_s itself holds is a matter of the last bit (the
  // sweep's start and the law's own dn_s are two computations; an -O1 sanitizer build rounds them apart).
  const double dn_s = jkr_separation_overlap(p.surface_energy, p.e_star, r);
  const double lo = dn_s + 1e-12 * std::abs(dn_s);
  for (int k = 0; k <= 20000; ++k) {
    ContactHistory h;
    h.active = 1;
    NormalForce n;
    ContactGeometry g{lo + (2e-6 - lo) * k / 20000.0, r, 1e-3, 0.0};
    ASSERT_TRUE(jkr_normal(p, g, h, n));
    fmin = std::min(fmin, n.force);
  }
  EXPECT_NEAR(fmin / (-3.0 * M_PI * p.surface_energy * r), 1.0, 1e-4);
  // A new contact forms only on touching; a held one breaks below dn_s.
  ContactHistory fresh;
  NormalForce n;
  EXPECT_FALSE(jkr_normal(p, ContactGeometry{0.5 * dn_s, r, 1e-3, 0.0}, fresh, n));
  ContactHistory held;
  held.active = 1;
  EXPECT_TRUE(jkr_normal(p, ContactGeometry{0.5 * dn_s, r, 1e-3, 0.0}, held, n));
  EXPECT_FALSE(jkr_normal(p, ContactGeometry{1.01 * dn_s, r, 1e-3, 0.0}, held, n));
  EXPECT_EQ(held.active, 0);
}

TEST(ParallelBond, IncrementsAndStresses) {
  BondParams bp;
  bp.normal_stiffness = 1e9;
  bp.shear_stiffness = 5e8;
  bp.critical_normal_stress = 1e5;
  bp.critical_shear_stress = 1e5;
  const BondSection s = bond_section(1e-3);
  EXPECT_NEAR(s.area, M_PI * 1e-6, 1e-18);
  EXPECT_NEAR(s.polar, M_PI * 1e-12 / 2.0, 1e-24);
  BondLoad l;
  const Vec3 n = Vec3::UnitX();
  // i moves away from j (tension): Fn = -vn Sn A dt.
  parallel_bond_increment(bp, s, n, Vec3(1e-3, 2e-3, 0), Vec3(0.5, 0, 3.0), 1e-4, l);
  EXPECT_NEAR(l.fn, -1e-3 * 1e9 * s.area * 1e-4, 1e-15);
  EXPECT_NEAR(l.ft.y(), -2e-3 * 5e8 * s.area * 1e-4, 1e-15);
  EXPECT_NEAR(l.mn, -0.5 * 5e8 * s.polar * 1e-4, 1e-18);
  EXPECT_NEAR(l.mt.z(), -3.0 * 1e9 * 0.5 * s.polar * 1e-4, 1e-18);
  EXPECT_NEAR(bond_normal_stress(s, l), -l.fn / s.area + 2.0 * l.mt.norm() * 1e-3 / s.polar, 1e-9);
  EXPECT_NEAR(bond_shear_stress(s, l), l.ft.norm() / s.area + std::abs(l.mn) * 1e-3 / s.polar, 1e-9);
  EXPECT_EQ(bond_breaks(bp, s, l), bond_normal_stress(s, l) > 1e5 || bond_shear_stress(s, l) > 1e5);
  // Turning keeps the tangential length and removes the normal part.
  Vec3 v(1.0, 1.0, 0.0);
  turn_into_plane(v, Vec3::UnitX());
  EXPECT_NEAR(v.x(), 0.0, 1e-15);
  EXPECT_NEAR(v.norm(), std::sqrt(2.0), 1e-15);
  // A frame turned by a small angle (the series branch, q = tan^2) and by a larger one (the square
  // root): the length is kept to the rounding of a double (4 ulp of the length), and nothing is left
  // along the new normal.
  for (const double angle : {1e-6, 1e-4, 3e-3, 0.01, 0.3}) {
    Vec3 u(0.0, 2.0e-3, -1.5e-3);  // in the plane normal to x
    const Vec3 m(std::cos(angle), std::sin(angle) * 0.6, std::sin(angle) * 0.8);
    turn_into_plane(u, m);
    EXPECT_NEAR(u.norm() / 2.5e-3, 1.0, 4.0 * std::numeric_limits<double>::epsilon()) << "angle " << angle;
    EXPECT_NEAR(u.dot(m) / 2.5e-3, 0.0, 4.0 * std::numeric_limits<double>::epsilon()) << "angle " << angle;
  }
}

// The breakage test without division or square root must say what the two stresses say: for loads
// spread over the whole range (far inside, near and beyond the strengths, in tension and compression),
// the same answer, except within a relative 1e-12 of a strength, where rounding may tip either way.
TEST(ParallelBond, BreakageTestAgreesWithTheStresses) {
  // The paper's X3 and X4 for the normal stiffness and strength; the shear ones smaller.
  const BondParams bp{.normal_stiffness = 6.65e6,
                      .shear_stiffness = 3.3e6,
                      .critical_normal_stress = 1.18e5,
                      .critical_shear_stress = 0.9e5,
                      .radius = std::nullopt};
  const BondSection s = bond_section(2.5e-3);
  std::uint64_t state = 12345;
  const auto uniform = [&state] {  // splitmix64 to [-1, 1)
    state += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0;
  };
  int breaks = 0, holds = 0;
  for (int k = 0; k < 200000; ++k) {
    BondLoad l;
    // Each term up to about its strength alone (the tangential ones up to 1.1x along a diagonal), so
    // that about as many loads break the bond as hold.
    l.fn = bp.critical_normal_stress * s.area * uniform();
    l.mt = Vec3(uniform(), uniform(), 0.0) * (bp.critical_normal_stress / (2.0 * s.arm) * 0.8);
    l.ft = Vec3(uniform(), 0.0, uniform()) * (bp.critical_shear_stress * s.area * 0.8);
    l.mn = 0.5 * bp.critical_shear_stress / s.arm * uniform();
    const double sigma = bond_normal_stress(s, l), tau = bond_shear_stress(s, l);
    const bool near = std::abs(sigma / bp.critical_normal_stress - 1.0) < 1e-12 ||
                      std::abs(tau / bp.critical_shear_stress - 1.0) < 1e-12;
    if (near) continue;
    const bool expected = sigma > bp.critical_normal_stress || tau > bp.critical_shear_stress;
    ASSERT_EQ(bond_breaks(bp, s, l), expected) << "sigma " << sigma << " tau " << tau;
    (expected ? breaks : holds) += 1;
  }
  // Both outcomes are well represented, so the test can fail either way.
  EXPECT_GT(breaks, 20000);
  EXPECT_GT(holds, 20000);
}

TEST(RigidBody, FreeRotationKeepsSpatialMomentumAndEnergy) {
  const Vec3 inertia(1.0, 2.0, 3.5);
  Quat q = Quat::Identity();
  Vec3 lb(0.3, -1.0, 0.7);
  const Vec3 l0 = lb;
  const double e0 = 0.5 * lb.cwiseProduct(lb).cwiseQuotient(inertia).sum();
  for (int k = 0; k < 10000; ++k) free_rotation_step(1e-3, inertia, q, lb);
  EXPECT_NEAR((q.toRotationMatrix() * lb - l0).norm(), 0.0, 1e-12);
  EXPECT_NEAR(0.5 * lb.cwiseProduct(lb).cwiseQuotient(inertia).sum() / e0, 1.0, 1e-6);
  EXPECT_NEAR(q.norm(), 1.0, 1e-14);
}

TEST(Timestep, RayleighOfPeerBenchmark) {
  // ../shared/peers/common/params.py: r = 3.8 mm soil, nu = 0.5 -> 4.6 % of T_R = 5.84e-6 s.
  EXPECT_NEAR(0.046 * rayleigh_time_step(0.0038, 2600.0, 7.5e7, 0.5), 5.84e-6, 0.01e-6);
}

TEST(LawTable, NamesRoundTrip) {
  for (const auto& e : kContactLaws) {
    ASSERT_TRUE(contact_law_from_name(e.name).has_value());
    EXPECT_EQ(contact_law_name(*contact_law_from_name(e.name)), e.name);
  }
  EXPECT_FALSE(contact_law_from_name("linear").has_value());
}
