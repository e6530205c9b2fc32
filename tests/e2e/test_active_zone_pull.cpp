// The active zone does not change a pull's answer: on one bed, the pull with sleeping soil and the pull
// without it differ by no more than the same pull on two bed realisations (the model's own spread, which
// a bench comparison can never get below). The quick trough, where the zone is off by default, with it
// switched on: the compact plant at 0.3 m/s until no slip and at 0.5 m/s with a fixed clamp force. In
// the paper's trough, where it is on, the same comparison over whole pulls is a table in bench/README.md
// ("Active zone"): a pull there without the zone takes hours.
// Label slow: six quick pulls and two beds, about five minutes of one core.
#include <gtest/gtest.h>

#include <cmath>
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
  PullResult off1, off2, on1;  // without the zone on beds 1 and 2, with it on bed 1
};

Runs pulls(const PullSpec& spec) {
  const Model plant = compact_plant();
  BinConfig cfg = quick_bin();
  BinConfig cfg2 = cfg;
  cfg2.soil.seed = 2;
  const SettledBed bed1 = prepare_bed(plant, cfg, kCache, "compact_plant");
  const SettledBed bed2 = prepare_bed(plant, cfg2, kCache, "compact_plant");
  Runs r;
  r.off1 = run_pull(plant, bed1, cfg, spec, "compact_plant");
  r.off2 = run_pull(plant, bed2, cfg2, spec, "compact_plant");
  BinConfig zone = cfg;
  zone.zone.enabled = true;
  r.on1 = run_pull(plant, bed1, zone, spec, "compact_plant");
  return r;
}

void expect_within_spread(const Runs& r) {
  ASSERT_TRUE(r.off1.detached && r.off2.detached && r.on1.detached);
  const Difference zone = difference(r.on1, r.off1), beds = difference(r.off2, r.off1);
  // The zone really slept part of the bed, or the comparison says nothing.
  bool noted = false;
  for (const std::string& n : r.on1.notes) noted = noted || n.rfind("active zone", 0) == 0;
  EXPECT_TRUE(noted);
  EXPECT_LE(zone.rms_f_l, beds.rms_f_l) << "zone " << zone.rms_f_l << " N RMS, beds " << beds.rms_f_l;
  EXPECT_LE(zone.peak_f_l, beds.peak_f_l) << "zone " << zone.peak_f_l << " N, beds " << beds.peak_f_l;
  // F_C at the slip stop and the bonds broken: within the beds' spread, or within 1 % of F_C and one
  // bond where the two beds happen to agree closer than that.
  EXPECT_LE(zone.f_c, std::max(beds.f_c, 0.01 * r.off1.f_c_slip_stop)) << "beds " << beds.f_c;
  EXPECT_LE(zone.broken, std::max(beds.broken, 1)) << "beds " << beds.broken;
}

}  // namespace

TEST(ActiveZonePull, UntilNoSlipAgreesWithinTheSpreadOfTwoBeds) {
  PullSpec s;
  s.speed = 0.3;
  apply_quick(s);
  expect_within_spread(pulls(s));
}

TEST(ActiveZonePull, FixedClampForceAgreesWithinTheSpreadOfTwoBeds) {
  PullSpec s;
  s.speed = 0.5;
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 300.0;
  apply_quick(s);
  expect_within_spread(pulls(s));
}
