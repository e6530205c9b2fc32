// The critical bond step (solver/timestep.hpp) on systems whose modes are known in closed form.
//  - Two equal free spheres (m, r, I = 2/5 m r^2) touching, one bond of radius r, S_n = S_t: the modes
//    are axial 2 k/m, relative shear with equal rotations k (2/m + 2 r^2/I) = 7 k/m, twist and bending
//    (lower). So the critical step is 2 / sqrt(7 k/m); the engine's network estimate (solver/timestep.hpp)
//    lies within 1 % below it (within 10 %). The chosen step is kBondStepFraction of it.
//  - Their axial vibration has the period 2 pi sqrt(m_eff / k_n), m_eff = m/2, k_n = S_n pi r^2: measured
//    at a tenth of the critical step (Verlet's period error (omega dt)^2/24 < 0.05 %) within 0.5 %.
//  - Just below the critical step (0.9 x) the pair stays bounded for 20,000 steps from a perturbation of
//    every degree of freedom; just above (1.1 x, forced) it blows up within 2,000 steps (a mode at
//    omega dt = 2.2 grows 2.4x per step): the bound is the real limit within 10 %, not a guess.
//  - A set step above the critical one is refused naming the bond, the particle and the fix.
//  - A bundle (a 3 x 3 x 4 lattice of touching spheres, each bonded to its face neighbours, up to six
//    bonds each): the per-body bound is loose there, so the step comes from the network's own stiffest
//    mode (power iteration). The engine's integrator is the judge: at 0.97 x the reported critical step
//    the bundle stays bounded for 20,000 steps from a perturbation of every degree of freedom (Verlet's
//    energy at omega dt = 1.94 oscillates by up to 1 / (1 - 0.94) ~ 17x), at 1.03 x it blows up within
//    2,000 steps (omega dt = 2.06 grows 1.6x per step): the estimate is the real limit within 3 %.
//  - A clump member bonded to a fixed sphere: the bond moves the whole clump (its mass and its inertia
//    about its centre of mass, the contact point 2 r from it), so the critical step is the clump's, far
//    above the member sphere's own; stable at 0.9 x, unstable at 1.1 x.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

constexpr double kR = 0.001;    // m
constexpr double kRho = 1000.0;  // kg/m^3
constexpr double kS = 1e10;      // N/m^3, S_n = S_t

int bonded_material(World& w) {
  const int m = w.add_material(test_material("stem", 1e7, 0.3, kRho));
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = 0.5;
  BondParams bp;
  bp.normal_stiffness = bp.shear_stiffness = kS;
  bp.critical_normal_stress = bp.critical_shear_stress = 1e15;  // never breaks here
  ip.bond = bp;
  w.interactions().set(m, m, ip);
  return m;
}

WorldSettings quiet(double dt = 0.0, bool force = false) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.time_step = dt;
  s.force_time_step = force;
  return s;
}

/// Two touching spheres along x with one bond; velocities perturb every degree of freedom.
void add_pair(World& w, bool perturb_all) {
  const int m = bonded_material(w);
  w.add_sphere(sphere(m, kR, Vec3::Zero(), perturb_all ? Vec3(1e-3, 2e-3, -1e-3) : Vec3(1e-3, 0, 0),
                      perturb_all ? Vec3(1.0, -2.0, 3.0) : Vec3::Zero()));
  w.add_sphere(sphere(m, kR, Vec3(2.0 * kR, 0, 0), perturb_all ? Vec3(-1e-3, -1e-3, 2e-3) : Vec3(-1e-3, 0, 0),
                      perturb_all ? Vec3(-2.0, 1.0, 2.0) : Vec3::Zero()));
  w.add_bond(0, 1);
}

double pair_critical_step() {
  const double m = sphere_mass(kR, kRho), k = kS * M_PI * kR * kR;
  return 2.0 / std::sqrt(7.0 * k / m);
}

/// Steps until BlowUpError or n steps; returns the largest energy / initial energy seen (inf on blow-up).
double run_energy_growth(World& w, int n) {
  const double e0 = w.energies().total();
  double worst = 1.0;
  try {
    for (int k = 0; k < n; ++k) {
      w.step();
      const double e = w.energies().total();
      if (!std::isfinite(e)) return INFINITY;
      worst = std::max(worst, e / e0);
    }
  } catch (const BlowUpError&) {
    return INFINITY;
  }
  return worst;
}

