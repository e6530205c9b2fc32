#pragma once
// Bond formation (paper 2.1.2-2.1.3): at the bond-formation time a parallel bond forms
// between two particles whose contact radii overlap, |x_i - x_j| < R_B,i + R_B,j, when the pair's organs
// may be bonded at all (a rule the caller gives, e.g. none between a leaf and the corm). Members of one
// rigid clump never bond to each other, whatever the rule.
//
// Rationale.
// - Neighbour search by a cell list with cells of twice the largest contact radius, so only the 27
//   surrounding cells are searched. Cells are a sorted array of (cell key, particle), not a hash map:
//   the visiting order, and so the bond list, is the same on every run and every standard library.
//   Bonds come out sorted by (i, j) with i < j.
// - The bond radius of a pair is the smaller contact radius: the water film of the smaller particle
//   bounds the bridge between the two (the paper's bonding radius is a particle property).
// - Pairs that overlap physically (|x_i - x_j| < r_i + r_j) but may not bond are counted: such a pair
//   would start a run with a repulsive contact, which the build reports.
#include <functional>
#include <vector>

#include "solver/model.hpp"

namespace plantdem::builder {

struct BondFormation {
  std::vector<Bond> bonds;           ///< sorted by (i, j), i < j
  int unbonded_overlaps = 0;         ///< physically overlapping pairs that the rule keeps unbonded
};

/// `kind_of(i, j)` (i < j) returns the bond kind index, or -1 where the pair may not bond.
BondFormation form_bonds(const std::vector<PlantParticle>& particles, const std::function<int(int, int)>& kind_of);

}  // namespace plantdem::builder
