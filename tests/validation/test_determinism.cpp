// Determinism: the same scenario gives the same state hash, at one thread and at several: forces are
// gathered per particle in list order, never summed in thread order (solver/world.hpp). 3000 cohesive,
// frictional, rolling spheres poured into a box.
//
// The hash is also held to a recorded literal, so a numeric change between versions is caught, not
// only a change between thread counts. The literal may change only with a deliberate change of the
// physics or of the order of a sum (a contact law, the integrator, the list's or the gather's order),
// recorded as such in the commit that changes it; a pure restructuring must keep it.
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

// run()'s state hash after 800 steps (1567 contacts); the same in release and debug builds.
constexpr std::uint64_t kRecordedHash = 0x518615db0faff0ebull;

std::uint64_t run(int threads) {
  World w;
  w.set_threads(threads);
  const int m = w.add_material(test_material());
  InteractionParams ip;
  ip.law = ContactLaw::hertz_mindlin_jkr;
  ip.restitution = 0.3;
  ip.static_friction = 0.4;
  ip.rolling_friction = 0.1;
  ip.surface_energy = 0.2;
  w.interactions().set(m, m, ip);
  const double r = 0.002;
  int k = 0;
  for (int iz = 0; iz < 15; ++iz)
    for (int iy = 0; iy < 10; ++iy)
      for (int ix = 0; ix < 20; ++ix, ++k) {
        const Vec3 jitter(0.05 * r * std::sin(1.3 * k), 0.05 * r * std::cos(0.7 * k), 0.0);
        // Spacing 3.9 mm for radii 1.8-2.2 mm: the lattice starts compressed and bursts into contacts.
        const Vec3 x(0.003 + 0.0039 * ix, 0.003 + 0.0039 * iy, 0.003 + 0.0039 * iz);
        w.add_sphere(sphere(m, r * (1.0 + 0.1 * std::sin(2.1 * k)), x + jitter, Vec3(0.1 * std::sin(0.3 * k), 0, 0)));
      }
  const Vec3 lo = Vec3::Zero(), hi(0.085, 0.045, 0.2);
  for (int a = 0; a < 2; ++a) {
    w.add_geometry(floor_plane(m, Vec3::Unit(a), lo));
    w.add_geometry(floor_plane(m, -Vec3::Unit(a), hi));
  }
  w.add_geometry(floor_plane(m, Vec3::UnitZ(), lo));
  w.initialize();
  w.run_steps(800);
  EXPECT_GT(w.contact_count(), 500);
  return w.state_hash();
}

}  // namespace

TEST(Determinism, SameHashAtAnyThreadCount) {
  const std::uint64_t h1 = run(1);
  EXPECT_EQ(h1, kRecordedHash) << std::hex << "state hash 0x" << h1;
  EXPECT_EQ(h1, run(1));
  EXPECT_EQ(h1, run(2));
  EXPECT_EQ(h1, run(3));
}
