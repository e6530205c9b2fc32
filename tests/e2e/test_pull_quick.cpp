// End-to-end pull on the quick configuration: the compact plant planted in the quick
// soil bin, settled, pulled until it is out. The phases of the curves, the hanging weight after
// detachment, the particle and mass bookkeeping and the bed reuse are tested facts with tolerances.
// Label slow: each pull takes about a minute of one core.
#include <gtest/gtest.h>

#include <filesystem>

#include "analysis/compare.hpp"
#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/pull_output.hpp"
#include "pull/soil_bed.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

const fs::path kCache = fs::path(PLANTDEM_TEST_BED_CACHE);

struct Fixture {
  Model plant = compact_plant();
  BinConfig cfg = quick_bin();
  SettledBed bed;
  Fixture() { bed = prepare_bed(plant, cfg, kCache, "compact_plant"); }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

PullSpec quick_spec(double speed) {
  PullSpec s;
  s.speed = speed;
  apply_quick(s);
  return s;
}

double mean_f_l(const PullResult& r, double t0, double t1) {
  double sum = 0.0;
  int n = 0;
  for (const Sample& s : r.samples)
    if (s.t >= t0 && s.t <= t1) {
      sum += s.f_l1 + s.f_l2;
      ++n;
    }
  return n ? sum / n : 0.0;
}

TEST(PullQuick, UntilNoSlipShowsThePhasesAndEndsAtTheHangingWeight) {
  Fixture& f = fixture();
  const PullResult r = run_pull(f.plant, f.bed, f.cfg, quick_spec(0.3), "compact_plant");
  ASSERT_TRUE(r.detached) << (r.notes.empty() ? "" : r.notes.back());
  EXPECT_TRUE(r.ledger_consistent);
  // Nothing lost or created.
  EXPECT_EQ(r.particles_start, r.particles_end);
  EXPECT_EQ(r.particles_outside, 0);
  EXPECT_DOUBLE_EQ(r.mass_start, r.mass_end);
  // Order of the protocol: touch, pull start, slip stop, peak, detachment.
  EXPECT_GT(r.t_touch, 0.0);
  EXPECT_GE(r.t_pull_start, r.t_touch);
  EXPECT_GT(r.t_slip_stop, r.t_pull_start);
  EXPECT_GT(r.f_c_slip_stop, 0.0);
  EXPECT_GT(r.t_peak, r.t_pull_start);
  EXPECT_LT(r.t_peak, r.t_detach);
  // Before the plates touch they carry nothing.
  for (const Sample& s : r.samples)
    if (s.t < r.t_touch) {
      EXPECT_LT(std::abs(s.f_l1 + s.f_l2), 0.5) << "t = " << s.t;
    }
  // Breakout peak well above the hanging weight (at least 3x), then decay to that weight: the mean F_L
  // over the last 40 % of the hang is the weight of the plant and the soil it carries within 5 %.
  EXPECT_GT(r.hanging_weight, 9.81 * r.plant_mass);
  EXPECT_GT(r.f_l_peak, 3.0 * r.hanging_weight);
  EXPECT_NEAR(r.f_l_hang, r.hanging_weight, 0.05 * r.hanging_weight);
  EXPECT_LT(mean_f_l(r, r.t_detach, r.samples.back().t), 0.3 * r.f_l_peak);
  // No slip after the slip stop: eta stays at 1 (paper eq 27) while the plant is pulled out.
  double eta = 0.0;
  int n = 0;
  for (const Sample& s : r.samples)
    if (s.t > r.t_slip_stop + r.spec.eta_window && s.t < r.t_detach) {
      eta += s.eta;
      ++n;
    }
  ASSERT_GT(n, 10);
  EXPECT_NEAR(eta / n, 1.0, 0.05);
  // The run folder reads back through the compare verb's reader, conditions included.
  const fs::path dir = fs::path(testing::TempDir()) / "pull_quick_0.3";
  write_run(dir, r, f.bed, f.cfg, {"compact_plant", "", "test"});
  const analysis::Recording rec = analysis::load_recording(dir / "sensors.csv", "simulated");
  EXPECT_NEAR(rec.condition.pull_speed, 0.3, 1e-12);
  EXPECT_EQ(rec.condition.clamp_mode, analysis::ClampMode::until_no_slip);
  ASSERT_TRUE(rec.has("F_L") && rec.has("F_C") && rec.has("eta"));
  EXPECT_EQ(rec.t.size(), r.samples.size());
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
}

TEST(PullQuick, FixedClampForceIsHeldWhilePulling) {
  Fixture& f = fixture();
  PullSpec s = quick_spec(0.5);
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 300.0;
  const PullResult r = run_pull(f.plant, f.bed, f.cfg, s, "compact_plant");
  ASSERT_TRUE(r.detached);
  EXPECT_LT(r.t_slip_stop, 0.0);  // no slip stop in this mode
  EXPECT_DOUBLE_EQ(r.f_c_slip_stop, 300.0);
  double sum = 0.0;
  int n = 0;
  for (const Sample& x : r.samples)
    if (x.t > r.t_pull_start + 0.01 && x.t < r.t_detach) {
      sum += x.f_c;
      ++n;
    }
  ASSERT_GT(n, 10);
  EXPECT_NEAR(sum / n, 300.0, 0.05 * 300.0);
  EXPECT_NEAR(r.f_l_hang, r.hanging_weight, 0.05 * r.hanging_weight);
  EXPECT_EQ(r.particles_start, r.particles_end);
  EXPECT_EQ(r.particles_outside, 0);
}

TEST(PullQuick, TheSettledBedIsReusedFromTheCache) {
  Fixture& f = fixture();
  const SettledBed again = prepare_bed(f.plant, f.cfg, kCache, "compact_plant");
  EXPECT_TRUE(again.from_cache);
  EXPECT_EQ(again.key, f.bed.key);
  ASSERT_EQ(again.x.size(), f.bed.x.size());
  for (size_t i = 0; i < again.x.size(); ++i) ASSERT_EQ(again.x[i], f.bed.x[i]) << i;  // bit-exact text round trip
  EXPECT_EQ(again.plant_offset, f.bed.plant_offset);
}

}  // namespace
