// An undamped, frictionless elastic system (e = 1, mu = 0): 27 spheres in a closed box of planes, with
// velocities that make them collide with each other and the walls. Kinetic plus elastic energy is a
// conserved quantity of the continuous system; velocity Verlet keeps it to O(dt^2) without drift.
// Tolerance: 1e-4 relative over 1e5 steps, at 2 % of the Rayleigh step.
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

TEST(Energy, UndampedElasticSystemHasNoDrift) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.rayleigh_fraction = 0.02;
  World w(s);
  const int m = w.add_material(test_material());
  InteractionParams ip;
  ip.restitution = 1.0;
  ip.static_friction = 0.0;
  w.interactions().set(m, m, ip);
  const double r = 0.004, box = 0.04;
  int k = 0;
  for (int iz = 0; iz < 3; ++iz)
    for (int iy = 0; iy < 3; ++iy)
      for (int ix = 0; ix < 3; ++ix, ++k) {
        const Vec3 x(0.008 + 0.012 * ix, 0.008 + 0.012 * iy, 0.008 + 0.012 * iz);
        const Vec3 v(std::sin(1.7 * k), std::cos(2.3 * k), std::sin(0.9 * k + 1.0));
        w.add_sphere(sphere(m, r, x, 0.5 * v));
      }
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(box);
  for (int a = 0; a < 3; ++a) {
    w.add_geometry(floor_plane(m, Vec3::Unit(a), lo));
    w.add_geometry(floor_plane(m, -Vec3::Unit(a), hi));
  }
  w.initialize();
  const double e0 = w.energies().kinetic() + w.energies().elastic();
  double worst = 0.0;
  int collisions = 0;
  for (int step = 0; step < 100000; ++step) {
    w.step();
    if (step % 50 == 0) {
      const Energies e = w.energies();
      worst = std::max(worst, std::abs(e.kinetic() + e.elastic() - e0) / e0);
      collisions += e.elastic() > 0.0 ? 1 : 0;
    }
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(collisions, 100) << "the spheres barely collided: the test would prove nothing";
}
