// The bond ledger; see bond_ledger.hpp for why it exists and how it stays faithful to the engine.
#include "pull/bond_ledger.hpp"

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>

#include "solver/error.hpp"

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
  const std::uint64_t n = broken_.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(broken_.data()), static_cast<std::streamsize>(n));
  const unsigned char c = consistent_ ? 1 : 0;
  out.write(reinterpret_cast<const char*>(&c), 1);
  out.write(reinterpret_cast<const char*>(&mismatch_time_), sizeof mismatch_time_);
}

void BondLedger::load_state(std::istream& in, const std::string& where) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n != broken_.size())
    throw InputError(where, "holds a bond ledger of " + std::to_string(n) + " bonds, this set-up has " +
                     std::to_string(broken_.size()), "resume with the plant, bed and options that wrote it, or rerun without --resume");
  in.read(reinterpret_cast<char*>(broken_.data()), static_cast<std::streamsize>(n));
  unsigned char c = 0;
  in.read(reinterpret_cast<char*>(&c), 1);
  in.read(reinterpret_cast<char*>(&mismatch_time_), sizeof mismatch_time_);
  consistent_ = c != 0;
  if (!in) throw InputError(where, "is truncated (bond ledger)", "rerun without --resume");
}

}  // namespace plantdem::pull
