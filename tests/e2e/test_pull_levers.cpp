// The levers of a faster pull do not change its answer: on one bed, the pull with the lever and the
// pull without it differ by no more than the same pull on two bed realisations (the model's own spread,
// which a bench comparison can never get below). On the quick trough, the compact plant:
//  - the active zone (off there by default, switched on) at 0.3 m/s until no slip and at 0.5 m/s with a
//    fixed clamp force;
//  - bond substeps at 0.3 m/s until no slip;
//  - the soil's step (BinConfig::soil_step) at 0.3 m/s until no slip;
//  - the pull's own Rayleigh share (BinConfig::pull_rayleigh_fraction), the step at the bonds' limit.
// In the paper's trough the same comparison over whole pulls is a table in bench/README.md ("Levers"):
// a pull there without the levers takes hours.
// Label slow: fifteen quick pulls on two beds, about eight minutes of one core.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

const fs::path kCache = fs::path(PLANTDEM_TEST_BED_CACHE);

struct Difference {
  double rms_f_l = 0.0;   // N, RMS of the F_L difference over the common samples
  double peak_f_l = 0.0;  // N, |difference of the F_L peaks|
  double f_c = 0.0;       // N, |difference of F_C at the slip stop|
  int broken = 0;         // |difference of the broken soil-plant bonds|
};

int broken_soil_bonds(const PullResult& r) {
  int n = 0;
  for (const BondTally& b : r.bonds)
    if (b.kind.rfind("soil_", 0) == 0) n += b.broken;
  return n;
}

Difference difference(const PullResult& a, const PullResult& b) {
  Difference d;
  const size_t n = std::min(a.samples.size(), b.samples.size());
  double s2 = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const double e = (a.samples[k].f_l1 + a.samples[k].f_l2) - (b.samples[k].f_l1 + b.samples[k].f_l2);
    s2 += e * e;
  }
  d.rms_f_l = n ? std::sqrt(s2 / static_cast<double>(n)) : 0.0;
  d.peak_f_l = std::abs(a.f_l_peak - b.f_l_peak);
  d.f_c = std::abs(a.f_c_slip_stop - b.f_c_slip_stop);
  d.broken = std::abs(broken_soil_bonds(a) - broken_soil_bonds(b));
  return d;
}

struct Runs {
  PullResult off1, off2, on1;  // without the lever on beds 1 and 2, with it on bed 1
};

// The three pulls: `off` on beds 1 and 2, `on` on bed 1; `note` is how the run with the lever says it
// was in use (the comparison says nothing otherwise).
Runs pulls(const PullSpec& spec, const BinConfig& off, const BinConfig& on, const char* note) {
  const Model plant = compact_plant();
  BinConfig off2 = off;
  off2.soil.seed = 2;
  const SettledBed bed1 = prepare_bed(plant, off, kCache, "compact_plant");
  const SettledBed bed2 = prepare_bed(plant, off2, kCache, "compact_plant");
  Runs r;
  r.off1 = run_pull(plant, bed1, off, spec, "compact_plant");
  r.off2 = run_pull(plant, bed2, off2, spec, "compact_plant");
  r.on1 = run_pull(plant, bed1, on, spec, "compact_plant");
  bool noted = false;
  for (const std::string& n : r.on1.notes) noted = noted || n.rfind(note, 0) == 0;
  EXPECT_TRUE(noted) << note;
  return r;
}

Runs zone_pulls(const PullSpec& spec) {
  BinConfig zone = quick_bin();
  zone.zone.enabled = true;
  return pulls(spec, quick_bin(), zone, "active zone");
}

void expect_within_spread(const Runs& r, const char* lever) {
  ASSERT_TRUE(r.off1.detached && r.off2.detached && r.on1.detached);
  const Difference zone = difference(r.on1, r.off1), beds = difference(r.off2, r.off1);
  std::printf("%s against none, one bed: F_L %.2f N RMS, peak %.2f N, F_C %.2f N, bonds %d; "
              "two beds: F_L %.2f N RMS, peak %.2f N, F_C %.2f N, bonds %d\n",
              lever, zone.rms_f_l, zone.peak_f_l, zone.f_c, zone.broken, beds.rms_f_l, beds.peak_f_l, beds.f_c,
              beds.broken);
  EXPECT_LE(zone.rms_f_l, beds.rms_f_l) << "zone " << zone.rms_f_l << " N RMS, beds " << beds.rms_f_l;
  EXPECT_LE(zone.peak_f_l, beds.peak_f_l) << "zone " << zone.peak_f_l << " N, beds " << beds.peak_f_l;
  // F_C at the slip stop and the bonds broken: within the beds' spread, or within 1 % of F_C and one
  // bond where the two beds happen to agree closer than that.
  EXPECT_LE(zone.f_c, std::max(beds.f_c, 0.01 * r.off1.f_c_slip_stop)) << "beds " << beds.f_c;
  EXPECT_LE(zone.broken, std::max(beds.broken, 1)) << "beds " << beds.broken;
}

