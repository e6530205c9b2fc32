// Multiple time stepping of the bonds (solver/world_subcycle.cpp).
//  - A stiff bond between two free spheres, set oscillating, runs at the step of the contacts with
//    substeps for the bond. Velocity Verlet at a substep h oscillates at omega_h with
//    sin(omega_h h / 2) = omega h / 2 (omega^2 = 2 k / m, k = S_n pi R^2), its velocity at every step
//    2 u cos(omega_h t): the run follows that within 2 % of the amplitude over 200 periods (phase and
//    amplitude both), where a single step of the contacts' size (omega dt > 2) would blow up.
//  - A bonded chain dropped on a floor (bonds and contacts together): with substeps and without, the
//    centre of mass rebounds at the same speed within 1 % and is at the same height within 1 % of the
//    fall at the end.
//  - A checkpoint taken between two steps continues bit-identically (the bond loads kept apart are
//    state).
//  - A bonded chain resting on a floor, a loose sphere lying on it: the floor senses the weight of all
//    seven spheres (the time mean of its force over 20 ms of rest, within 0.5 %: at rest the mean is
//    the weight exactly, and the settling leaves less than that). Its contacts with the chain are fast
//    and count through the mean of the substeps; the loose sphere's are slow. Here a reading at the end
//    of each step would pass too; in a pull it did not (a hanging plant read twice its weight), and
//    tests/e2e/test_pull_levers.cpp holds that case.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

constexpr double kR = 0.001;   // m, sphere and bond radius
constexpr double kSn = 1e13;   // N/m^3: stiff enough that the bond needs a step well below the contacts'
constexpr double kRho = 1000.0;

int add_stem(World& w) {
  const int m = w.add_material(test_material("stem", 1e7, 0.3, kRho));
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = 0.5;
  BondParams bp;
  bp.normal_stiffness = kSn;
  bp.shear_stiffness = kSn;
  bp.critical_normal_stress = 1e15;
  bp.critical_shear_stress = 1e15;
  ip.bond = bp;
  w.interactions().set(m, m, ip);
  return m;
}

// A chain of `n` bonded spheres along x at height z0, falling at vz, above a floor.
void add_chain(World& w, int n, double z0, double vz = -0.5) {
  const int m = add_stem(w);
  w.add_geometry(floor_plane(m));
  for (int k = 0; k < n; ++k) w.add_sphere(sphere(m, kR, Vec3(2.0 * kR * k, 0, z0), Vec3(0, 0, vz)));
  for (int k = 0; k + 1 < n; ++k) w.add_bond(k, k + 1);
}

double centre_z(const World& w) {
  double z = 0.0;
  for (const Vec3& x : w.particles().x) z += x.z();
  return z / w.particles().size();
}

double centre_vz(const World& w) {
  double v = 0.0;
  for (const Vec3& u : w.particles().v) v += u.z();
  return v / w.particles().size();
}

}  // namespace

TEST(Subcycle, StiffBondOscillatesAtTheVerletFrequencyOfItsSubstep) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.subcycle_bonds = true;
  s.bonded_contact = BondedContact::none;  // the bond alone: pressed together, the spheres' contact would add to it
  World w(s);
  const int m = add_stem(w);
  const double u = 1e-3;  // m/s, each sphere's initial speed along the bond
  w.add_sphere(sphere(m, kR, Vec3(0, 0, 0), Vec3(-u, 0, 0)));
  w.add_sphere(sphere(m, kR, Vec3(2.0 * kR, 0, 0), Vec3(u, 0, 0)));
  w.add_bond(0, 1);
  w.initialize();
  ASSERT_GT(w.substeps(), 2);
  const double mass = sphere_mass(kR, kRho), k = kSn * M_PI * kR * kR;
  const double omega = std::sqrt(2.0 * k / mass);
  const double h = w.dt() / w.substeps();
  ASSERT_GT(omega * w.dt(), 2.0) << "one step of this size alone would be unstable";
  const double omega_h = 2.0 / h * std::asin(0.5 * omega * h);
  // Velocity Verlet at h keeps x_n = X sin(omega_h t_n) exactly, and its full-step velocities are then
  // v_n = 2 u cos(omega_h t_n) (for v_0 = 2 u). Checked at every step over 200 periods: a frequency
  // off by 1e-4 would be a phase 0.13 rad off at the end, 13 % of the amplitude.
  double worst = 0.0;
  const double t_end = 200.0 * 2.0 * M_PI / omega_h;
  while (w.time() < t_end) {
    w.step();
    const double vr = w.particles().v[1].x() - w.particles().v[0].x();
    worst = std::max(worst, std::abs(vr - 2.0 * u * std::cos(omega_h * w.time())));
  }
  EXPECT_LT(worst / (2.0 * u), 0.02);
}

TEST(Subcycle, BondedChainOnAFloorAgreesWithSingleSteps) {
  struct Result {
    double rebound = 0.0, z_end = 0.0;
    int substeps = 1;
  };
  auto run = [](bool sub) {
    WorldSettings s;
    s.subcycle_bonds = sub;
    World w(s);
    add_chain(w, 6, 1.5 * kR);
    w.initialize();
    Result r;
    r.substeps = w.substeps();
    double vmax = 0.0;
    while (w.time() < 4e-3) {
      w.step();
      vmax = std::max(vmax, centre_vz(w));
    }
    r.rebound = vmax;
    r.z_end = centre_z(w);
    return r;
  };
  const Result one = run(false), sub = run(true);
  ASSERT_EQ(one.substeps, 1);
  ASSERT_GT(sub.substeps, 2);
  ASSERT_GT(one.rebound, 0.05) << "the chain must bounce for the case to test anything";
  EXPECT_NEAR(sub.rebound / one.rebound, 1.0, 0.01);
  const double fall = 1.5 * kR;  // the scale of the motion: the drop height
  EXPECT_NEAR(sub.z_end, one.z_end, 0.01 * fall);
}

TEST(Subcycle, CheckpointContinuesBitIdentically) {
  WorldSettings s;
  s.subcycle_bonds = true;
  auto make = [&](World& w) { add_chain(w, 6, 1.5 * kR); };
  World a(s);
  make(a);
  a.initialize();
  a.run_steps(300);
  std::stringstream state;
  a.save_state(state);
  a.run_steps(300);
  World b(s);
  make(b);
  b.initialize();
  b.load_state(state);
  b.run_steps(300);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(Subcycle, FloorUnderARestingChainSensesItsWeight) {
  WorldSettings s;
  s.subcycle_bonds = true;
  World w(s);
  add_chain(w, 6, kR, 0.0);  // at rest, touching the floor
  const int m = w.particles().material[0];
  w.add_sphere(sphere(m, kR, Vec3(5.0 * kR, 0, 3.0 * kR)));  // loose, falls onto the chain's middle
  w.initialize();
  ASSERT_GT(w.substeps(), 1) << "the case tests the substeps' sensor";
  double mass = 0.0;
  for (double mi : w.particles().m) mass += mi;
  const double weight = 9.81 * mass;
  while (w.time() < 0.02) w.step();  // settles: the contacts' damping
  double impulse = 0.0;
  const double t0 = w.time();
  while (w.time() < t0 + 0.02) {
    w.step();
    impulse -= w.geometries()[0].force.z() * w.dt();  // the force on the floor points down
  }
  const double mean = impulse / (w.time() - t0);
  EXPECT_NEAR(mean / weight, 1.0, 0.005) << "the floor senses " << mean << " N under " << weight << " N";
}