/// run_energy_growth of a fresh system that `add` builds, at step dt (forced: accepted above the
/// critical step).
template <class Add>
double growth_at(double dt, bool force, Add add, int steps) {
  World w(quiet(dt, force));
  add(w);
  w.initialize();
  return run_energy_growth(w, steps);
}

}  // namespace

TEST(BondTimeStep, TwoSpheresCriticalStepIsTheShearRotationMode) {
  WorldSettings s = quiet();
  s.rayleigh_fraction = 1.0;  // the whole Rayleigh step: the bond, not the contacts, limits the step
  World w(s);
  add_pair(w, false);
  w.initialize();
  EXPECT_LE(w.bond_step(), pair_critical_step());
  EXPECT_GT(w.bond_step(), 0.99 * pair_critical_step());
  EXPECT_EQ(w.bond_step_bond(), 0);
  // The chosen step is kBondStepFraction of the critical one.
  ASSERT_LT(kBondStepFraction * w.bond_step(), s.rayleigh_fraction * w.rayleigh_step());
  EXPECT_NEAR(w.dt() / (kBondStepFraction * w.bond_step()), 1.0, 1e-12);
}

TEST(BondTimeStep, AxialPeriodIsTwoPiSqrtMeffOverK) {
  World w(quiet(0.1 * pair_critical_step()));
  add_pair(w, false);
  w.initialize();
  // Separation minus rest length crosses zero downwards twice per period: time the crossings.
  const auto& p = w.particles();
  std::vector<double> down;
  double prev = p.x[1].x() - p.x[0].x() - 2.0 * kR;
  while (down.size() < 11) {
    w.step();
    const double s = p.x[1].x() - p.x[0].x() - 2.0 * kR;
    if (prev > 0.0 && s <= 0.0) down.push_back(w.time() - w.dt() * s / (s - prev));
    prev = s;
  }
  const double period = (down.back() - down.front()) / 10.0;
  const double m_eff = 0.5 * sphere_mass(kR, kRho), k = kS * M_PI * kR * kR;
  EXPECT_NEAR(period / (2.0 * M_PI * std::sqrt(m_eff / k)), 1.0, 0.005);
}

TEST(BondTimeStep, StableBelowTheCriticalStepUnstableAbove) {
  {
    World w(quiet(0.9 * pair_critical_step()));
    add_pair(w, true);
    w.initialize();
    // Verlet's energy at omega dt = 1.8 oscillates by up to 1 / (1 - 0.81) ~ 5x, but does not grow.
    EXPECT_LT(run_energy_growth(w, 20000), 10.0);
  }
  {
    World w(quiet(1.1 * pair_critical_step(), true));
    add_pair(w, true);
    w.initialize();
    EXPECT_GT(run_energy_growth(w, 2000), 1e6);
  }
}

TEST(BondTimeStep, AStepAboveTheCriticalOneIsRefusedNamingTheBond) {
  World w(quiet(1.01 * pair_critical_step()));
  add_pair(w, false);
  try {
    w.initialize();
    FAIL() << "a step above the critical bond step was accepted";
  } catch (const plantdem::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("simulation.time_step"), std::string::npos) << msg;
    EXPECT_NE(msg.find("critical bond step"), std::string::npos) << msg;
    EXPECT_NE(msg.find("bonds[0]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("particle 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("force_time_step"), std::string::npos) << msg;
  }
}

