// The active zone (solver/world_zone.cpp): sleeping spheres.
//  - A sleeping sphere is a fixed target: a sphere that may not sleep hits one and rebounds as from an
//    immobile sphere, Hertz with m* = m of the projectile (Johnson 1985, eqs 11.23-11.24): peak force
//    and contact time within 2 % (as the impact cases), the target not moved by one bit. Awake, the
//    target would recoil (m* = m / 2, contact 24 % shorter): the check can fail.
//  - With nothing asleep the zone changes no bit (the same state hash as a world without it).
//  - With some asleep, the state hash is the same at 1 and 2 threads, and a checkpoint continues
//    bit-identically.
//  - The neighbour list built around the awake spheres is the list a full search gives.
//  - Spheres near a moving geometry wake, spheres far from it sleep: the rule holds at every step up to
//    the half skin a geometry may move between two list builds.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

struct TwoMaterials {
  int plant = 0, soil = 0;
};

TwoMaterials add_materials(World& w, double restitution = 1.0) {
  TwoMaterials m;
  m.plant = w.add_material(test_material("plant"));
  m.soil = w.add_material(test_material("soil"));
  InteractionParams ip;
  ip.restitution = restitution;
  ip.static_friction = 0.5;
  for (int a : {m.plant, m.soil})
    for (int b : {m.plant, m.soil}) w.interactions().set(a, b, ip);
  return m;
}

// A loose bed: `nx` x `nx` x `nz` soil spheres on a jittered lattice above a floor, falling, with one
// plant sphere dropped among them. Deterministic (a fixed linear congruential jitter).
void add_bed(World& w, const TwoMaterials& m, int nx, int nz) {
  const double r = 0.004;
  unsigned long long s = 12345;
  auto jitter = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5) * 0.2 * r;
  };
  w.add_geometry(floor_plane(m.soil));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < nx; ++j)
      for (int i = 0; i < nx; ++i)
        w.add_sphere(sphere(m.soil, r, Vec3(2.3 * r * i + jitter(), 2.3 * r * j + jitter(), r * (1.2 + 2.3 * k))));
  w.add_sphere(sphere(m.plant, r, Vec3(1.15 * r * nx, 1.15 * r * nx, r * (2.0 + 2.3 * nz)), Vec3(0, 0, -2.0)));
}

WorldSettings zone_settings(const TwoMaterials& m, double wake_distance, double wake_speed) {
  WorldSettings s;
  s.active_zone.materials = {m.soil};
  s.active_zone.wake_distance = wake_distance;
  s.active_zone.wake_speed = wake_speed;
  return s;
}

}  // namespace

TEST(ActiveZone, SleepingSphereIsAFixedTarget) {
  const double r = 0.004, v = 1.0;
  // The materials are added in the same order in every world, so their ids are known before.
  WorldSettings s = zone_settings(TwoMaterials{0, 1}, 0.1 * r, 0.5);
  s.gravity = Vec3::Zero();
  s.skin = 20.0 * r;  // no list build during the approach and the impact: the target sleeps throughout
  World w(s);
  const TwoMaterials m = add_materials(w);
  ASSERT_EQ(m.soil, 1);
  w.add_sphere(sphere(m.plant, r, Vec3(0, 0, 2.5 * r), Vec3(0, 0, -v)));
  const Vec3 target(0, 0, 0);
  w.add_sphere(sphere(m.soil, r, target));
  w.initialize();
  ASSERT_TRUE(w.asleep(1));
  ASSERT_FALSE(w.asleep(0));
  double peak = 0.0;
  long in_contact = 0;
  bool touched = false;
  for (long k = 0; k < 1000000; ++k) {
    w.step();
    const double f = w.particles().f[0].norm();
    if (f != 0.0) {
      touched = true;
      ++in_contact;
      peak = std::max(peak, f);
    } else if (touched) {
      break;
    }
  }
  const Material mat = test_material();
  const double e_star = mat.youngs_modulus / (2.0 * (1.0 - mat.poisson_ratio * mat.poisson_ratio));
  const double r_star = 0.5 * r, m_star = sphere_mass(r, mat.density);
  const double dmax = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(dmax, 1.5);
  const double tc = 2.94328 * dmax / v;
  EXPECT_TRUE(w.asleep(1));
  EXPECT_EQ(w.rebuild_count(), 1);
  EXPECT_NEAR(peak / fmax, 1.0, 0.02);
  EXPECT_NEAR(static_cast<double>(in_contact) * w.dt() / tc, 1.0, 0.02);
  EXPECT_NEAR(w.particles().v[0].z(), v, 0.02 * v);  // elastic: the full speed back
  EXPECT_EQ(w.particles().x[1], target);              // not moved by one bit
  EXPECT_EQ(w.particles().v[1], Vec3::Zero());
}

