// The bond ledger; see bond_ledger.hpp for why it exists and how it stays faithful to the engine.
#include "pull/bond_ledger.hpp"

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>

#include "solver/error.hpp"
#include "support/binary_io.hpp"

namespace plantdem::pull {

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
  const auto &ei = w.bond_i(), &ej = w.bond_j();
  if (ei.size() != bi_.size())
    throw StageError("pull", "the bond ledger records " + std::to_string(bi_.size()) + " bonds, the engine holds " +
                     std::to_string(ei.size()));
  for (size_t k = 0; k < bi_.size(); ++k)
    if (ei[k] != bi_[k] || ej[k] != bj_[k])
      throw StageError("pull", "bond " + std::to_string(k) + " of the ledger joins " + std::to_string(bi_[k]) + "-" +
                       std::to_string(bj_[k]) + ", the engine's " + std::to_string(ei[k]) + "-" + std::to_string(ej[k]));
  broken_.assign(bi_.size(), 0);
  after_step(w);  // initialize()'s force pass may already have broken bonds
}

void BondLedger::after_step(const dem::World& w) {
  const auto& flags = w.bond_broken();
  int total = 0;
  for (size_t k = 0; k < broken_.size(); ++k) {
    broken_[k] = flags[k] != 0 ? 1 : 0;
    total += broken_[k];
  }
  if (consistent_ && total != w.bond_counts().broken) {
    consistent_ = false;
    mismatch_time_ = w.time();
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
  support::BinaryWriter w(out);
  w.vec(broken_);
  w.pod(static_cast<unsigned char>(consistent_ ? 1 : 0));
  w.pod(mismatch_time_);
}

// The count has a reader of its own: a short or other count names both sizes, a cut after it is a
// truncated ledger.
void BondLedger::load_state(std::istream& in, const std::string& where) {
  std::uint64_t n = 0;
  const auto other_ledger = [&] {
    return "holds a bond ledger of " + std::to_string(n) + " bonds, this set-up has " +
           std::to_string(broken_.size());
  };
  const std::string other_fix =
      "resume with the plant, bed and options that wrote it, or rerun without --resume";
  n = support::BinaryReader(in, where, other_ledger, other_fix).pod<std::uint64_t>();
  if (n != broken_.size()) throw InputError(where, other_ledger(), other_fix);
  support::BinaryReader rd(
      in, where, [] { return std::string("is truncated (bond ledger)"); }, "rerun without --resume");
  rd.bytes(broken_.data(), broken_.size());
  consistent_ = rd.pod<unsigned char>() != 0;
  mismatch_time_ = rd.pod<decltype(mismatch_time_)>();
}

}  // namespace plantdem::pull
