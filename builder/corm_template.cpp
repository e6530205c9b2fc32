// Analytic corm templates and template transforms (see corm_template.hpp).
#include "builder/corm_template.hpp"

#include <algorithm>
#include <cmath>

#include "builder/plant_physics.hpp"
#include "solver/error.hpp"

namespace plantdem::builder {

ClumpTemplate ellipsoid_corm(const std::string& name, const std::string& material, const Eigen::Vector3d& dims,
                             double density, int spheres) {
  if (spheres < 1 || dims.minCoeff() <= 0.0)
    throw InputError(name, "an ellipsoid corm needs positive dimensions and at least one sphere", "");
  const double a = dims.x() / 2, b = dims.y() / 2, c = dims.z() / 2;
  ClumpTemplate t;
  t.name = name;
  t.material = material;
  t.volume = 4.0 / 3.0 * M_PI * a * b * c;
  t.mass = t.volume * density;
  t.inertia.setZero();
  t.inertia(0, 0) = t.mass / 5.0 * (b * b + c * c);
  t.inertia(1, 1) = t.mass / 5.0 * (a * a + c * c);
  t.inertia(2, 2) = t.mass / 5.0 * (a * a + b * b);
  // Centres evenly over the height on the long axis, each the largest sphere about its centre that stays
  // inside the spheroid of the narrower half-width a: the nearest surface point of (0, 0, z) is off the
  // axis, r = a sqrt(1 - z^2 / (c^2 - a^2)), while |z| <= (c^2 - a^2) / c, and the pole, r = c - |z|,
  // beyond. The stack then spans exactly the height and never leaves the outline.
  const double a_min = std::min(a, b);
  const double e2 = c * c - a_min * a_min;
  for (int k = 0; k < spheres; ++k) {
    const double z = spheres == 1 ? 0.0 : -c + c * (2.0 * k + 1.0) / spheres;
    const double r = (e2 > 0.0 && std::abs(z) <= e2 / c) ? a_min * std::sqrt(1.0 - z * z / e2) : c - std::abs(z);
    t.spheres.push_back({Eigen::Vector3d(0, 0, z), r});
    t.sphere_volume_sum += sphere_volume(r);
  }
  t.sphere_density = corrected_density(t.volume, density, t.sphere_volume_sum);
  return t;
}

ClumpTemplate scaled(const ClumpTemplate& t, double s) {
  ClumpTemplate o = t;
  for (auto& sp : o.spheres) {
    sp.center *= s;
    sp.radius *= s;
  }
  const double s3 = s * s * s;
  o.volume *= s3;
  o.mass *= s3;
  o.sphere_volume_sum *= s3;
  o.inertia *= s3 * s * s;
  return o;
}

ClumpTemplate with_density(const ClumpTemplate& t, double density) {
  ClumpTemplate o = t;
  const double old_density = t.volume > 0.0 ? t.mass / t.volume : density;
  o.mass = t.volume * density;
  if (old_density > 0.0) o.inertia *= density / old_density;
  o.sphere_density = corrected_density(o.volume, density, o.sphere_volume_sum);
  return o;
}

double top_on_axis(const ClumpTemplate& t) {
  double top = -1e300, any = -1e300;
  for (const auto& sp : t.spheres) {
    any = std::max(any, sp.center.z() + sp.radius);
    const double rho2 = sp.center.x() * sp.center.x() + sp.center.y() * sp.center.y();
    if (rho2 < sp.radius * sp.radius) top = std::max(top, sp.center.z() + std::sqrt(sp.radius * sp.radius - rho2));
  }
  return top > -1e299 ? top : any;
}

}  // namespace plantdem::builder
