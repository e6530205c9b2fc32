// Multiple time stepping for bonded bodies (WorldSettings::subcycle_bonds).
//
// Rule (the impulse form of r-RESPA: Tuckerman, Berne & Martyna 1992). The forces split in two: fast,
// the bonds (their stiffest mode sets a step of a few microseconds), the wall and plate contacts of the
// particles they join (a plate clamping a bonded stem loads it as stiffly as its bonds) and the contacts
// between two of those particles (a bundle of petioles squeezed by the plates presses on itself as
// hard); slow, everything else (the other sphere contacts, gravity, loads; their step is the contacts'
// Rayleigh step). Each
// step dt is
//   slow half kick (dt / 2) of everything;
//   n substeps of dt / n, for the particles and clumps the bonds join only, with the geometries moving
//   by a substep each: a half kick by their fast loads, a drift, the fast loads again, a half kick;
//   the drift of everything else by dt;
//   the slow forces at the new positions, and the slow half kick.
// n is the smallest count that keeps dt / n within bond_step_fraction of the critical bond step. Each
// half of the splitting is a symplectic Verlet step, so the scheme is time-reversible and symplectic; its
// error is that of Verlet at dt for the slow forces and at dt / n for the bonds.
//
// What it gives up: the contacts of a bonded body are felt once per step, as impulses. When the step
// approaches half a period of a bond mode that the contacts drive, the impulses can pump it (MTS
// resonance); the contacts' Rayleigh step is far from it here, and tests/validation/test_subcycle.cpp
// measures the result against a run without substeps. Particle forces (Particles::f) hold the slow
// forces only; the fast loads are kept apart.
//
// What a geometry senses: the slow kicks, once per step, drive the fast bodies at the step's frequency,
// so a fast contact's force at the end of the step is a sample at one phase of that response and can be
// far from its mean (a petiole hanging from the plates read twice its weight so). The geometry counts
// the mean of its fast contacts' forces over the substeps instead: the impulse they gave it, over dt.
#include <algorithm>
#include <climits>
#include <cmath>

#include "solver/world.hpp"

namespace plantdem::dem {

void World::mark_fast() {
  const int n = p_.size();
  fast_.assign(static_cast<size_t>(n), 0);
  fast_body_.assign(static_cast<size_t>(b_.size()), 0);
  for (size_t k = 0; k < bond_i_.size(); ++k)
    for (int i : {bond_i_[k], bond_j_[k]}) {
      fast_[static_cast<size_t>(i)] = 1;
      if (p_.body[i] >= 0) fast_body_[static_cast<size_t>(p_.body[i])] = 1;
    }
  // Every member of a bonded clump moves with it.
  for (int i = 0; i < n; ++i)
    if (p_.body[i] >= 0 && fast_body_[static_cast<size_t>(p_.body[i])]) fast_[static_cast<size_t>(i)] = 1;
  fast_list_.clear();
  for (int i = 0; i < n; ++i)
    if (fast_[static_cast<size_t>(i)]) fast_list_.push_back(i);
  if (fast_sensor_f_.size() != geoms_.size()) {  // kept when bonds form during a step
    fast_sensor_f_.assign(geoms_.size(), Vec3::Zero());
    fast_sensor_t_.assign(geoms_.size(), Vec3::Zero());
  }
  ffc_f_.assign(static_cast<size_t>(n), Vec3::Zero());
  ffc_t_.assign(static_cast<size_t>(n), Vec3::Zero());
  split_threads_ = 0;  // the pairs of two fast particles follow fast_
  fb_.assign(static_cast<size_t>(n), Vec3::Zero());
  tb_.assign(static_cast<size_t>(n), Vec3::Zero());
  bfb_.assign(static_cast<size_t>(b_.size()), Vec3::Zero());
  btb_.assign(static_cast<size_t>(b_.size()), Vec3::Zero());
}

void World::add_fast_sensor(double weight) {
  for (int i : fast_list_)
    for (int k = wstart_[i]; k < wstart_[i + 1]; ++k)
      if (wactive_[k]) {
        const size_t g = static_cast<size_t>(wgeom_[k]);
        fast_sensor_f_[g] -= weight * wforce_[k];
        fast_sensor_t_[g] -= weight * ((wpoint_[k] - geoms_[g].position).cross(wforce_[k]) + wroll_[k]);
      }
}

void World::kick_fast(double h) {
  const int nf = static_cast<int>(fast_list_.size());
#pragma omp parallel for schedule(static) num_threads(threads()) if (nf > kParallelMin)
  for (int q = 0; q < nf; ++q) {
    const int i = fast_list_[static_cast<size_t>(q)];
    if (p_.body[i] >= 0 || p_.motion[i] != Motion::free) continue;
    p_.v[i] += (h * p_.inv_m[i]) * fb_[static_cast<size_t>(i)];
    p_.w[i] += (h * p_.inv_i[i]) * tb_[static_cast<size_t>(i)];
  }
  for (int b = 0; b < b_.size(); ++b) {
    if (!fast_body_[static_cast<size_t>(b)]) continue;
    b_.v[b] += (h / b_.m[b]) * bfb_[static_cast<size_t>(b)];
    b_.l[b] += h * btb_[static_cast<size_t>(b)];
  }
}

void World::drift_fast(double dt) {
  const int nf = static_cast<int>(fast_list_.size());
#pragma omp parallel for schedule(static) num_threads(threads()) if (nf > kParallelMin)
  for (int q = 0; q < nf; ++q) {
    const int i = fast_list_[static_cast<size_t>(q)];
    if (p_.body[i] < 0) p_.x[i] += dt * p_.v[i];
  }
  for (int b = 0; b < b_.size(); ++b)
    if (fast_body_[static_cast<size_t>(b)]) {
      drift_body(b_, b, dt);
      place_members(b_, b, true, p_);
    }
}

void World::drift_slow() {
  const int n = p_.size();
  const double dt = dt_;
  const int m = visited_count();
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int q = 0; q < m; ++q) {
    const int i = visited(q);
    if (!fast_[static_cast<size_t>(i)] && p_.body[i] < 0) p_.x[i] += dt * p_.v[i];
  }
  for (int b = 0; b < b_.size(); ++b)
    if (!fast_body_[static_cast<size_t>(b)]) drift_body(b_, b, dt);
  update_members(true);
}

void World::step_subcycled() {
  const double h = 0.5 * dt_;
  kick(h);
  update_members(false);
  const double ds = dt_ / substeps_;
  int bad = INT_MAX;
  fast_sensor_f_.assign(geoms_.size(), Vec3::Zero());
  fast_sensor_t_.assign(geoms_.size(), Vec3::Zero());
  for (int s = 0; s < substeps_; ++s) {
    move_geometries(ds);
    kick_fast(0.5 * ds);
    drift_fast(ds);
    bond_forces(ds, s + 1 == substeps_);  // the energy once per step, at its end
    bad = std::min(bad, fast_pair_forces(ds, s + 1 == substeps_));
    bad = std::min(bad, fast_totals(ds));
    add_fast_sensor(1.0 / substeps_);
    kick_fast(0.5 * ds);
  }
  drift_slow();
  finish_step();
  if (bad != INT_MAX) {
    bad_particle_ = bad;
    check_blow_up();
  }
}

}  // namespace plantdem::dem
