#pragma once
// Which bonds are intact, by kind: the run's ledger of the engine's parallel bonds.
//
// Rationale. The pull needs per-bond state that the engine (solver/world.hpp) does not expose: the
// detachment criterion is "no soil bond left" (issue 5), and the summary reports bonds broken by kind
// (corm-soil, petiole-soil, the plant's own kinds). The engine reports only totals (bond_counts()).
// Every bond stays inside the engine, so forces, torques and the bonded-pair contact rule are the
// engine's; the ledger repeats the engine's bond update for each bond with the same kernel
// (solver/contact/parallel_bond.hpp) and the same inputs - positions after the drift, velocities after
// the first half kick (velocity Verlet), recomputed from the state saved before the step with the
// engine's own expressions - so it reaches the same break decisions. After every step its broken total
// is compared with the engine's; a difference (an engine change the ledger does not follow) is flagged
// in `consistent()` and in the run's summary rather than silently trusted. An engine accessor for the
// per-bond state would replace this file.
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
  /// After World::initialize(): takes sections and parameters from the world's table and repeats the
  /// bond increment of initialize()'s force pass.
  void attach(const dem::World& w);
  /// Saves the state the engine's kick starts from. Call right before World::step().
  void before_step(const dem::World& w);
  /// Repeats the engine's bond update of the step just taken. Call right after World::step().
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
  /// Checkpoint of the ledger's own state (bond loads, broken flags, consistency), binary; load_state()
  /// expects a ledger built and attached like the one saved and throws InputError (`where`) otherwise.
  void save_state(std::ostream& out) const;
  void load_state(std::istream& in, const std::string& where);

 private:
  void update(const dem::World& w, bool from_snapshot);

  std::vector<std::string> names_;
  std::vector<int> bi_, bj_, kind_;
  std::vector<dem::BondSection> sec_;
  std::vector<dem::BondParams> par_;
  std::vector<dem::BondLoad> load_;
  std::vector<unsigned char> broken_;
  // Particles and bodies the bonds touch, and their state before the step.
  std::vector<int> free_, bodies_;
  std::vector<int> member_body_, member_slot_;  // per world particle: body and slot in its member list (-1)
  std::vector<dem::Vec3> v0_, w0_, f0_, t0_;    // per world particle (only the free ones used)
  std::vector<dem::Vec3> bv0_, bl0_, bf0_, bt0_;  // per body
  std::vector<dem::Vec3> vh_, wh_;              // per world particle: velocities the engine's bond pass sees
  bool consistent_ = true;
  double mismatch_time_ = -1.0;
};

}  // namespace plantdem::pull
