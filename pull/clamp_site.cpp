// The petiole section the plates grip; see clamp_site.hpp.
#include "pull/clamp_site.hpp"

#include <algorithm>
#include <cmath>

namespace plantdem::pull {

ClampSite clamp_site(const Model& m, const PlateSpec& p) {
  ClampSite s;
  const auto& P = m.plant.particles;
  const double z0 = p.bottom, z1 = p.bottom + p.height;
  std::vector<int> in_band;
  double ysum = 0.0;
  for (int i = 0; i < static_cast<int>(P.size()); ++i) {
    s.top = std::max(s.top, P[i].position.z() + P[i].radius);
    if (P[i].position.z() + P[i].radius > z0 && P[i].position.z() - P[i].radius < z1) {
      in_band.push_back(i);
      ysum += P[i].position.y();
    }
  }
  if (in_band.empty()) return s;
  s.yc = ysum / static_cast<double>(in_band.size());
  s.xmin = 1e300;
  s.xmax = -1e300;
  for (int i : in_band)
    if (std::abs(P[i].position.y() - s.yc) < 0.5 * p.width + P[i].radius) {
      s.band.push_back(i);
      s.xmin = std::min(s.xmin, P[i].position.x() - P[i].radius);
      s.xmax = std::max(s.xmax, P[i].position.x() + P[i].radius);
    }
  // Hertz force of the spheres facing each plate (within one radius of the outermost) at 10 % overlap.
  const Material steel = base_material(m, "steel");
  double left = 0.0, right = 0.0;
  for (int i : s.band) {
    const PlantParticle& q = P[i];
    const Material mat = base_material(m, m.materials[q.material].name);
    const double e_star = 1.0 / ((1 - mat.poisson_ratio * mat.poisson_ratio) / mat.youngs_modulus +
                                 (1 - steel.poisson_ratio * steel.poisson_ratio) / steel.youngs_modulus);
    const double f = 4.0 / 3.0 * e_star * std::sqrt(q.radius) * std::pow(kReachOverlap * q.radius, 1.5);
    if (q.position.x() + q.radius >= s.xmax - q.radius) right += f;
    if (q.position.x() - q.radius <= s.xmin + q.radius) left += f;
  }
  s.reachable = std::min(left, right);
  return s;
}

}  // namespace plantdem::pull
