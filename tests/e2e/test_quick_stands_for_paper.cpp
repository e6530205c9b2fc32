// The quick configuration as a stand-in for the paper's: the same plant pulled in the quick trough
// (soil radius x2, surface energy x2, 10 % of the Rayleigh step, 0.5 mm plate gap) and in the paper's
// (37,875 spheres of 3.8-4.2 mm) must give the same answer within what a bench comparison can resolve:
//  - F_C at slip stop within 15 % (0.3 m/s until no slip);
//  - the F_L peak within 15 %;
//  - Pearson r >= 0.85 between the two F_L curves from the rise start on (the quick plates start 0.5 mm
//    from the petiole, the paper's 5 mm, so the curves are lined up at the rise);
//  - the soil-plant bonds broken, by kind, within 20 % of each other (or 1 bond where there are few).
// The plant is the compact test plant (pull/compact_plant.hpp), the plant of the diagnosis tests: the
// paper's own plant does not fit the quick trough. docs/validation.md has the numbers and what each
// coarsening keeps (why no corm-soil bond breaks in either trough at the paper's X3, X4).
// Label slow: two pulls in the paper's trough (about 4 minutes each on two threads once the bed is
// settled; its settle is 14 minutes when the bed cache is cold) and two quick ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/metrics.hpp"
#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

const fs::path kCache = fs::path(PLANTDEM_TEST_BED_CACHE);

// F_L from the rise start on, the time counted from the rise.
analysis::Series rise_curve(const PullResult& r) {
  analysis::Series s;
  for (const Sample& x : r.samples)
    if (x.t >= r.t_pull_start) {
      s.t.push_back(x.t - r.t_pull_start);
      s.y.push_back(x.f_l1 + x.f_l2);
    }
  return s;
}

// Pearson r of the two rise curves over the shorter of them, on the paper pull's samples.
double rise_r(const PullResult& paper, const PullResult& quick) {
  const analysis::Series p = rise_curve(paper), q = rise_curve(quick);
  const double end = std::min(p.t.back(), q.t.back());
  std::vector<double> t, a;
  for (size_t k = 0; k < p.t.size() && p.t[k] <= end; ++k) {
    t.push_back(p.t[k]);
    a.push_back(p.y[k]);
  }
  return analysis::pearson(a, analysis::resample(q, t));
}

struct Pair {
  PullResult paper, quick;
};

Pair pulls(const PullSpec& spec, int threads) {
  const Model plant = compact_plant();
  const BinConfig paper = paper_bin(), quick = quick_bin();
  Pair r;
  PullSpec s = spec;
  s.threads = threads;
  r.paper = run_pull(plant, prepare_bed(plant, paper, kCache, "compact_plant", {}, threads), paper, s,
                     "compact_plant");
  apply_quick(s);
  r.quick = run_pull(plant, prepare_bed(plant, quick, kCache, "compact_plant", {}, threads), quick, s,
                     "compact_plant");
  return r;
}

void expect_agreement(const Pair& r, bool check_f_c) {
  ASSERT_TRUE(r.paper.detached && r.quick.detached) << "both plants must come out";
  const double peak = std::abs(r.quick.f_l_peak - r.paper.f_l_peak) / r.paper.f_l_peak;
  const double rr = rise_r(r.paper, r.quick);
  std::printf("F_C paper %.1f quick %.1f N; F_L peak paper %.1f quick %.1f N (%.1f %%); r %.3f\n",
              r.paper.f_c_slip_stop, r.quick.f_c_slip_stop, r.paper.f_l_peak, r.quick.f_l_peak, 100 * peak, rr);
  for (size_t k = 0; k < r.paper.bonds.size() && k < r.quick.bonds.size(); ++k)
    std::printf("  %s bonds broken: paper %d of %d, quick %d of %d\n", r.paper.bonds[k].kind.c_str(),
                r.paper.bonds[k].broken, r.paper.bonds[k].formed, r.quick.bonds[k].broken, r.quick.bonds[k].formed);
  EXPECT_LE(peak, 0.15) << "F_L peak: paper " << r.paper.f_l_peak << " N, quick " << r.quick.f_l_peak << " N";
  if (check_f_c) {
    const double fc = std::abs(r.quick.f_c_slip_stop - r.paper.f_c_slip_stop) / r.paper.f_c_slip_stop;
    EXPECT_LE(fc, 0.15) << "F_C: paper " << r.paper.f_c_slip_stop << " N, quick " << r.quick.f_c_slip_stop << " N";
  }
  EXPECT_GE(rr, 0.85) << "Pearson r of the F_L curves from the rise on";
  // Bonds by kind: the ledger's kinds are the same in both (one plant, one recipe of bonds).
  ASSERT_EQ(r.paper.bonds.size(), r.quick.bonds.size());
  for (size_t k = 0; k < r.paper.bonds.size(); ++k) {
    const BondTally &a = r.paper.bonds[k], &b = r.quick.bonds[k];
    ASSERT_EQ(a.kind, b.kind);
    const int tol = std::max(1, static_cast<int>(std::ceil(0.2 * std::max(a.broken, b.broken))));
    EXPECT_LE(std::abs(a.broken - b.broken), tol)
        << a.kind << " bonds broken: paper " << a.broken << " of " << a.formed << ", quick " << b.broken << " of "
        << b.formed;
  }
}

TEST(QuickStandsForPaper, UntilNoSlipAt03) {
  PullSpec s;
  s.speed = 0.3;
  expect_agreement(pulls(s, 2), true);
}

TEST(QuickStandsForPaper, ClampForce300NAt05) {
  PullSpec s;
  s.speed = 0.5;
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 300.0;
  expect_agreement(pulls(s, 2), false);  // F_C is the set force in both
}

}  // namespace
