// JKR cohesion under displacement control (two spheres pulled apart quasi-statically, both prescribed,
// no damping so the force is the law's): the largest tensile force is the pull-off
// 3 pi gamma R* = (3/2) pi w R* (w = 2 gamma, solver/contact/jkr.hpp), within 3 %; the
// contact holds past it until the JKR separation overlap dn_s, where the force is -5/3 pi gamma R*
// (3 %; the last stretch is walked slowly because F(dn) has infinite slope there).
#include <gtest/gtest.h>

#include "solver/contact/jkr.hpp"
#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

TEST(Jkr, PullOffForceAndSeparation) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const Material mat = test_material();
  const int m = w.add_material(mat);
  InteractionParams ip;
  ip.law = ContactLaw::hertz_mindlin_jkr;
  ip.restitution = 1.0;
  ip.static_friction = 0.3;
  ip.surface_energy = 0.5;  // J/m^2
  w.interactions().set(m, m, ip);
  const double r = 0.004, r_eff = 0.5 * r, speed = 1e-3;
  SphereDef a = sphere(m, r, Vec3::Zero());
  a.motion = Motion::prescribed;
  SphereDef b = sphere(m, r, Vec3(2.0 * r - 2e-6, 0, 0), Vec3(speed, 0, 0));  // 2 um overlap, separating
  b.motion = Motion::prescribed;
  w.add_sphere(a);
  w.add_sphere(b);
  w.initialize();
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / mat.youngs_modulus);
  const double dn_s = jkr_separation_overlap(ip.surface_energy, e_star, r_eff);
  double f_min = 0.0, f_last = 0.0, overlap_last = 0.0;
  for (int k = 0; k < 200000; ++k) {
    w.step();
    const double f = w.particles().f[1].x();  // along n (from a to b): negative pulls b back
    const double overlap = 2.0 * r - (w.particles().x[1] - w.particles().x[0]).norm();
    if (f == 0.0 && overlap < 0.0) break;
    // Near separation F(dn) is singular (d dn / da = 0 at a_s): approach it 100 times slower.
    if (overlap < 0.8 * dn_s) w.particles_mutable().v[1].x() = 0.01 * speed;
    f_min = std::min(f_min, f);
    f_last = f;
    overlap_last = overlap;
  }
  const double pull_off = 3.0 * M_PI * ip.surface_energy * r_eff;
  EXPECT_NEAR(-f_min / pull_off, 1.0, 0.03);
  EXPECT_NEAR(-f_last / (5.0 / 9.0 * pull_off), 1.0, 0.03);
  const double step = 0.01 * speed * w.dt();
  EXPECT_NEAR(overlap_last, dn_s, step + 1e-3 * std::abs(dn_s));
}
