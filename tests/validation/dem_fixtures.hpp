#pragma once
// Small builders shared by the physics validation cases: one material, a floor, a sphere.
#include <cmath>

#include "solver/world.hpp"

namespace plantdem::dem::testing {

using plantdem::ClumpTemplate;
using plantdem::Material;
using plantdem::TemplateSphere;

/// A stiff-ish elastic solid (E = 7.5e7 Pa, nu = 0.3, rho = 2600 kg/m^3: the paper's soil modulus).
inline Material test_material(const char* name = "solid", double e = 7.5e7, double nu = 0.3, double rho = 2600.0) {
  Material m;
  m.name = name;
  m.density = rho;
  m.youngs_modulus = e;
  m.poisson_ratio = nu;
  return m;
}

inline GeometryDef floor_plane(int material, Vec3 normal = Vec3::UnitZ(), Vec3 point = Vec3::Zero()) {
  GeometryDef g;
  g.name = "floor";
  g.kind = GeometryKind::plane;
  g.material = material;
  g.point = point;
  g.normal = normal;
  return g;
}

inline SphereDef sphere(int material, double radius, Vec3 x, Vec3 v = Vec3::Zero(), Vec3 w = Vec3::Zero()) {
  SphereDef s;
  s.material = material;
  s.radius = radius;
  s.position = x;
  s.velocity = v;
  s.angular_velocity = w;
  return s;
}

inline double sphere_mass(double r, double rho) { return 4.0 / 3.0 * M_PI * r * r * r * rho; }

}  // namespace plantdem::dem::testing
