// Cell-list bond formation (see bonds.hpp for the rationale).
#include "builder/bonds.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace plantdem::builder {

namespace {
// 21 bits per axis: a plant is at most ~2 million cells across, far beyond any real plant.
std::int64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t off = 1 << 20;
  return ((x + off) << 42) | ((y + off) << 21) | (z + off);
}
}  // namespace

BondFormation form_bonds(const std::vector<PlantParticle>& p, const std::function<int(int, int)>& kind_of) {
  BondFormation out;
  const int n = static_cast<int>(p.size());
  if (n == 0) return out;
  double rmax = 0.0;
  for (const auto& q : p) rmax = std::max({rmax, q.contact_radius, q.radius});
  const double cell = 2.0 * rmax;
  Eigen::Vector3d lo = p[0].position;
  for (const auto& q : p) lo = lo.cwiseMin(q.position);
  auto coord = [&](const Eigen::Vector3d& x, int a) {
    return static_cast<std::int64_t>(std::floor((x[a] - lo[a]) / cell));
  };
  std::vector<std::pair<std::int64_t, int>> cells;
  cells.reserve(p.size());
  for (int i = 0; i < n; ++i)
    cells.emplace_back(cell_key(coord(p[i].position, 0), coord(p[i].position, 1), coord(p[i].position, 2)), i);
  std::sort(cells.begin(), cells.end());

  std::vector<int> near;
  for (int i = 0; i < n; ++i) {
    const auto& a = p[i];
    const std::int64_t cx = coord(a.position, 0), cy = coord(a.position, 1), cz = coord(a.position, 2);
    near.clear();
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const std::int64_t key = cell_key(cx + dx, cy + dy, cz + dz);
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(key, -1));
          for (; it != cells.end() && it->first == key; ++it)
            if (it->second > i) near.push_back(it->second);
        }
    std::sort(near.begin(), near.end());
    for (int j : near) {
      const auto& b = p[j];
      if (a.clump >= 0 && a.clump == b.clump) continue;  // members of one rigid body never bond
      const double d = (a.position - b.position).norm();
      const bool films_touch = d < a.contact_radius + b.contact_radius;
      const bool overlap = d < a.radius + b.radius;
      if (!films_touch && !overlap) continue;
      const int kind = kind_of(i, j);
      if (kind >= 0 && films_touch) {
        out.bonds.push_back({i, j, std::min(a.contact_radius, b.contact_radius), kind});
      } else if (overlap && kind < 0) {
        ++out.unbonded_overlaps;
      }
    }
  }
  return out;
}

}  // namespace plantdem::builder
