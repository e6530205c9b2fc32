// Rigid multi-sphere clumps.
//  - Torque-free rotation of an asymmetric clump (three distinct principal moments, spinning about a
//    generic axis): the spatial angular momentum and the kinetic energy stay constant, drift below
//    1e-6 relative over 1e5 steps (DLM splitting, solver/rigid_body.hpp).
//  - A three-sphere clump on a plane tilted by theta (gravity tilted) stays put for tan(theta) < mu
//    and slides for tan(theta) > mu with a = g (sin(theta) - mu cos(theta)) (Coulomb; 3 %).
#include <gtest/gtest.h>

#include "tests/validation/dem_fixtures.hpp"

using namespace plantdem::dem;
using namespace plantdem::dem::testing;

namespace {

// Mass properties of non-overlapping spheres (sum of sphere inertias, parallel-axis shifted).
ClumpTemplate clump_of(std::vector<TemplateSphere> spheres, double rho) {
  ClumpTemplate t;
  t.name = "test";
  double m = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& s : spheres) {
    const double ms = sphere_mass(s.radius, rho);
    m += ms;
    c += ms * s.center;
  }
  c /= m;
  for (auto& s : spheres) s.center -= c;
  Mat3 inertia = Mat3::Zero();
  for (const auto& s : spheres) {
    const double ms = sphere_mass(s.radius, rho);
    inertia += ms * (0.4 * s.radius * s.radius * Mat3::Identity() + s.center.squaredNorm() * Mat3::Identity() -
                     s.center * s.center.transpose());
  }
  t.spheres = spheres;
  t.mass = m;
  t.inertia = inertia;
  return t;
}

}  // namespace

TEST(Clump, TorqueFreeRotationConservesMomentumAndEnergy) {
  WorldSettings s;
  s.gravity = Vec3::Zero();
  World w(s);
  const int m = w.add_material(test_material());
  ClumpDef c;
  c.shape = clump_of({{Vec3(0, 0, 0), 0.003}, {Vec3(0.005, 0, 0), 0.002}, {Vec3(0, 0.004, 0.001), 0.0015},
                      {Vec3(-0.002, -0.001, 0.004), 0.001}},
                     2600.0);
  c.material = m;
  c.angular_velocity = Vec3(3.0, -1.5, 2.0);  // rad/s
  w.add_clump(c);
  w.initialize();
  const Vec3 inertia = w.bodies().inertia[0];
  ASSERT_GT((inertia.maxCoeff() - inertia.minCoeff()) / inertia.maxCoeff(), 0.1) << "not asymmetric";
  const Vec3 l0 = w.bodies().l[0];
  const double e0 = w.energies().kinetic_rotational;
  double worst_l = 0.0, worst_e = 0.0;
  for (int k = 0; k < 100000; ++k) {
    w.step();
    if (k % 100 == 0 || k == 99999) {
      worst_l = std::max(worst_l, (w.bodies().l[0] - l0).norm() / l0.norm());
      worst_e = std::max(worst_e, std::abs(w.energies().kinetic_rotational - e0) / e0);
    }
  }
  EXPECT_LT(worst_l, 1e-6);
  EXPECT_LT(worst_e, 1e-6);
  // It did tumble: the body-frame momentum moved between axes.
  const Vec3 lb0 = Vec3(3.0, -1.5, 2.0);
  EXPECT_GT(std::abs(w.bodies().omega(0).dot(lb0.normalized()) - lb0.norm()), 1e-3);
}

class Incline : public ::testing::TestWithParam<double> {};

TEST_P(Incline, SlidesOnlyAboveFrictionAngle) {
  const double mu = 0.4, ratio = GetParam();  // tan(theta) / mu
  const double theta = std::atan(ratio * mu), g = 9.81;
  WorldSettings s;
  s.gravity = g * Vec3(std::sin(theta), 0, -std::cos(theta));
  World w(s);
  const int m = w.add_material(test_material());
  InteractionParams ip;
  ip.restitution = 0.3;
  ip.static_friction = mu;
  w.interactions().set(m, m, ip);
  const double r = 0.002;
  ClumpDef c;
  c.shape = clump_of({{Vec3(0, 0, 0), r}, {Vec3(2 * r, 0, 0), r}, {Vec3(r, 1.8 * r, 0), r}}, 2600.0);
  c.material = m;
  c.position = Vec3(0, 0, r * 0.9999);
  w.add_clump(c);
  w.add_geometry(floor_plane(m));
  w.initialize();
  w.run_until(0.02);  // landed and settled in the normal direction
  const double x1 = w.bodies().x[0].x(), v1 = w.bodies().v[0].x(), t1 = w.time();
  w.run_until(0.12);
  const double x2 = w.bodies().x[0].x(), v2 = w.bodies().v[0].x(), t2 = w.time();
  if (ratio < 1.0) {
    EXPECT_LT(std::abs(x2 - x1), 1e-4 * r) << "crept below the friction angle";
    EXPECT_LT(std::abs(v2), 1e-4);
  } else {
    const double a_theory = g * (std::sin(theta) - mu * std::cos(theta));
    EXPECT_NEAR(((v2 - v1) / (t2 - t1)) / a_theory, 1.0, 0.03);
    EXPECT_GT(x2 - x1, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(TanThetaOverMu, Incline, ::testing::Values(0.8, 0.95, 1.05, 1.3));
