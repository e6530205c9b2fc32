#pragma once
// Which bonds are intact, by kind: the run's ledger of the engine's parallel bonds.
//
// Rationale. The pull needs per-bond state by kind: the detachment criterion is "no soil bond left",
// and the summary reports bonds broken by kind (corm-soil, petiole-soil, the plant's own
// kinds). The engine keeps every bond (forces, torques, the bonded-pair contact rule) and exposes each
// bond's particles and broken flag in its own order (World::bond_i/bond_j/bond_broken), which is the
// order of World::add_bond. The ledger adds the kind: it checks at attach() that its bonds are the
// engine's, one for one, and after each step reads the engine's flags (one pass over a byte array,
// where an earlier ledger repeated the engine's whole bond update). Its broken total is still compared
// with the engine's bond_counts() every step; a difference is flagged in `consistent()` and in the
// run's summary rather than silently trusted.
#include <iosfwd>
#include <string>
#include <vector>

#include "solver/world.hpp"

namespace plantdem::pull {

class BondLedger {
 public:
  /// Declares a kind; returns its index.
  int add_kind(const std::string& name);
  /// Records a bond in the same order as World::add_bond is called.
  void add(int i, int j, int kind);
  /// After World::initialize(): checks that the engine holds the recorded bonds in the recorded order
  /// (StageError otherwise) and reads their state.
  void attach(const dem::World& w);
  /// Reads the engine's broken flags of the step just taken. Call right after World::step().
  void after_step(const dem::World& w);

  int kinds() const { return static_cast<int>(names_.size()); }
  const std::string& kind_name(int k) const { return names_[k]; }
  int intact(int kind) const;
  int broken(int kind) const;
  int broken_total() const;
  int size() const { return static_cast<int>(bi_.size()); }
  bool is_broken(int bond) const { return broken_[bond] != 0; }
  int bond_i(int bond) const { return bi_[bond]; }
  int bond_j(int bond) const { return bj_[bond]; }
  int bond_kind(int bond) const { return kind_[bond]; }
  /// False once the ledger's broken total differed from the engine's; `mismatch_time()` says when.
  bool consistent() const { return consistent_; }
  double mismatch_time() const { return mismatch_time_; }
  /// Checkpoint of the ledger's own state (broken flags, consistency), binary; load_state()
  /// expects a ledger built and attached like the one saved and throws InputError (`where`) otherwise.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in, const std::string& where);

 private:
  std::vector<std::string> names_;
  std::vector<int> bi_, bj_, kind_;
  std::vector<unsigned char> broken_;
  bool consistent_ = true;
  double mismatch_time_ = -1.0;
};

}  // namespace plantdem::pull
