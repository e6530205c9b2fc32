// Tangential and rolling friction of a sphere on a plane.
//  - Slip-to-roll: a sphere launched sliding (v0, no spin) ends rolling at v = 5/7 v0 (angular momentum
//    about the contact point is conserved: m v0 r = m v r + 2/5 m r^2 v / r). Tolerance 2 %.
//  - Rolling friction (CDT): a sphere rolling without slip decelerates at a = 5/7 mu_r g
//    (m a = F_t, I a / r = -F_t r - mu_r m g r, I = 2/5 m r^2). Tolerance 3 %.
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

// A sphere resting at its static Hertz overlap on the floor (so it does not bounce), moving along x.
World rolling_world(double mu_s, double mu_r, Vec3 v, Vec3 w) {
  World world;
  const Material mat = test_material();
  const int m = world.add_material(mat);
  InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = mu_s;
  ip.rolling_friction = mu_r;
  world.interactions().set(m, m, ip);
  const double r = 0.004;
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / mat.youngs_modulus);
  const double weight = sphere_mass(r, mat.density) * 9.81;
  const double d_static = std::pow(weight / (4.0 / 3.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
  world.add_sphere(sphere(m, r, Vec3(0, 0, r - d_static), v, w));
  world.add_geometry(floor_plane(m));
  world.initialize();
  return world;
}

}  // namespace

TEST(Friction, SlipToRollFiveSevenths) {
  const double v0 = 1.0, mu = 0.3;
  World w = rolling_world(mu, 0.0, Vec3(v0, 0, 0), Vec3::Zero());
  // Sliding lasts t = 2 v0 / (7 mu g) = 0.097 s; run twice as long.
  w.run_until(2.0 * 2.0 * v0 / (7.0 * mu * 9.81));
  const double r = w.particles().r[0];
  EXPECT_NEAR(w.particles().v[0].x() / v0, 5.0 / 7.0, 0.02 * 5.0 / 7.0);
  // And it rolls: contact-point slip below 1 % of the speed.
  EXPECT_LT(std::abs(w.particles().v[0].x() - r * w.particles().w[0].y()), 0.01 * v0);
}

TEST(Friction, RollingResistanceDeceleration) {
  const double v0 = 0.5, mu_r = 0.05, r = 0.004;
  World w = rolling_world(0.5, mu_r, Vec3(v0, 0, 0), Vec3(0, v0 / r, 0));
  const double a_theory = 5.0 / 7.0 * mu_r * 9.81;  // stops after v0 / a = 1.43 s
  w.run_until(0.2);
  const double t1 = w.time(), v1 = w.particles().v[0].x();
  w.run_until(1.0);
  const double t2 = w.time(), v2 = w.particles().v[0].x();
  const double a = (v1 - v2) / (t2 - t1);
  EXPECT_NEAR(a / a_theory, 1.0, 0.03) << "a = " << a << " m/s^2, theory " << a_theory;
}