TEST(ActiveZone, NothingAsleepChangesNoBit) {
  auto run = [](bool zone) {
    // A wake distance beyond the bed: every soil sphere is near the plant sphere, so none sleeps.
    WorldSettings s = zone ? zone_settings(TwoMaterials{0, 1}, 1.0, 0.01) : WorldSettings{};
    World w(s);
    const TwoMaterials m = add_materials(w, 0.5);
    add_bed(w, m, 10, 7);  // 701 spheres: above the parallel threshold
    w.set_threads(2);
    w.initialize();
    w.run_steps(3000);
    EXPECT_EQ(w.asleep_count(), 0);
    return w.state_hash();
  };
  EXPECT_EQ(run(true), run(false));
}

TEST(ActiveZone, SameBitsAtAnyThreadCountAndAfterACheckpoint) {
  const double r = 0.004;
  auto make = [&](World& w) {
    const TwoMaterials m = add_materials(w, 0.5);
    add_bed(w, m, 10, 7);
  };
  const WorldSettings s = zone_settings(TwoMaterials{0, 1}, 2.0 * r, 0.05);
  auto run = [&](int threads, int* asleep_mid) {
    World w(s);
    make(w);
    w.set_threads(threads);
    w.initialize();
    w.run_steps(4000);
    if (asleep_mid) *asleep_mid = w.asleep_count();
    w.run_steps(4000);
    return w.state_hash();
  };
  int asleep1 = 0, asleep2 = 0;
  const std::uint64_t h1 = run(1, &asleep1), h2 = run(2, &asleep2);
  EXPECT_EQ(h1, h2);
  EXPECT_EQ(asleep1, asleep2);
  // The case means something only if part of the bed sleeps and part of it is awake.
  EXPECT_GT(asleep1, 0);
  EXPECT_LT(asleep1, 701);

  World a(s);
  make(a);
  a.set_threads(2);
  a.initialize();
  a.run_steps(4000);
  std::stringstream state;
  a.save_state(state);
  World b(s);
  make(b);
  b.set_threads(1);
  b.initialize();
  b.load_state(state);
  EXPECT_EQ(b.asleep_count(), asleep1);
  b.run_steps(4000);
  EXPECT_EQ(b.state_hash(), h1);
}

TEST(ActiveZone, ListBuiltAroundTheAwakeEqualsAFullBuild) {
  // After each list build the world's list (sleeping pairs kept, the rest searched) must be the list a
  // full search of the same positions gives, pair for pair.
  World w(zone_settings(TwoMaterials{0, 1}, 0.008, 0.05));
  const TwoMaterials m = add_materials(w, 0.5);
  add_bed(w, m, 10, 7);
  w.initialize();
  long builds = w.rebuild_count();
  int compared = 0, asleep_seen = 0;
  while (compared < 8 && w.step_count() < 40000) {
    w.step();
    if (w.rebuild_count() == builds) continue;
    builds = w.rebuild_count();
    const Particles& p = w.particles();
    PairList full;
    build_half_list(p.x, p.r, p.body, w.list_margin(), full, 1);
    ASSERT_EQ(w.pair_list().start, full.start) << "build " << builds;
    ASSERT_EQ(w.pair_list().nbr, full.nbr) << "build " << builds;
    ASSERT_EQ(w.pair_list().tpair, full.tpair) << "build " << builds;
    asleep_seen = std::max(asleep_seen, w.asleep_count());
    ++compared;
  }
  EXPECT_GE(compared, 8);
  EXPECT_GT(asleep_seen, 0);  // the kept pairs were used
}

TEST(ActiveZone, SpheresWakeNearAMovingGeometryOnly) {
  const double r = 0.004, wake = 5.0 * r;
  WorldSettings s = zone_settings(TwoMaterials{0, 1}, wake, 10.0);
  s.gravity = Vec3::Zero();
  World w(s);
  const TwoMaterials m = add_materials(w);
  // A plate 29 r from the first of a row of spheres 2.5 r apart, closing at 2 m/s; it stops short of
  // the first sphere, so nothing is hit and only the rule decides who sleeps.
  GeometryDef plate = floor_plane(m.plant, Vec3::UnitX(), Vec3(-30.0 * r, 0, 0));
  plate.name = "plate";
  plate.velocity_profile = {{0.0, Vec3(2.0, 0, 0)}};
  w.add_geometry(plate);
  const int n = 40;
  for (int i = 0; i < n; ++i) w.add_sphere(sphere(m.soil, r, Vec3(2.5 * r * i, 0, 0)));
  w.initialize();
  const double half_skin = 0.5 * w.skin();
  int checked_awake = 0, checked_asleep = 0;
  while (w.geometries()[0].position.x() < -1.5 * r) {
    w.step();
    const double xp = w.geometries()[0].position.x();
    for (int i = 0; i < n; ++i) {
      const double gap = w.particles().x[i].x() - r - xp;
      // The plate moved at most half the skin since the last list build, which set the zone.
      if (gap < wake - half_skin) {
        ASSERT_FALSE(w.asleep(i)) << "sphere " << i << " at gap " << gap;
        ++checked_awake;
      } else if (gap > wake) {
        ASSERT_TRUE(w.asleep(i)) << "sphere " << i << " at gap " << gap;
        ++checked_asleep;
      }
    }
  }
  EXPECT_GT(checked_awake, 0);
  EXPECT_GT(checked_asleep, 0);
}