namespace {

/// A dumbbell clump (two spheres of radius r at x = 2r and 4r, mass 2 m, inertia of the two spheres
/// about its centre) whose near member is bonded to a fixed sphere at the origin. Returns the critical
/// step in closed form.
double add_clump_case(World& w) {
  const int m = bonded_material(w);
  SphereDef fixed = sphere(m, kR, Vec3::Zero());
  fixed.motion = Motion::prescribed;
  w.add_sphere(fixed);
  ClumpDef c;
  c.material = m;
  c.shape.name = "dumbbell";
  c.shape.spheres = {{Vec3(-kR, 0, 0), kR}, {Vec3(kR, 0, 0), kR}};
  const double ms = sphere_mass(kR, kRho);
  c.shape.mass = 2.0 * ms;
  const double axial = 2.0 * 0.4 * ms * kR * kR, side = axial + 2.0 * ms * kR * kR;
  c.shape.inertia = Vec3(axial, side, side).asDiagonal();
  c.position = Vec3(3.0 * kR, 0, 0);
  c.velocity = Vec3(1e-3, 2e-3, -1e-3);
  c.angular_velocity = Vec3(1.0, 2.0, -1.0);
  w.add_clump(c);
  w.add_bond(0, 1);
  // Closed form. Axial: k_n / M. Twist: S_t J / I_axial. Shear in y (z alike) with the rotation about z:
  // the rate v_y - 2 r w_z carries k_t, w_z carries the bending k_b; the 2 x 2 generalized eigenproblem
  // (k_t [1 -2r; -2r 4r^2] + k_b [0 0; 0 1]) x = omega^2 diag(M, I_side) x.
  const double kn = kS * M_PI * kR * kR, kt = kn, polar = 0.5 * M_PI * std::pow(kR, 4);
  const double kb = 0.5 * kS * polar, ktw = kS * polar;
  const double mm = 2.0 * ms;
  const double a = kt / mm, d = (4.0 * kR * kR * kt + kb) / side, b = -2.0 * kR * kt / std::sqrt(mm * side);
  const double shear = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  const double w2 = std::max({kn / mm, ktw / axial, shear});
  return 2.0 / std::sqrt(w2);
}

}  // namespace

TEST(BondTimeStep, AClumpMemberCountsWithTheClumpsMassAndInertia) {
  double critical = 0.0;
  {
    World w(quiet());
    critical = add_clump_case(w);
    w.initialize();
    EXPECT_NEAR(w.bond_step() / critical, 1.0, 1e-9);
    // The member sphere alone (free, its own m and 2/5 m r^2) would allow less than the clump does.
    EXPECT_GT(w.bond_step(), 1.2 * 2.0 / std::sqrt(3.5 * kS * M_PI * kR * kR / sphere_mass(kR, kRho)));
  }
  const auto clump = [](World& w) { add_clump_case(w); };
  EXPECT_LT(growth_at(0.9 * critical, false, clump, 20000), 10.0);
  EXPECT_GT(growth_at(1.1 * critical, true, clump, 2000), 1e6);
}

namespace {

/// A 3 x 3 x 4 lattice of touching spheres, face neighbours bonded, velocities perturbing every degree
/// of freedom (a fixed pseudo-random pattern).
void add_bundle(World& w) {
  const int m = bonded_material(w);
  constexpr int nx = 3, ny = 3, nz = 4;
  const auto id = [](int i, int j, int k) { return (k * ny + j) * nx + i; };
  unsigned seed = 12345u;
  const auto draw = [&seed] {
    seed = seed * 1103515245u + 12345u;
    return static_cast<double>((seed >> 8) & 0xffff) / 65536.0 - 0.5;
  };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        w.add_sphere(sphere(m, kR, 2.0 * kR * Vec3(i, j, k), 1e-3 * Vec3(draw(), draw(), draw()),
                            Vec3(draw(), draw(), draw())));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (i + 1 < nx) w.add_bond(id(i, j, k), id(i + 1, j, k));
        if (j + 1 < ny) w.add_bond(id(i, j, k), id(i, j + 1, k));
        if (k + 1 < nz) w.add_bond(id(i, j, k), id(i, j, k + 1));
      }
}

}  // namespace

TEST(BondTimeStep, ABundleRunsAtTheNetworksCriticalStep) {
  double critical = 0.0;
  {
    World w(quiet());
    add_bundle(w);
    w.initialize();
    critical = w.bond_step();
    // A sphere with six bonds is stiffer than the pair's (the pair's modes bound it from below) but far
    // less than six times as stiff: the step lies between the pair's / sqrt(6) and the pair's.
    EXPECT_LT(critical, pair_critical_step());
    EXPECT_GT(critical, pair_critical_step() / std::sqrt(6.0));
  }
  EXPECT_LT(growth_at(0.97 * critical, false, add_bundle, 20000), 40.0);
  EXPECT_GT(growth_at(1.03 * critical, true, add_bundle, 2000), 1e6);
}