// The quick pull at 0.3 m/s, clamping until no slip.
PullSpec quick_until_no_slip() {
  PullSpec s;
  s.speed = 0.3;
  apply_quick(s);
  return s;
}

// A lever on the step in the quick trough at the paper's 4.6 % share of the Rayleigh step (the paper's
// trough's rule): the pulls of `pulls` with `lever` applied to the second configuration, checked within the
// spread of two beds; the lever must make the step at least `longer` times the share's.
Runs step_lever_pulls(void (*lever)(BinConfig&), const char* note, double longer) {
  BinConfig papers_share = quick_bin();
  papers_share.rayleigh_fraction = 0.046;
  BinConfig with = papers_share;
  lever(with);
  const Runs r = pulls(quick_until_no_slip(), papers_share, with, note);
  expect_within_spread(r, note);
  EXPECT_GT(r.on1.dt, longer * r.off1.dt) << "the lever must lengthen the step for the case to test it";
  return r;
}

}  // namespace

// Bond substeps: the pull stepped at the soil's step, its bonds and the plates' contacts on the plant in
// substeps (two here, each 0.48 of the critical bond step), against single steps of 0.4 of the critical
// bond step on the same bed (finer than the substeps: a step converged for the bonds, where the default
// 0.8 still moves the F_L peak by 9 %), within the spread of two beds at that step.
TEST(LeversPull, BondSubstepsAgreeWithFinerSingleStepsWithinTheSpreadOfTwoBeds) {
  BinConfig fine = quick_bin();
  fine.bond_step_fraction = 0.4;
  BinConfig sub = quick_bin();
  sub.subcycle_bonds = true;
  const Runs r = pulls(quick_until_no_slip(), fine, sub, "bond substeps");
  expect_within_spread(r, "substeps");
}

// The soil sets the step: in the paper's configuration the step is 4.6 % of the Rayleigh step of the
// smallest sphere of all, a plant sphere, which is 2.6 times smaller than the soil's; with soil_step the
// pull steps at 4.6 % of the soil's (here 13 % of the plant sphere's) and the bonds take substeps. The
// quick trough at the paper's 4.6 % stands for that: the pull at the soil's step against the pull at
// the plant's, one bed, within the spread of two beds at the plant's. The hang reads the hanging weight
// within 2 % (the mean over the last quarter of the hang, where the plant swings a little): read at
// the end of each step, the plates' fast contacts gave twice it.
TEST(LeversPull, SoilStepAgreesWithThePlantsStepWithinTheSpreadOfTwoBeds) {
  const Runs r = step_lever_pulls([](BinConfig& c) { c.soil_step = true; }, "step from the soil", 2.5);
  for (const PullResult* p : {&r.off1, &r.on1})
    EXPECT_NEAR(p->f_l_hang / p->hanging_weight, 1.0, 0.02)
        << "F_L in the hang " << p->f_l_hang << " N, hanging weight " << p->hanging_weight << " N";
}

// The pull's own Rayleigh share (BinConfig::pull_rayleigh_fraction): in the paper's plant the step is
// 4.6 % of a petiole sphere's Rayleigh step, 2.25e-6 s: 0.59 of what the bonds allow (0.8 x 4.75e-6 s,
// measured in the paper's trough; bench/README.md, "Levers"); a larger share steps at the
// bonds' 0.8 of their critical step instead (the quick configuration's rule). The quick trough at the
// paper's 4.6 % stands for that: the compact plant's step goes from 4.6 % of its smallest sphere's
// Rayleigh step to the bonds' limit (8.3 %, 1.8 times longer), on the same bed, within the spread of two
// beds at 4.6 %. It fails, and the lever stays off (bench/README.md, "Levers"): the F_L peak moves by
// 7.7 N and F_C by 7.0 N where the two beds differ by 0.7 and 1.9 N (F_L 1.5 against 4.3 N RMS). The
// bonds' 0.8 of their critical step is not converged for the peak and the clamp force.
TEST(LeversPull, BondLimitedStepAgreesWithThePapersShareWithinTheSpreadOfTwoBeds) {
  const Runs r =
      step_lever_pulls([](BinConfig& c) { c.pull_rayleigh_fraction = kMaxRayleighShare; }, "the pull's Rayleigh share", 1.5);
  EXPECT_NEAR(r.on1.dt, 0.8 * r.on1.bond_step, 1e-3 * r.on1.dt) << "the bonds' limit sets the step";
}

TEST(ActiveZonePull, UntilNoSlipAgreesWithinTheSpreadOfTwoBeds) {
  expect_within_spread(zone_pulls(quick_until_no_slip()), "zone");
}

TEST(ActiveZonePull, FixedClampForceAgreesWithinTheSpreadOfTwoBeds) {
  PullSpec s;
  s.speed = 0.5;
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 300.0;
  apply_quick(s);
  expect_within_spread(zone_pulls(s), "zone");
}
