#pragma once
// Cell-list neighbour search with a Verlet skin (Verlet 1967; Allen & Tildesley, ch. 5).
//
// Rationale: the force loop streams a *half* list (pairs i < j, stored by i in compressed rows, each
// row sorted by j) so that every pair is evaluated once, and a transposed index (for every particle,
// the pairs in which it is j) lets a particle whose pairs span two threads' rows *gather* them in a
// fixed order (solver/world.hpp: the others receive theirs by scatter from the one thread that owns
// them, in the same order). No atomics, and the force sum is independent of the thread count: the same
// input gives the same bits at 1, 2 or 64 threads. The list holds every pair closer than
// r_i + r_j + margin (margin = skin plus any reach of a cohesive law beyond touching); it stays valid
// until some particle has moved half the skin, which the world checks each step.
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "solver/vec.hpp"

namespace plantdem::dem {

/// Loops shorter than this run on one thread: forking costs more than a few hundred particles.
inline constexpr int kParallelMin = 512;

/// Particles binned into cubic cells (counting sort: within a cell, particles keep index order).
struct CellGrid {
  Vec3 origin = Vec3::Zero();  ///< m, corner of cell (0,0,0)
  double cell = 0.0;           ///< m, cell edge
  int nx = 0, ny = 0, nz = 0;
  std::vector<int> start;  ///< nx*ny*nz + 1 offsets into items
  std::vector<int> items;  ///< particle indices by cell
};

/// Bins `x` into cells of edge >= min_cell (grown if the box would need more than ~8 cells per particle).
void build_grid(const std::vector<Vec3>& x, double min_cell, CellGrid& grid);

/// Calls f(k) for every item k binned in the 27 cells around point p: cell rows by z, then y, and
/// within a row by x and then index. Anything within one cell edge of p is among them. p may lie off
/// the grid (and be far from it): cells outside it are skipped. An f that returns bool stops the walk
/// by returning true, and for_near then returns true.
template <class F>
bool for_near(const CellGrid& g, const Vec3& p, F&& f) {
  const Vec3 s = (p - g.origin) / g.cell;
  // Clamped before the cast, so a point far off (or not finite) gives no cell rather than an overflow;
  // a point on the far face belongs to the last cell, as build_grid bins it.
  auto index = [](double v, int n) {
    const int c = static_cast<int>(std::floor(std::fmin(std::fmax(v, -2.0), n + 1.0)));
    return c == n ? n - 1 : c;
  };
  const int cx = index(s.x(), g.nx), cy = index(s.y(), g.ny), cz = index(s.z(), g.nz);
  const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, g.nx - 1);
  if (x0 > x1) return false;
  for (int z = std::max(cz - 1, 0); z <= std::min(cz + 1, g.nz - 1); ++z)
    for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, g.ny - 1); ++y) {
      const int row = (z * g.ny + y) * g.nx;
      // Cells x0..x1 of one row are contiguous in items.
      for (int k = g.start[row + x0]; k < g.start[row + x1 + 1]; ++k) {
        if constexpr (std::is_same_v<std::invoke_result_t<F&, int>, bool>) {
          if (f(g.items[k])) return true;
        } else {
          f(g.items[k]);
        }
      }
    }
  return false;
}

/// Half pair list in compressed rows plus its transpose.
struct PairList {
  std::vector<int> start;   ///< N+1 offsets: pairs of row i are [start[i], start[i+1])
  std::vector<int> nbr;     ///< j of each pair (j > i), sorted within a row
  std::vector<int> tstart;  ///< N+1 offsets into tpair
  std::vector<int> tpair;   ///< for particle j: indices of the pairs (i, j), ascending
  int rows() const { return start.empty() ? 0 : static_cast<int>(start.size()) - 1; }
  int size() const { return static_cast<int>(nbr.size()); }
  /// Index of pair (i, j) with i < j, or -1.
  int find(int i, int j) const;
};

/// Builds the half list of pairs with |x_i - x_j| < r_i + r_j + margin, skipping pairs of the same
/// rigid body (body[i] == body[j] >= 0). Parallel (OpenMP) on `threads` threads (0: as many as OpenMP
/// reports) and deterministic: the list is the same at any count.
void build_half_list(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<int>& body,
                     double margin, PairList& out, int threads = 0);

/// The same list as build_half_list, made from the last one when most particles have not moved since:
/// `still[i]` says particle i is where it was when `old` was built. Pairs of two still particles are
/// copied from `old`; only the particles that moved are searched. The result is the list a full build
/// would give (tests/validation/test_active_zone.cpp).
void update_half_list(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<int>& body,
                      double margin, const std::vector<unsigned char>& still, const PairList& old,
                      PairList& out);

/// The transposed index (tstart, tpair) of a list whose rows (start, nbr) are set.
void transpose(PairList& list);

}  // namespace plantdem::dem
