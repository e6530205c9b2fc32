// Cell grid and half pair list; see neighbor.hpp for the rationale.
#include "solver/neighbor.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace plantdem::dem {

void build_grid(const std::vector<Vec3>& x, double min_cell, CellGrid& g) {
  const int n = static_cast<int>(x.size());
  Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
  if (n > 0) {
    lo = x[0];
    hi = x[0];
    for (const Vec3& p : x) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  double cell = min_cell;
  const double max_cells = 8.0 * std::max(n, 1) + 64.0;
  auto count = [&](double c) {
    const Vec3 e = (hi - lo) / c;
    return (std::floor(e.x()) + 1.0) * (std::floor(e.y()) + 1.0) * (std::floor(e.z()) + 1.0);
  };
  while (count(cell) > max_cells) cell *= 1.26;  // a sparse cloud: coarser cells keep memory bounded
  g.origin = lo;
  g.cell = cell;
  g.nx = static_cast<int>(std::floor((hi.x() - lo.x()) / cell)) + 1;
  g.ny = static_cast<int>(std::floor((hi.y() - lo.y()) / cell)) + 1;
  g.nz = static_cast<int>(std::floor((hi.z() - lo.z()) / cell)) + 1;
  const size_t ncell = static_cast<size_t>(g.nx) * g.ny * g.nz;
  g.start.assign(ncell + 1, 0);
  std::vector<int> cell_of(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 s = (x[i] - lo) / cell;
    const int cx = std::min(static_cast<int>(s.x()), g.nx - 1);
    const int cy = std::min(static_cast<int>(s.y()), g.ny - 1);
    const int cz = std::min(static_cast<int>(s.z()), g.nz - 1);
    cell_of[i] = (cz * g.ny + cy) * g.nx + cx;
    ++g.start[cell_of[i] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(n);
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (int i = 0; i < n; ++i) g.items[fill[cell_of[i]]++] = i;
}

int PairList::find(int i, int j) const {
  const auto b = nbr.begin() + start[i], e = nbr.begin() + start[i + 1];
  const auto it = std::lower_bound(b, e, j);
  return (it != e && *it == j) ? static_cast<int>(it - nbr.begin()) : -1;
}

namespace {

// The pair test of every list: closer than r_i + r_j + margin, and not two spheres of one rigid body.
struct PairTest {
  const std::vector<Vec3>& x;
  const std::vector<double>& r;
  const std::vector<int>& body;
  double margin;
  bool operator()(int i, int j) const {
    if (body[i] >= 0 && body[i] == body[j]) return false;
    const double c = r[i] + r[j] + margin;
    return (x[i] - x[j]).squaredNorm() < c * c;
  }
};

// The grid of a pair search: cells at least as wide as the longest pair the test can accept.
void pair_grid(const std::vector<Vec3>& x, const std::vector<double>& r, double margin, CellGrid& g) {
  double rmax = 0.0;
  for (double v : r) rmax = std::max(rmax, v);
  build_grid(x, 2.0 * rmax + margin, g);
}

// Visits the candidates j > i of particle i.
template <class F>
void for_candidates(const CellGrid& g, const std::vector<Vec3>& x, int i, F&& f) {
  for_near(g, x[i], [&](int j) {
    if (j > i) f(j);
  });
}

}  // namespace

void build_half_list(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<int>& body,
                     double margin, PairList& out, int threads) {
  const int n = static_cast<int>(x.size());
  const int team = threads > 0 ? threads : omp_get_max_threads();
  CellGrid g;
  pair_grid(x, r, margin, g);
  const PairTest accept{x, r, body, margin};
  out.start.assign(n + 1, 0);
  // Pass 1 counts, pass 2 fills: both parallel over rows, so the list never depends on thread count.
#pragma omp parallel for schedule(dynamic, 256) num_threads(team) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int c = 0;
    for_candidates(g, x, i, [&](int j) { c += accept(i, j) ? 1 : 0; });
    out.start[i + 1] = c;
  }
  for (int i = 0; i < n; ++i) out.start[i + 1] += out.start[i];
  out.nbr.resize(out.start[n]);
#pragma omp parallel for schedule(dynamic, 256) num_threads(team) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int k = out.start[i];
    for_candidates(g, x, i, [&](int j) {
      if (accept(i, j)) out.nbr[k++] = j;
    });
    std::sort(out.nbr.begin() + out.start[i], out.nbr.begin() + out.start[i + 1]);
  }
  transpose(out);
}

void transpose(PairList& out) {
  const int n = out.rows();
  // Counting sort of pair indices by j, ascending pair index within each j.
  out.tstart.assign(n + 1, 0);
  for (int j : out.nbr) ++out.tstart[j + 1];
  for (int i = 0; i < n; ++i) out.tstart[i + 1] += out.tstart[i];
  out.tpair.resize(out.nbr.size());
  std::vector<int> fill(out.tstart.begin(), out.tstart.end() - 1);
  for (int k = 0; k < static_cast<int>(out.nbr.size()); ++k) out.tpair[fill[out.nbr[k]]++] = k;
}

void update_half_list(const std::vector<Vec3>& x, const std::vector<double>& r, const std::vector<int>& body,
                      double margin, const std::vector<unsigned char>& still, const PairList& old,
                      PairList& out) {
  const int n = static_cast<int>(x.size());
  CellGrid g;
  pair_grid(x, r, margin, g);
  const PairTest accept{x, r, body, margin};
  // New pairs: every pair with an end that moved, found from that end (from the lower one when both
  // moved), filed under its lower index.
  std::vector<std::vector<int>> fresh(static_cast<size_t>(n));
  for (int a = 0; a < n; ++a) {
    if (still[static_cast<size_t>(a)]) continue;
    for_near(g, x[a], [&](int b) {
      if (b == a || (!still[static_cast<size_t>(b)] && b < a) || !accept(a, b)) return;
      fresh[static_cast<size_t>(std::min(a, b))].push_back(std::max(a, b));
    });
  }
  out.start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) {
    int c = static_cast<int>(fresh[static_cast<size_t>(i)].size());
    if (still[static_cast<size_t>(i)])
      for (int k = old.start[i]; k < old.start[i + 1]; ++k) c += still[static_cast<size_t>(old.nbr[k])];
    out.start[i + 1] = out.start[i] + c;
  }
  out.nbr.resize(static_cast<size_t>(out.start[n]));
  for (int i = 0; i < n; ++i) {
    int k = out.start[i];
    if (still[static_cast<size_t>(i)])
      for (int o = old.start[i]; o < old.start[i + 1]; ++o)
        if (still[static_cast<size_t>(old.nbr[o])]) out.nbr[static_cast<size_t>(k++)] = old.nbr[o];
    for (int j : fresh[static_cast<size_t>(i)]) out.nbr[static_cast<size_t>(k++)] = j;
    std::sort(out.nbr.begin() + out.start[i], out.nbr.begin() + out.start[i + 1]);
  }
  transpose(out);
}

}  // namespace plantdem::dem
