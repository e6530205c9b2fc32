// Bonds: their formation, the critical bond step, and the force pass's part 2 (bond loads and
// breakage); see world.hpp for the rationale.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "solver/timestep.hpp"
#include "solver/world.hpp"
#include "support/format.hpp"

namespace plantdem::dem {

using support::format_number;
using support::num;

/// One intact bond between i < j with the pair's parameters; its radius defaults to the smaller
/// contact radius.
void World::append_bond(int i, int j, const PairParams& pp) {
  bond_i_.push_back(i);
  bond_j_.push_back(j);
  bond_sec_.push_back(bond_section(pp.bond.radius.value_or(std::min(p_.rc[i], p_.rc[j]))));
  bond_par_.push_back(pp.bond);
  bond_load_.push_back({});
  bond_broken_.push_back(0);
  partners_[i].push_back(j);
  partners_[j].push_back(i);
}

int World::form_bonds() {
  const int n = p_.size();
  PairList cand;
  build_half_list(p_.x, p_.rc, p_.body, 0.0, cand, threads());
  int formed = 0;
  for (int i = 0; i < n; ++i)
    for (int k = cand.start[i]; k < cand.start[i + 1]; ++k) {
      const int j = cand.nbr[k];
      const PairParams& pp = table_.pair(p_.material[i], p_.material[j]);
      if (!pp.bondable) continue;
      if (std::find(partners_[i].begin(), partners_[i].end(), j) != partners_[i].end()) continue;
      append_bond(i, j, pp);
      // Formed between touching spheres (BondStart::in_contact): beside the bond their contact goes on;
      // without a contact beside bonds, it stops here.
      const int slot = pairs_.find(i, j);
      if (slot >= 0 && settings_.bonded_contact == BondedContact::none) {
        bonded_[slot] = 1;
        hist_[slot] = ContactHistory{};
      }
      ++formed;
    }
  bonds_formed_ = true;
  sleepy_.clear();  // a newly bonded sphere may no longer sleep (world_zone.cpp): decided again
  update_bond_step();
  if (initialized_ && settings_.subcycle_bonds) {
    set_substeps();
    mark_fast();  // new bonds start unloaded: no bond load is lost
  }
  if (initialized_) check_bond_step("simulation.bond_formation_time");
  return formed;
}

World::BondEndInfo World::bond_end(int i) const {
  BondEndInfo e;
  const int b = p_.body[i];
  if (b >= 0) {
    const Mat3 rot = b_.q[b].toRotationMatrix();
    e.end.inv_mass = 1.0 / b_.m[b];
    e.end.inv_inertia = rot * b_.inertia[b].cwiseInverse().asDiagonal() * rot.transpose();
    e.end.center = b_.x[b];
    e.node = p_.size() + b;
  } else {
    e.end.inv_mass = p_.inv_m[i];
    e.end.inv_inertia = p_.inv_i[i] * Mat3::Identity();
    e.end.center = p_.x[i];
    e.node = i;
  }
  e.moves = e.end.inv_mass > 0.0;
  return e;
}

void World::update_bond_step() {
  // Per moving body (a free sphere or a clump), the sum of mu_e + sqrt(mu_a mu_b) over its intact bonds.
  // The same bonds as links of the moving bodies, for the network estimate (solver/timestep.hpp).
  const int nodes = p_.size() + b_.size();
  std::vector<double> sum(static_cast<size_t>(nodes), 0.0), top(static_cast<size_t>(nodes), 0.0);
  std::vector<int> top_bond(static_cast<size_t>(nodes), -1), top_particle(static_cast<size_t>(nodes), -1);
  std::vector<int> compact(static_cast<size_t>(nodes), -1);
  std::vector<BondEnd> ends;
  std::vector<BondLink> links;
  const auto node_of = [&](const BondEndInfo& e) {
    if (!e.moves) return -1;
    int& c = compact[static_cast<size_t>(e.node)];
    if (c < 0) {
      c = static_cast<int>(ends.size());
      ends.push_back(e.end);
    }
    return c;
  };
  for (size_t b = 0; b < bond_i_.size(); ++b) {
    if (bond_broken_[b]) continue;
    const int i = bond_i_[b], j = bond_j_[b];
    const BondEndInfo a = bond_end(i), c = bond_end(j);
    if (a.node == c.node || (!a.moves && !c.moves)) continue;  // inside one rigid body, or nothing moves
    const Vec3 d = p_.x[i] - p_.x[j];
    const double len = d.norm();
    if (!(len > 0.0)) continue;
    const Vec3 nrm = d / len;
    const Vec3 contact = p_.x[i] - (len * p_.r[i] / (p_.r[i] + p_.r[j])) * nrm;
    const double mu_a =
        a.moves ? bond_end_omega_squared(bond_par_[b], bond_sec_[b], nrm, contact, a.end) : 0.0;
    const double mu_c =
        c.moves ? bond_end_omega_squared(bond_par_[b], bond_sec_[b], nrm, contact, c.end) : 0.0;
    links.push_back(bond_link(bond_par_[b], bond_sec_[b], nrm, contact, node_of(a), a.end.center, node_of(c),
                              c.end.center));
    const double shared = std::sqrt(mu_a * mu_c);
    for (const auto& [e, own, mu] : {std::tuple{a, i, mu_a}, std::tuple{c, j, mu_c}}) {
      if (!e.moves) continue;
      const auto k = static_cast<size_t>(e.node);
      const double w2 = mu + shared;
      sum[k] += w2;
      if (w2 > top[k]) {
        top[k] = w2;
        top_bond[k] = static_cast<int>(b);
        top_particle[k] = own;
      }
    }
  }
  // The body with the largest bound names the stiffest bond; the step is the network's.
  double bound = 0.0;
  bond_step_ = 1e300;
  bond_step_bond_ = bond_step_particle_ = -1;
  for (int k = 0; k < nodes; ++k) {
    if (sum[static_cast<size_t>(k)] > bound) {
      bound = sum[static_cast<size_t>(k)];
      bond_step_bond_ = top_bond[static_cast<size_t>(k)];
      bond_step_particle_ = top_particle[static_cast<size_t>(k)];
    }
  }
  if (bound > 0.0)
    bond_step_ =
        verlet_critical_step(std::min(bound, (1.0 + kNetworkMargin) * network_omega_squared(links, ends)));
}

void World::check_bond_step(const std::string& where) const {
  if (dt_ / substeps_ <= bond_step_ || settings_.force_time_step) return;
  const int b = bond_step_bond_, i = bond_step_particle_;
  const int other = bond_i_[static_cast<size_t>(b)] == i ? bond_j_[static_cast<size_t>(b)]
                                                         : bond_i_[static_cast<size_t>(b)];
  throw InputError(
      where,
      "time step " + num(dt_) + " s is above the critical bond step " + num(bond_step_) + " s of " +
          describe(i) + ", whose stiffest bond is bonds[" + std::to_string(b) + "] to " + describe(other) +
          " (bond radius " + format_number("%.3g", bond_sec_[static_cast<size_t>(b)].radius * 1e3) +
          " mm, S_n " + format_number("%.3g", bond_par_[static_cast<size_t>(b)].normal_stiffness) +
          " N/m^3): it would blow up",
      "use a step below " + format_number("%.3g", bond_step_) +
          " s (or leave time_step unset: " + format_number("%.0f", settings_.bond_step_fraction * 100.0) +
          " % of it is chosen), soften the bond, or set "
          "force_time_step = true");
}

void World::bond_forces(double dt, bool energy_now) {
  const int n = p_.size();
  const bool energy = settings_.track_energy && energy_now;
  const auto& x = p_.x;
  const auto& v = p_.v;
  const auto& w = p_.w;
  const auto& r = p_.r;
  // One evaluation per bond.
  const int nb = static_cast<int>(bond_i_.size());
  if (bf_.size() != static_cast<size_t>(nb)) {
    bf_.assign(nb, Vec3::Zero());
    bti_.assign(nb, Vec3::Zero());
    btj_.assign(nb, Vec3::Zero());
    e_bond_.assign(nb, 0.0);
  }
  // Particle i's share r_i / (r_i + r_j) of the bond's length, from i's centre to the contact point:
  // fixed with the radii, so divided once, not per step.
  if (bond_share_.size() != static_cast<size_t>(nb)) {
    bond_share_.resize(nb);
    for (int b = 0; b < nb; ++b) bond_share_[b] = r[bond_i_[b]] / (r[bond_i_[b]] + r[bond_j_[b]]);
  }
#pragma omp parallel for schedule(static) num_threads(threads()) if (nb > kParallelMin)
  for (int b = 0; b < nb; ++b) {
    if (bond_broken_[b]) continue;
    const int i = bond_i_[b], j = bond_j_[b];
    const Vec3 d = x[i] - x[j];
    const double len = d.norm();
    const Vec3 nrm = d * (1.0 / len);
    const double ai = len * bond_share_[b], aj = len - ai;
    const Vec3 vrel = v[i] - v[j] - (ai * w[i] + aj * w[j]).cross(nrm);
    BondLoad& l = bond_load_[b];
    parallel_bond_increment(bond_par_[b], bond_sec_[b], nrm, vrel, w[i] - w[j], dt, l);
    if (bond_breaks(bond_par_[b], bond_sec_[b], l)) {
      bond_broken_[b] = 2;  // broken this step; bookkeeping below
      bf_[b] = bti_[b] = btj_[b] = Vec3::Zero();
      e_bond_[b] = 0.0;
      continue;
    }
    const Vec3 force = l.fn * nrm + l.ft;
    const Vec3 moment = l.mn * nrm + l.mt;
    const Vec3 tq = -nrm.cross(force);
    bf_[b] = force;
    bti_[b] = ai * tq + moment;
    btj_[b] = aj * tq - moment;
    if (energy) e_bond_[b] = bond_energy(bond_par_[b], bond_sec_[b], l);
  }
  for (int b = 0; b < nb; ++b)
    if (bond_broken_[b] == 2) {
      bond_broken_[b] = 1;
      const int i = bond_i_[b], j = bond_j_[b];
      partners_[i].erase(std::find(partners_[i].begin(), partners_[i].end(), j));
      partners_[j].erase(std::find(partners_[j].begin(), partners_[j].end(), i));
      const int slot = pairs_.find(i, j);
      if (slot >= 0) bonded_[slot] = 0;  // BondedContact::none: the contact law takes over from the next step
    }
  // The bonds of each particle, for the per-particle sums (built again when the bonds change).
  if (static_cast<int>(pbond_start_.size()) != n + 1 || static_cast<int>(pbond_.size()) != 2 * nb) {
    pbond_start_.assign(n + 1, 0);
    for (int b = 0; b < nb; ++b) {
      ++pbond_start_[bond_i_[b] + 1];
      ++pbond_start_[bond_j_[b] + 1];
    }
    for (int i = 0; i < n; ++i) pbond_start_[i + 1] += pbond_start_[i];
    pbond_.resize(2 * nb);
    std::vector<int> fill(pbond_start_.begin(), pbond_start_.end() - 1);
    for (int b = 0; b < nb; ++b) {
      pbond_[fill[bond_i_[b]]++] = b;
      pbond_[fill[bond_j_[b]]++] = b;
    }
  }
}

}  // namespace plantdem::dem
