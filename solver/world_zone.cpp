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

#include "solver/neighbor.hpp"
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
    awake_.clear();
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
  std::vector<unsigned char> fast(static_cast<size_t>(n), 0);
  std::vector<int> src;      // sources: spheres that may not sleep, and fast ones
  std::vector<Vec3> src_x;
  double rmax = 0.0;
  for (int i = 0; i < n; ++i) {
    rmax = std::max(rmax, p_.r[i]);
    fast[static_cast<size_t>(i)] = p_.v[i].squaredNorm() > v2 || p_.r[i] * p_.r[i] * p_.w[i].squaredNorm() > v2;
    if (!sleepy_[static_cast<size_t>(i)] || fast[static_cast<size_t>(i)]) {
      src.push_back(i);
      src_x.push_back(p_.x[i]);
    }
  }
  std::vector<int> moving;
  for (int g = 0; g < static_cast<int>(geoms_.size()); ++g)
    if (geometry_moves(geoms_[static_cast<size_t>(g)])) moving.push_back(g);
  // Sources binned in cells of edge >= wake_distance + 2 r_max: a source within the wake distance of a
  // sphere lies in one of the 27 cells around it, on the grid or off it.
  CellGrid grid;
  if (!src.empty()) build_grid(src_x, z.wake_distance + 2.0 * rmax, grid);
  auto near_source = [&](int i) {
    const Vec3& x = p_.x[i];
    for (int g : moving)
      if (wall_gap(geoms_[static_cast<size_t>(g)], x).distance - p_.r[i] < z.wake_distance) return true;
    if (src.empty()) return false;
    return for_near(grid, x, [&](int k) {
      const int s = src[static_cast<size_t>(k)];
      const double reach = z.wake_distance + p_.r[i] + p_.r[s];
      return (x - p_.x[s]).squaredNorm() < reach * reach;
    });
  };
  asleep_.assign(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    if (sleepy_[u]) asleep_[u] = static_cast<unsigned char>(!fast[u] && !near_source(i));
  }
  index_awake();
}

void World::index_awake() {
  awake_.clear();
  for (int i = 0; i < static_cast<int>(asleep_.size()); ++i)
    if (!asleep_[static_cast<size_t>(i)]) awake_.push_back(i);
}

int World::asleep_count() const {
  int c = 0;
  for (unsigned char a : asleep_) c += a;
  return c;
}

}  // namespace plantdem::dem
