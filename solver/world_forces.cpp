// The force pass: its order, and its parts 3-5 (per-particle totals with the walls and meshes, clumps,
// the geometries' sensors); parts 1 and 2 are in world_pairs.cpp and world_bonds.cpp. See world.hpp
// for why every sum runs in an order that does not depend on the threads.
#include <omp.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "solver/contact/pair_force.hpp"
#include "solver/contact/rolling_cdt.hpp"
#include "solver/world.hpp"

namespace plantdem::dem {

void World::compute_forces(double dt) {
  int bad = pair_forces(dt);
  if (substeps_ == 1) bond_forces(dt);  // subcycled: the substeps evaluate the bonds (world_subcycle.cpp)
  bad = std::min(bad, particle_totals(dt));
  clump_forces();
  sensor_forces();
  if (bad != INT_MAX) {
    bad_particle_ = bad;
    check_blow_up();
  }
}

// The per-particle steps are forced inline: the gather runs them once per particle.
[[gnu::always_inline]] inline void World::pair_sides(int i, Vec3& f, Vec3& t) {
  // j's side (the pairs in which i is j), from zero in pair order: scattered, or read from the slots.
  Vec3 fj = acc_f_[i], tj = acc_t_[i];
  acc_f_[i] = acc_t_[i] = Vec3::Zero();
  if (mixed_[i])
    for (int m = pairs_.tstart[i]; m < pairs_.tstart[i + 1]; ++m) {
      const int k = pairs_.tpair[m];
      if (active_[k]) {
        fj -= slot_[k].f;
        tj += slot_[k].tj;
      }
    }
  // Plus the row (pairs as i), summed in pair order by the contact loop.
  f = f_row_[i] + fj;
  t = t_row_[i] + tj;
}

[[gnu::always_inline]] inline double World::wall_contacts(int i, double dt, Vec3& f, Vec3& t, int& bad) {
  const auto& x = p_.x;
  const auto& v = p_.v;
  const auto& w = p_.w;
  const auto& r = p_.r;
  double e_w = 0.0;
  for (int k = wstart_[i]; k < wstart_[i + 1]; ++k) {
    const Geometry& geo = geoms_[wgeom_[k]];
    ContactHistory& h = whist_[k];
    const WallGap gap = wall_gap(geo, x[i]);
    const double overlap = r[i] - gap.distance;
    if (overlap <= 0.0 && !h.active) {
      wactive_[k] = 0;
      continue;
    }
    const Vec3& nrm = gap.normal;
    const double arm = std::max(gap.distance, 0.0);
    const Vec3 vrel = v[i] - geo.velocity - arm * w[i].cross(nrm);
    ContactGeometry g;
    g.overlap = overlap;
    g.r_eff = r[i];
    g.m_eff = p_.m_contact[i];
    g.vn = vrel.dot(nrm);
    const Vec3 vt = vrel - g.vn * nrm;
    turn_into_plane(h.xi, nrm);
    const PairParams& pp = table_.pair(p_.material[i], geo.def.material);
    ContactForce cf;
    if (!contact_force(pp, g, vt, dt, h, cf)) {
      wactive_[k] = 0;
      continue;
    }
    if (overlap > settings_.max_overlap_fraction * r[i]) bad = std::min(bad, i);
    const Vec3 fc = cf.normal.force * nrm + cf.tangential;
    const Vec3 roll = pp.mu_r > 0.0 ? rolling_cdt_torque(pp.mu_r, cf.normal.load, r[i], w[i]) : Vec3::Zero();
    f += fc;
    t += -arm * nrm.cross(cf.tangential) + roll;
    wactive_[k] = 1;
    wforce_[k] = fc;
    wpoint_[k] = x[i] - arm * nrm;
    wroll_[k] = roll;
    if (settings_.track_energy)
      e_w += cf.normal.energy + (cf.normal.st > 0.0 ? 0.5 * cf.normal.st * h.xi.squaredNorm() : 0.0);
  }
  return e_w;
}

[[gnu::always_inline]] inline void World::bond_loads(int i, Vec3& f, Vec3& t) const {
  for (int m = pbond_start_[i]; m < pbond_start_[i + 1]; ++m) {
    const int b = pbond_[m];
    if (bond_broken_[b]) continue;
    if (bond_i_[b] == i) {
      f += bf_[b];
      t += bti_[b];
    } else {
      f -= bf_[b];
      t += btj_[b];
    }
  }
}

int World::particle_totals(double dt) {
  const int n = p_.size();
  const double damp = settings_.global_damping;
  const int subcycled = substeps_ > 1 ? 1 : 0;  // the bond loads are kept apart (fast_totals)
  int bad = INT_MAX;
  // A sleeping sphere has no force (it is not integrated, world_zone.cpp): cleared in split_rows, and
  // of its sums only those its awake neighbours scattered into it are cleared here.
  for (const int i : border_) acc_f_[i] = acc_t_[i] = Vec3::Zero();
  const int m = visited_count();
#pragma omp parallel for schedule(static) num_threads(threads()) reduction(min : bad) if (n > kParallelMin)
  for (int q = 0; q < m; ++q) {
    const int i = visited(q);
    Vec3 f, t;
    pair_sides(i, f, t);
    // Subcycled, a bonded particle's bonds and walls are its fast loads (fast_totals).
    const bool fast = subcycled && fast_[static_cast<size_t>(i)];
    if (!fast) e_wall_[i] = wall_contacts(i, dt, f, t, bad);
    if (subcycled == 0) bond_loads(i, f, t);
    f += p_.f_ext[i];
    if (p_.body[i] < 0) {
      f += p_.m[i] * gravity_;
      if (damp > 0.0 && p_.motion[i] == Motion::free) {
        f -= damp * p_.m[i] * p_.v[i];
        t -= damp * (0.4 * p_.m[i] * p_.r[i] * p_.r[i]) * p_.w[i];
      }
    }
    if (!std::isfinite(f.squaredNorm()) || !std::isfinite(t.squaredNorm())) bad = std::min(bad, i);
    p_.f[i] = f;
    p_.t[i] = t;
  }
  return bad;
}

int World::fast_totals(double ds) {
  const int nf = static_cast<int>(fast_list_.size());
  int bad = INT_MAX;
#pragma omp parallel for schedule(static) num_threads(threads()) reduction(min : bad) if (nf > kParallelMin)
  for (int q = 0; q < nf; ++q) {
    const int i = fast_list_[static_cast<size_t>(q)];
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    e_wall_[i] = wall_contacts(i, ds, f, t, bad);
    bond_loads(i, f, t);
    f += ffc_f_[static_cast<size_t>(i)];
    t += ffc_t_[static_cast<size_t>(i)];
    fb_[static_cast<size_t>(i)] = f;
    tb_[static_cast<size_t>(i)] = t;
  }
  for (int b = 0; b < b_.size(); ++b) {
    if (!fast_body_[static_cast<size_t>(b)]) continue;
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (int k = b_.member_start[b]; k < b_.member_start[b + 1]; ++k) {
      const int i = b_.members[k];
      f += fb_[static_cast<size_t>(i)];
      t += (p_.x[i] - b_.x[b]).cross(fb_[static_cast<size_t>(i)]) + tb_[static_cast<size_t>(i)];
    }
    bfb_[static_cast<size_t>(b)] = f;
    btb_[static_cast<size_t>(b)] = t;
  }
  return bad;
}

void World::clump_forces() {
  const double damp = settings_.global_damping;
  const int nbody = b_.size();
#pragma omp parallel for schedule(static) num_threads(threads()) if (nbody > kParallelMin)
  for (int b = 0; b < nbody; ++b) {
    Vec3 f = b_.m[b] * gravity_, t = Vec3::Zero();
    for (int k = b_.member_start[b]; k < b_.member_start[b + 1]; ++k) {
      const int i = b_.members[k];
      f += p_.f[i];
      t += (p_.x[i] - b_.x[b]).cross(p_.f[i]) + p_.t[i];
    }
    if (damp > 0.0) {
      f -= damp * b_.m[b] * b_.v[b];
      t -= damp * b_.l[b];
    }
    b_.f[b] = f;
    b_.t[b] = t;
  }
}

void World::sensor_forces() {
  // Summed in wall-candidate order, which is particle order: the same at any thread count.
  for (Geometry& g : geoms_) {
    g.force = Vec3::Zero();
    g.torque = Vec3::Zero();
  }
  const bool split = substeps_ > 1;
  const int n = p_.size();
  for (int i = 0; i < n; ++i) {
    if (split && fast_[static_cast<size_t>(i)]) continue;  // counted over the substeps
    for (int k = wstart_[i]; k < wstart_[i + 1]; ++k)
      if (wactive_[k]) {
        Geometry& g = geoms_[wgeom_[k]];
        g.force -= wforce_[k];
        g.torque -= (wpoint_[k] - g.position).cross(wforce_[k]) + wroll_[k];
      }
  }
  if (split)
    for (size_t g = 0; g < geoms_.size(); ++g) {
      geoms_[g].force += fast_sensor_f_[g];
      geoms_[g].torque += fast_sensor_t_[g];
    }
  for (size_t g = 0; g < geom_load_.size(); ++g) geoms_[g].force += geom_load_[g];
}

}  // namespace plantdem::dem
