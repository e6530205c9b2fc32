// The force pass, part 1: sphere-sphere contacts, one evaluation per listed pair, and the split of the
// pair list's rows among the threads; see world.hpp for the rationale of the scatter and the gather.
#include <omp.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "solver/contact/pair_force.hpp"
#include "solver/contact/rolling_cdt.hpp"
#include "solver/world.hpp"

namespace plantdem::dem {

void World::split_rows(int threads) {
  const int n = p_.size();
  split_threads_ = threads;
  // Subcycled, the pairs of two fast particles are the substeps' (fast_pair_forces): their slots stay
  // zero, so a gather that meets one adds nothing.
  std::vector<unsigned char> ff(static_cast<size_t>(pairs_.size()), 0);
  ff_pairs_.clear();
  if (substeps_ > 1 && fast_.size() == static_cast<size_t>(n))
    for (int i = 0; i < n; ++i)
      for (int k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k)
        if (fast_[static_cast<size_t>(i)] && fast_[static_cast<size_t>(pairs_.nbr[k])]) {
          ff[static_cast<size_t>(k)] = 1;
          ff_pairs_.push_back(k);
          slot_[static_cast<size_t>(k)] = PairSlot{Vec3::Zero(), Vec3::Zero()};
        }
  // With an active zone, or pairs left to the substeps, the pairs evaluated here are the live ones (an
  // end awake, not two fast ends), and the rows are split by their count: lstart_ plays the part of
  // pairs_.start.
  const bool zone = !asleep_.empty() || !ff_pairs_.empty();
  if (zone) {
    live_.clear();
    lstart_.assign(static_cast<size_t>(n) + 1, 0);
    const bool sleep = !asleep_.empty();
    for (int i = 0; i < n; ++i) {
      lstart_[static_cast<size_t>(i)] = static_cast<int>(live_.size());
      for (int k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k)
        if (!(sleep && asleep_[static_cast<size_t>(i)] && asleep_[static_cast<size_t>(pairs_.nbr[k])]) &&
            !ff[static_cast<size_t>(k)])
          live_.push_back(k);
    }
    lstart_[static_cast<size_t>(n)] = static_cast<int>(live_.size());
  } else {
    live_.clear();
    lstart_.clear();
  }
  // The rows the contact loop sums into, and the sleeping ends of live pairs (world.hpp, awake_). Every
  // row starts cleared here, and so does a sleeping sphere's force: the passes then clear only these.
  live_rows_.clear();
  border_.clear();
  if (zone) {
    std::vector<unsigned char> border(static_cast<size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
      const int a = lstart_[static_cast<size_t>(i)], b = lstart_[static_cast<size_t>(i) + 1];
      if (a < b) live_rows_.push_back(i);
      if (asleep_.empty()) continue;
      for (int m = a; m < b; ++m) {
        const int k = live_[static_cast<size_t>(m)];
        if (asleep_[static_cast<size_t>(pairs_.nbr[k])]) border[static_cast<size_t>(pairs_.nbr[k])] = 1;
      }
    }
    for (int i = 0; i < n; ++i)
      if (border[static_cast<size_t>(i)]) border_.push_back(i);
  }
  f_row_.assign(n, Vec3::Zero());
  t_row_.assign(n, Vec3::Zero());
  e_row_.assign(n, 0.0);
  for (int i = 0; i < static_cast<int>(asleep_.size()); ++i)
    if (asleep_[static_cast<size_t>(i)]) p_.f[i] = p_.t[i] = Vec3::Zero();
  const std::vector<int>& offsets = zone ? lstart_ : pairs_.start;
  split_.assign(threads + 1, n);
  split_[0] = 0;
  // Chunk c starts at the first row whose pairs begin at or after c / threads of all pairs. (Weighing
  // the pairs in contact ten times, or each row by the time its chunk took, balanced the threads' time
  // in this loop in the paper's pull but left the step's wall time as it was: bench/README.md.)
  const long total = offsets.empty() ? 0 : offsets.back();
  for (int c = 1; c < threads; ++c) {
    const long target = total * c / threads;
    split_[c] = static_cast<int>(std::lower_bound(offsets.begin(), offsets.end() - 1, target) - offsets.begin());
    split_[c] = std::max(split_[c], split_[c - 1]);
  }
  mixed_.assign(n, 0);
  std::vector<int> chunk(n, -1);
  for (int c = 0; c < threads; ++c)
    for (int i = split_[c]; i < split_[c + 1]; ++i)
      for (int m = offsets[i]; m < offsets[i + 1]; ++m) {
        const int k = zone ? live_[static_cast<size_t>(m)] : m;
        int& first = chunk[pairs_.nbr[k]];
        if (first < 0)
          first = c;
        else if (first != c)
          mixed_[pairs_.nbr[k]] = 1;
      }
  acc_f_.assign(n, Vec3::Zero());
  acc_t_.assign(n, Vec3::Zero());
  owner_ = std::vector<int>(pairs_.size());
  for (int i = 0; i < n; ++i)
    for (int k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) owner_[k] = i;
}

// Pairs screened per block of the contact loop: small enough that the block's particles are still in
// the first-level cache when the contact law runs on the pairs that touch.
constexpr int kTouchBlock = 128;

// Forced inline: an out-of-line call per touching pair costs about a tenth of the contact loop.
[[gnu::always_inline]] inline bool World::pair_law(int k, double dt, bool energy, int& bad, Vec3& fij, Vec3& ti,
                                                   Vec3& tj, double& e) {
  const auto& x = p_.x;
  const auto& v = p_.v;
  const auto& w = p_.w;
  const auto& r = p_.r;
  const auto& mc = p_.m_contact;
  const auto& mat = p_.material;
  const int i = owner_[k], j = pairs_.nbr[k];
  const double ri = r[i];
  const Vec3 d = x[i] - x[j];
  const double dist2 = d.squaredNorm();
  const double rsum = ri + r[j];
  ContactHistory& h = hist_[k];
  const double dist = std::sqrt(dist2);
  const Vec3 nrm = d * (1.0 / dist);
  const double overlap = rsum - dist;
  const PairParams& pp = table_.pair(mat[i], mat[j]);
  ContactGeometry g;
  g.overlap = overlap;
  // A contact unloaded at a rest overlap (ContactHistory::rest_overlap) acts beyond it; the rest falls to
  // the least overlap since, and survives the law clearing the history of a pair it finds apart.
  float rest = h.rest_overlap;
  if (rest > 0.0f) [[unlikely]] {
    rest = std::min(rest, static_cast<float>(std::max(overlap, 0.0)));
    g.overlap = overlap - rest;
  }
  // R* = ri rj / (ri + rj) and m* = mi mj / (mi + mj) with one division.
  const double msum = mc[i] + mc[j];
  const double q = 1.0 / (rsum * msum);
  g.r_eff = ri * r[j] * msum * q;
  g.m_eff = mc[i] * mc[j] * rsum * q;
  const double ai = ri - 0.5 * overlap, aj = r[j] - 0.5 * overlap;
  const Vec3 vrel = v[i] - v[j] - (ai * w[i] + aj * w[j]).cross(nrm);
  g.vn = vrel.dot(nrm);
  const Vec3 vt = vrel - g.vn * nrm;
  turn_into_plane(h.xi, nrm);
  ContactForce cf;
  const bool touching = contact_force(pp, g, vt, dt, h, cf);
  h.rest_overlap = rest;
  if (!touching) {
    active_[k] = 0;
    return false;
  }
  if (g.overlap > settings_.max_overlap_fraction * std::min(ri, r[j])) bad = std::min(bad, i);
  const Vec3 tq = -nrm.cross(cf.tangential);
  ti = ai * tq;
  tj = aj * tq;
  if (pp.mu_r > 0.0) rolling_cdt_pair(pp.mu_r, cf.normal.load, ri, r[j], w[i] - w[j], ti, tj);
  fij = cf.normal.force * nrm + cf.tangential;
  active_[k] = 1;
  if (energy) e = cf.normal.energy + (cf.normal.st > 0.0 ? 0.5 * cf.normal.st * h.xi.squaredNorm() : 0.0);
  return true;
}

[[gnu::always_inline]] inline void World::pair_contact(int k, double dt, int& bad) {
  Vec3 fij, ti, tj;
  double e = 0.0;
  if (!pair_law(k, dt, settings_.track_energy, bad, fij, ti, tj, e)) return;
  const int i = owner_[k], j = pairs_.nbr[k];
  f_row_[i] += fij;
  t_row_[i] += ti;
  if (mixed_[j]) {
    slot_[k] = PairSlot{fij, tj};
  } else {
    acc_f_[j] -= fij;
    acc_t_[j] += tj;
  }
  if (settings_.track_energy) e_row_[i] += e;
}

int World::pair_forces(double dt) {
  const auto& x = p_.x;
  const auto& r = p_.r;
  int bad = INT_MAX;
  // The pairs of row i are summed here, in pair order, for i's own side. j's side is scattered into
  // acc_f_[j] by the one thread whose chunk holds all of j's pairs, or (j mixed, at a chunk boundary)
  // written to the pair's slot for the gather (particle_totals). Both form j's side from zero in
  // ascending pair order, so the bits do not depend on the thread count.
  ensure_split();
  const int team = split_threads_;
#pragma omp parallel num_threads(team) reduction(min : bad) if (team > 1)
  for (int c = omp_get_thread_num(); c < team; c += omp_get_num_threads()) {
    // a. Without a branch, the pairs of the chunk that may touch: in contact now, or holding a contact
    //    (JKR holds one beyond touching). Whether a listed pair touches is close to a coin toss, so a
    //    branch here would be mispredicted about every other pair. active_ still holds the last pass's
    //    flag, which equals hist_[k].active for an unbonded pair; pairs apart keep their history.
    //    With an active zone the chunk's entries are those of live_ (pairs with an end awake).
    const bool zone = !lstart_.empty();
    const int* const live = live_.data();
    const std::vector<int>& offsets = zone ? lstart_ : pairs_.start;
    const int k0 = offsets[split_[c]], k1 = offsets[split_[c + 1]];
    unsigned char* const act = active_.data();
    const unsigned char* const bonded = bonded_.data();
    const int* const owner = owner_.data();
    const int* const nbr = pairs_.nbr.data();
    // The chunk's rows, cleared for its sums: with a zone only those with a live pair are ever summed
    // into (the others stay cleared from split_rows).
    const auto clear_row = [this](int i) {
      f_row_[i] = t_row_[i] = Vec3::Zero();
      e_row_[i] = 0.0;
    };
    if (zone) {
      const auto r0 = std::lower_bound(live_rows_.begin(), live_rows_.end(), split_[c]);
      const auto r1 = std::lower_bound(r0, live_rows_.end(), split_[c + 1]);
      for (auto it = r0; it != r1; ++it) clear_row(*it);
    } else {
      for (int i = split_[c]; i < split_[c + 1]; ++i) clear_row(i);
    }
    for (int kb = k0; kb < k1; kb += kTouchBlock) {
      const int ke = std::min(k1, kb + kTouchBlock);
      int touch[kTouchBlock];
      int nt = 0;
      for (int e = kb; e < ke; ++e) {
        const int k = zone ? live[e] : e;
        const int i = owner[k], j = nbr[k];
        const double rsum = r[i] + r[j];
        // Not "d2 < rsum^2": a NaN distance goes on to the contact law, whose force the blow-up check sees.
        const unsigned char may = static_cast<unsigned char>(
            (static_cast<unsigned>(!((x[i] - x[j]).squaredNorm() >= rsum * rsum)) | act[k]) &
            (bonded[k] ^ 1u));
        act[k] = static_cast<unsigned char>(act[k] & may);
        touch[nt] = k;
        nt += may;
      }
      // b. The contact law on those, in pair order: i's side summed into its row, j's side scattered or
      //    stored in the slot.
      for (int m = 0; m < nt; ++m) pair_contact(touch[m], dt, bad);
    }
  }
  return bad;
}

void World::ensure_split() {
  const int team = p_.size() > kParallelMin ? threads() : 1;
  if (split_threads_ != team) split_rows(team);
}

int World::fast_pair_forces(double ds, bool energy_now) {
  ensure_split();
  const auto& x = p_.x;
  const auto& r = p_.r;
  const bool energy = settings_.track_energy && energy_now;
  int bad = INT_MAX;
  for (int i : fast_list_) ffc_f_[static_cast<size_t>(i)] = ffc_t_[static_cast<size_t>(i)] = Vec3::Zero();
  if (energy) e_ff_ = 0.0;
  // In pair order, on one thread: the sums are the same at any thread count. The screen is the contact
  // loop's: touching now, or holding a contact, and not bonded.
  for (int k : ff_pairs_) {
    const int i = owner_[k], j = pairs_.nbr[k];
    const double rsum = r[i] + r[j];
    const bool may = (!((x[i] - x[j]).squaredNorm() >= rsum * rsum) || active_[k]) && !bonded_[k];
    if (!may) {
      active_[k] = 0;
      continue;
    }
    Vec3 fij, ti, tj;
    double e = 0.0;
    if (!pair_law(k, ds, energy, bad, fij, ti, tj, e)) continue;
    ffc_f_[static_cast<size_t>(i)] += fij;
    ffc_t_[static_cast<size_t>(i)] += ti;
    ffc_f_[static_cast<size_t>(j)] -= fij;
    ffc_t_[static_cast<size_t>(j)] += tj;
    if (energy) e_ff_ += e;
  }
  return bad;
}

}  // namespace plantdem::dem
