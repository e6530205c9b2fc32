// Ring discretisation of petioles and the pseudostem (see petiole_bundle.hpp for the rationale).
#include "builder/petiole_bundle.hpp"

#include <Eigen/Geometry>  // cross products of the ring frame
#include <algorithm>
#include <cmath>

#include "solver/error.hpp"

namespace plantdem::builder {

SeededUniform::SeededUniform(std::uint64_t seed) {
  // splitmix64 spreads neighbouring seeds before they reach the Mersenne twister.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  engine_.seed(z ^ (z >> 31));
}

double SeededUniform::next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

namespace {

/// Two unit vectors completing `axis` to a right-handed frame.
void frame(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d ref = std::abs(axis.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  e1 = axis.cross(ref).normalized();
  e2 = axis.cross(e1);
}

/// Spheres of `radius` on a circle of radius `rho` about `c`, at most one diameter apart along the arc.
void ring(std::vector<BundleSphere>& out, const Eigen::Vector3d& c, const Eigen::Vector3d& e1,
          const Eigen::Vector3d& e2, double rho, double radius, double phase) {
  if (rho < 0.5 * radius) {
    out.push_back({c, radius});
    return;
  }
  const int n = std::max(3, static_cast<int>(std::ceil(2.0 * M_PI * rho / (2.0 * radius) - 1e-9)));
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * M_PI * k / n;
    out.push_back({c + rho * (std::cos(a) * e1 + std::sin(a) * e2), radius});
  }
}

}  // namespace

double band_diameter(const double (&bands)[4], double z, double band_scale) {
  const double centres[4] = {0.025 * band_scale, 0.075 * band_scale, 0.125 * band_scale, 0.175 * band_scale};
  if (z <= centres[0]) return bands[0];
  for (int k = 0; k < 3; ++k)
    if (z <= centres[k + 1]) {
      const double u = (z - centres[k]) / (centres[k + 1] - centres[k]);
      return bands[k] + u * (bands[k + 1] - bands[k]);
    }
  return bands[3];
}

Bundle hollow_tube(const Eigen::Vector3d& base, const Eigen::Vector3d& axis, double length,
                   const std::function<double(double)>& outer_diameter, double wall, double radius,
                   SeededUniform& phase) {
  Bundle b;
  b.length = length;
  Eigen::Vector3d e1, e2;
  frame(axis, e1, e2);
  const double pitch = 2.0 * radius;
  const int rings = static_cast<int>(std::floor(length / pitch + 1e-9)) + 1;
  b.rings = rings;
  // Layers across the wall: one per particle diameter of wall thickness, at least one.
  const int layers = std::max(1, static_cast<int>(std::lround(wall / (2.0 * radius))));
  for (int k = 0; k < rings; ++k) {
    const Eigen::Vector3d c = base + (k * pitch) * axis;
    const double d = outer_diameter(c.z());
    for (int l = 0; l < layers; ++l) {
      // One layer sits mid-wall; several span the wall from its outer to its inner face.
      const double rho = layers == 1 ? 0.5 * (d - wall)
                                     : 0.5 * d - radius - l * (wall - 2.0 * radius) / (layers - 1);
      ring(b.spheres, c, e1, e2, std::max(rho, 0.0), radius, 2.0 * M_PI * phase.next());
    }
  }
  // Real wall volume, Simpson's rule on 2000 panels: the diameter is piecewise linear in height, so the
  // section area is piecewise quadratic and the rule's error is far below the 0.1 % the masses need.
  const int n = 2000;
  auto area = [&](double s) {
    const double d = outer_diameter(base.z() + s * axis.z());
    const double di = std::max(0.0, d - 2.0 * wall);
    return M_PI / 4.0 * (d * d - di * di);
  };
  double sum = area(0.0) + area(length);
  for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * area(length * i / n);
  b.volume = sum * length / (3.0 * n);
  return b;
}

Bundle solid_cylinder(const Eigen::Vector3d& bottom, double top_z, double diameter, double radius, SeededUniform& phase) {
  Bundle b;
  const double height = top_z - bottom.z();
  if (height <= 0.0) throw StageError("plant", "pseudostem top is not above its bottom");
  b.length = height;
  const double pitch = 2.0 * radius;
  // Discs from the bottom up while the sphere stays inside the top face (at least one disc).
  const int discs = std::max(1, static_cast<int>(std::floor((height - radius) / pitch + 1e-9)) + 1);
  b.rings = discs;
  const double R = 0.5 * diameter;
  const int rings = static_cast<int>(std::floor((R - radius) / pitch + 1e-9));
  for (int k = 0; k < discs; ++k) {
    const Eigen::Vector3d c = bottom + Eigen::Vector3d(0, 0, k * pitch);
    b.spheres.push_back({c, radius});
    for (int j = 1; j <= rings; ++j)
      ring(b.spheres, c, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), j * pitch, radius, 2.0 * M_PI * phase.next());
  }
  b.volume = M_PI * R * R * height;
  return b;
}

}  // namespace plantdem::builder
