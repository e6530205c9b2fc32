// The active zone: sleeping soil (WorldSettings::active_zone).
//
// Rule. At every list build, each sphere that may sleep (a free sphere of a named material, not in a
// clump and bonded to nothing when the zone is first set) is asleep until the next build unless it is
// within wake_distance (surface to surface) of a source: a sphere that may not sleep (the plant, a
// clump, a prescribed sphere), a sleepy sphere moving faster than wake_speed (|v| or r |w|), or a
// geometry that moves (a servo, a velocity profile, or a velocity now). A sleeping sphere is not
// integrated, is given no force, and its pairs with other sleeping spheres are not evaluated; an awake
// sphere feels a sleeping one as it lies, so to it the sleeping bed is a fixed wall. Its velocity, its contact histories and its wall contacts are kept as
// they were, and it carries on from them when it wakes. Sensors still sum a sleeping sphere's wall
// forces as they were when it fell asleep.
//
// Why at list builds: between two builds nothing moves more than half the skin, so a source cannot
// cross the wake distance (several grain diameters) before the next build rechecks it; and the set is
// a function of the state alone, so it is the same at any thread count and after a checkpoint.
//
// What it costs in accuracy: a stress wave runs through a bed far faster than a build interval, so the
// far field's elastic give (nanometres) is lost. Whether that shows in a pull is measured, not assumed:
// with and without the zone on one bed, against two beds without it (bench/README.md, "Active zone").
// Energies leave out the springs of pairs of two sleeping spheres.
#include <algorithm>
#include <cmath>

#include "solver/world.hpp"

namespace plantdem::dem {

namespace {

bool geometry_moves(const Geometry& g) {
  if (g.def.servo) return true;
  if (g.velocity.squaredNorm() > 0.0) return true;
  for (const VelocityKey& k : g.def.velocity_profile)
    if (k.velocity.squaredNorm() > 0.0) return true;
  return false;
}

}  // namespace

void World::update_zone() {
  const ActiveZone& z = settings_.active_zone;
  const int n = p_.size();
  if (!z.enabled()) {
    asleep_.clear();
    return;
  }
  if (static_cast<int>(sleepy_.size()) != n) {
    sleepy_.assign(static_cast<size_t>(n), 0);
    for (int i = 0; i < n; ++i)
      sleepy_[static_cast<size_t>(i)] =
          p_.body[i] < 0 && p_.motion[i] == Motion::free && partners_[static_cast<size_t>(i)].empty() &&
          std::find(z.materials.begin(), z.materials.end(), p_.material[i]) != z.materials.end();
  }
  const double v2 = z.wake_speed * z.wake_speed;
  // Sources, binned in cells of edge wake_distance + 2 r_max: a source within the wake distance of a
  // sphere lies in one of the 27 cells around it.
  std::vector<int> src;
  double rmax = 0.0;
  for (int i = 0; i < n; ++i) {
    rmax = std::max(rmax, p_.r[i]);
    const bool fast = p_.v[i].squaredNorm() > v2 || p_.r[i] * p_.r[i] * p_.w[i].squaredNorm() > v2;
    if (!sleepy_[static_cast<size_t>(i)] || fast) src.push_back(i);
  }
  std::vector<int> moving;
  for (int g = 0; g < static_cast<int>(geoms_.size()); ++g)
    if (geometry_moves(geoms_[static_cast<size_t>(g)])) moving.push_back(g);
  const double cell = z.wake_distance + 2.0 * rmax;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int i : src) {
    lo = lo.cwiseMin(p_.x[i]);
    hi = hi.cwiseMax(p_.x[i]);
  }
  int nx = 0, ny = 0, nz = 0;
  std::vector<int> start, items;
  if (!src.empty()) {
    nx = static_cast<int>(std::floor((hi.x() - lo.x()) / cell)) + 1;
    ny = static_cast<int>(std::floor((hi.y() - lo.y()) / cell)) + 1;
    nz = static_cast<int>(std::floor((hi.z() - lo.z()) / cell)) + 1;
    start.assign(static_cast<size_t>(nx) * ny * nz + 1, 0);
    std::vector<int> cell_of(src.size());
    for (size_t s = 0; s < src.size(); ++s) {
      const Vec3 c = (p_.x[src[s]] - lo) / cell;
      cell_of[s] = (std::min(static_cast<int>(c.z()), nz - 1) * ny + std::min(static_cast<int>(c.y()), ny - 1)) * nx +
                   std::min(static_cast<int>(c.x()), nx - 1);
      ++start[static_cast<size_t>(cell_of[s]) + 1];
    }
    for (size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
    items.resize(src.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t s = 0; s < src.size(); ++s) items[static_cast<size_t>(fill[static_cast<size_t>(cell_of[s])]++)] = src[s];
  }
  auto near_source = [&](int i) {
    const Vec3& x = p_.x[i];
    for (int g : moving)
      if (wall_gap(geoms_[static_cast<size_t>(g)], x).distance - p_.r[i] < z.wake_distance) return true;
    if (src.empty()) return false;
    const Vec3 c = (x - lo) / cell;
    const int cx = static_cast<int>(std::floor(c.x())), cy = static_cast<int>(std::floor(c.y())),
              cz = static_cast<int>(std::floor(c.z()));
    for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, nz - 1); ++iz)
      for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, ny - 1); ++iy)
        for (int ix = std::max(cx - 1, 0); ix <= std::min(cx + 1, nx - 1); ++ix) {
          const size_t cc = (static_cast<size_t>(iz) * ny + iy) * nx + ix;
          for (int m = start[cc]; m < start[cc + 1]; ++m) {
            const int s = items[static_cast<size_t>(m)];
            const double reach = z.wake_distance + p_.r[i] + p_.r[s];
            if ((x - p_.x[s]).squaredNorm() < reach * reach) return true;
          }
        }
    return false;
  };
  asleep_.assign(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    if (!sleepy_[u]) continue;
    const bool fast = p_.v[i].squaredNorm() > v2 || p_.r[i] * p_.r[i] * p_.w[i].squaredNorm() > v2;
    asleep_[u] = static_cast<unsigned char>(!fast && !near_source(i));
  }
}

int World::asleep_count() const {
  int c = 0;
  for (unsigned char a : asleep_) c += a;
  return c;
}

}  // namespace plantdem::dem
