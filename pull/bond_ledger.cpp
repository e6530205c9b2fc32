// The bond ledger; see bond_ledger.hpp for why it exists and how it stays faithful to the engine.
#include "pull/bond_ledger.hpp"

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>

#include "solver/contact/parallel_bond.hpp"
#include "solver/error.hpp"

namespace plantdem::pull {

using dem::Vec3;

int BondLedger::add_kind(const std::string& name) {
  names_.push_back(name);
  return static_cast<int>(names_.size()) - 1;
}

void BondLedger::add(int i, int j, int kind) {
  // The engine stores each bond as (min, max): the normal points from the larger index to the smaller.
  bi_.push_back(std::min(i, j));
  bj_.push_back(std::max(i, j));
  kind_.push_back(kind);
}

void BondLedger::attach(const dem::World& w) {
  const dem::Particles& p = w.particles();
  const dem::Bodies& b = w.bodies();
  const int n = p.size();
  sec_.clear();
  par_.clear();
  for (size_t k = 0; k < bi_.size(); ++k) {
    const dem::PairParams& pp = w.interactions().pair(p.material[bi_[k]], p.material[bj_[k]]);
    sec_.push_back(dem::bond_section(pp.bond.radius.value_or(std::min(p.rc[bi_[k]], p.rc[bj_[k]]))));
    par_.push_back(pp.bond);
  }
  load_.assign(bi_.size(), {});
  broken_.assign(bi_.size(), 0);
  member_body_.assign(n, -1);
  member_slot_.assign(n, -1);
  for (int body = 0; body < b.size(); ++body)
    for (int k = b.member_start[body]; k < b.member_start[body + 1]; ++k) {
      member_body_[b.members[k]] = body;
      member_slot_[b.members[k]] = k;
    }
  std::vector<unsigned char> seen(n, 0), seen_body(b.size(), 0);
  free_.clear();
  bodies_.clear();
  for (size_t k = 0; k < bi_.size(); ++k)
    for (int i : {bi_[k], bj_[k]}) {
      if (seen[i]) continue;
      seen[i] = 1;
      if (member_body_[i] < 0) free_.push_back(i);
      else if (!seen_body[member_body_[i]]) {
        seen_body[member_body_[i]] = 1;
        bodies_.push_back(member_body_[i]);
      }
    }
  v0_.assign(n, Vec3::Zero());
  w0_ = f0_ = t0_ = v0_;
  vh_ = wh_ = v0_;
  bv0_.assign(b.size(), Vec3::Zero());
  bl0_ = bf0_ = bt0_ = bv0_;
  update(w, false);  // initialize()'s force pass: the state as created, not kicked
}

void BondLedger::before_step(const dem::World& w) {
  const dem::Particles& p = w.particles();
  const dem::Bodies& b = w.bodies();
  for (int i : free_) {
    v0_[i] = p.v[i];
    w0_[i] = p.w[i];
    f0_[i] = p.f[i];
    t0_[i] = p.t[i];
  }
  for (int body : bodies_) {
    bv0_[body] = b.v[body];
    bl0_[body] = b.l[body];
    bf0_[body] = b.f[body];
    bt0_[body] = b.t[body];
  }
}

void BondLedger::after_step(const dem::World& w) {
  update(w, true);
  if (consistent_ && broken_total() != w.bond_counts().broken) {
    consistent_ = false;
    mismatch_time_ = w.time();
  }
}

void BondLedger::update(const dem::World& w, bool from_snapshot) {
  const dem::Particles& p = w.particles();
  const dem::Bodies& b = w.bodies();
  const double dt = w.dt();
  const double h = 0.5 * dt;
  // Velocities of the engine's force pass: after the first half kick (World::kick, update_members).
  for (int i : free_) {
    if (!from_snapshot) {
      vh_[i] = p.v[i];
      wh_[i] = p.w[i];
    } else if (p.motion[i] == dem::Motion::free) {
      vh_[i] = v0_[i] + (h * p.inv_m[i]) * f0_[i];
      wh_[i] = w0_[i] + (h * p.inv_i[i]) * t0_[i];
    } else {
      vh_[i] = v0_[i];
      wh_[i] = w0_[i];
    }
  }
  for (int body : bodies_) {
    Vec3 vb = b.v[body], l = b.l[body];
    if (from_snapshot) {
      vb = bv0_[body] + (h / b.m[body]) * bf0_[body];
      l = bl0_[body] + h * bt0_[body];
    }
    const dem::Mat3 rot = b.q[body].toRotationMatrix();
    const Vec3 om = rot * (rot.transpose() * l).cwiseQuotient(b.inertia[body]);
    for (int k = b.member_start[body]; k < b.member_start[body + 1]; ++k) {
      const int i = b.members[k];
      const Vec3 arm = rot * b.member_offset[k];
      vh_[i] = vb + om.cross(arm);
      wh_[i] = om;
    }
  }
  // The bond pass of World::compute_forces.
  const auto& x = p.x;
  const auto& r = p.r;
  for (size_t k = 0; k < bi_.size(); ++k) {
    if (broken_[k]) continue;
    const int i = bi_[k], j = bj_[k];
    const Vec3 d = x[i] - x[j];
    const double len = d.norm();
    const Vec3 nrm = d / len;
    const double ai = len * r[i] / (r[i] + r[j]), aj = len - ai;
    const Vec3 vrel = vh_[i] - vh_[j] - (ai * wh_[i] + aj * wh_[j]).cross(nrm);
    dem::parallel_bond_increment(par_[k], sec_[k], nrm, vrel, wh_[i] - wh_[j], dt, load_[k]);
    if (dem::bond_breaks(par_[k], sec_[k], load_[k])) broken_[k] = 1;
  }
}

int BondLedger::intact(int kind) const {
  int c = 0;
  for (size_t k = 0; k < kind_.size(); ++k) c += (kind_[k] == kind && !broken_[k]) ? 1 : 0;
  return c;
}

int BondLedger::broken(int kind) const {
  int c = 0;
  for (size_t k = 0; k < kind_.size(); ++k) c += (kind_[k] == kind && broken_[k]) ? 1 : 0;
  return c;
}

int BondLedger::broken_total() const {
  int c = 0;
  for (unsigned char x : broken_) c += x;
  return c;
}

void BondLedger::save_state(std::ostream& out) const {
  const std::uint64_t n = load_.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  for (const dem::BondLoad& l : load_) {
    const double v[8] = {l.fn, l.ft.x(), l.ft.y(), l.ft.z(), l.mn, l.mt.x(), l.mt.y(), l.mt.z()};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  out.write(reinterpret_cast<const char*>(broken_.data()), static_cast<std::streamsize>(n));
  const unsigned char c = consistent_ ? 1 : 0;
  out.write(reinterpret_cast<const char*>(&c), 1);
  out.write(reinterpret_cast<const char*>(&mismatch_time_), sizeof mismatch_time_);
}

void BondLedger::load_state(std::istream& in, const std::string& where) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n != load_.size())
    throw InputError(where, "holds a bond ledger of " + std::to_string(n) + " bonds, this set-up has " +
                     std::to_string(load_.size()), "resume with the plant, bed and options that wrote it, or rerun without --resume");
  for (dem::BondLoad& l : load_) {
    double v[8] = {};
    in.read(reinterpret_cast<char*>(v), sizeof v);
    l.fn = v[0];
    l.ft = Vec3(v[1], v[2], v[3]);
    l.mn = v[4];
    l.mt = Vec3(v[5], v[6], v[7]);
  }
  in.read(reinterpret_cast<char*>(broken_.data()), static_cast<std::streamsize>(n));
  unsigned char c = 0;
  in.read(reinterpret_cast<char*>(&c), 1);
  in.read(reinterpret_cast<char*>(&mismatch_time_), sizeof mismatch_time_);
  consistent_ = c != 0;
  if (!in) throw InputError(where, "is truncated (bond ledger)", "rerun without --resume");
}

}  // namespace plantdem::pull
