// Effects in the quick pull end to end: root anchorage raises the breakout peak; the
// measurement chain changes only what the load cells record (the recorded series is exactly
// apply_measurement_chain of the series the same pull records without it); a pull with every stateful
// effect resumes from a checkpoint bit-identically. Label slow: three quick pulls and three short ones.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "effects/measurement_chain.hpp"
#include "effects/root_anchorage.hpp"
#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

struct Fixture {
  Model plant = compact_plant();
  BinConfig cfg = quick_bin();
  SettledBed bed;
  Fixture() { bed = prepare_bed(plant, cfg, fs::path(PLANTDEM_TEST_BED_CACHE), "compact_plant"); }
  /// The pull without effects (run once, on first use).
  const PullResult& plain() {
    if (!plain_) plain_ = run_pull(plant, bed, cfg, spec({}), "compact_plant");
    return *plain_;
  }
  static PullSpec spec(std::vector<EffectSetting> effects) {
    PullSpec s;
    s.speed = 0.3;
    apply_quick(s);
    s.effects = std::move(effects);
    return s;
  }

 private:
  std::optional<PullResult> plain_;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// The roots carry up to N k x* (1 - P) ~ 450 N at their defaults (20 maize-like roots of 5 cm) on top of
// the soil's hold (the plain quick pull peaks at 75-90 N), so the peak must rise clearly: by at least 20 %
// (measured: 91 N without, 487 N with; the until-no-slip clamp closes until the grip holds). The peak
// comes early; the run stops at 0.6 s simulated (the plain pull is out by ~0.4 s) in any case.
TEST(PullEffects, RootAnchorageRaisesTheBreakoutPeak) {
  Fixture& f = fixture();
  ASSERT_TRUE(f.plain().detached);
  PullSpec s = Fixture::spec({{"root_anchorage", {}}});
  s.max_time = 0.6;
  const PullResult r = run_pull(f.plant, f.bed, f.cfg, s, "compact_plant");
  const effects::RootAnchorageParams p;
  const double bundle_peak = effects::mean_field_force(p, effects::mean_field_peak_extension(p));
  std::printf("F_L peak without roots %.1f N at %.3f s, with %.1f N at %.3f s (bundle peak %.1f N, detached %d); "
              "wall %.1f s (%.3f s simulated) vs %.1f s (%.3f s)\n",
              f.plain().f_l_peak, f.plain().t_peak, r.f_l_peak, r.t_peak, bundle_peak, r.detached, r.wall_seconds,
              r.samples.back().t, f.plain().wall_seconds, f.plain().samples.back().t);
  EXPECT_GT(r.f_l_peak, 1.2 * f.plain().f_l_peak);
  bool noted = false;
  for (const std::string& n : r.notes) noted |= n.rfind("effects: root_anchorage", 0) == 0;
  EXPECT_TRUE(noted) << "the run's notes name the effects it ran with";
}

// The chain is a sensor effect: the physics is untouched, so the raw series is the plain pull's, and the
// recorded one is exactly apply_measurement_chain of it, channel by channel; the other columns are equal.
TEST(PullEffects, MeasurementChainRecordsTheChainOfTheRawSeries) {
  Fixture& f = fixture();
  effects::MeasurementChainParams p;
  p.cutoff = 100.0;
  p.natural_frequency = 60.0;
  p.damping_ratio = 0.2;
  p.drift = 0.5;
  const PullResult r = run_pull(f.plant, f.bed, f.cfg,
                                Fixture::spec({{"measurement_chain",
                                                {{"cutoff", p.cutoff},
                                                 {"natural_frequency", p.natural_frequency},
                                                 {"damping_ratio", p.damping_ratio},
                                                 {"drift", p.drift}}}}),
                                "compact_plant");
  ASSERT_EQ(r.samples.size(), f.plain().samples.size());
  std::vector<double> raw[3], rec[3];
  for (size_t k = 0; k < r.samples.size(); ++k) {
    const Sample &a = f.plain().samples[k], &b = r.samples[k];
    raw[0].push_back(a.f_l1);
    raw[1].push_back(a.f_l2);
    raw[2].push_back(a.f_c);
    rec[0].push_back(b.f_l1);
    rec[1].push_back(b.f_l2);
    rec[2].push_back(b.f_c);
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.corm_bottom, b.corm_bottom);
    EXPECT_EQ(a.soil_bonds, b.soil_bonds);
  }
  const double dt = f.plain().spec.sample_interval;
  for (int c = 0; c < 3; ++c) EXPECT_EQ(rec[c], effects::apply_measurement_chain(p, raw[c], dt)) << "channel " << c;
  EXPECT_NE(r.f_l_peak, f.plain().f_l_peak) << "the recorded peak is the filtered one";
  std::printf("measurement_chain: wall %.1f s vs %.1f s without\n", r.wall_seconds, f.plain().wall_seconds);
}

// Every stateful hook at once (broken roots, capillary list, Maxwell arms, the raw sensor series):
// a pull interrupted after a checkpoint and resumed records exactly what the straight pull records.
// Short pulls (0.08 s simulated) keep it to a few minutes.
TEST(PullEffects, PullWithEffectsResumesBitIdentically) {
  Fixture& f = fixture();
  const std::vector<EffectSetting> on = {{"root_anchorage", {{"fibres", 5.0}}},
                                         {"capillary_cohesion", {}},
                                         {"viscous_drag", {{"coefficient", 20.0}}},
                                         {"petiole_viscoelasticity", {{"relaxed_ratio", 0.6}, {"relaxation_time", 0.05}}},
                                         {"velocity_friction", {{"kinetic_friction", 0.45}}},
                                         {"measurement_chain", {}}};
  PullSpec s = Fixture::spec(on);
  s.max_time = 0.08;
  const PullResult straight = run_pull(f.plant, f.bed, f.cfg, s, "compact_plant");
  const fs::path dir = fs::temp_directory_path() / "plantdem_test_pull_effects_resume";
  fs::remove_all(dir);
  s.run_dir = dir.string();
  s.snapshot_interval = 0.0;
  s.checkpoint_interval = 0.02;
  s.interrupt_at = 0.04;
  EXPECT_THROW(run_pull(f.plant, f.bed, f.cfg, s, "compact_plant"), StageError);
  s.interrupt_at = 0.0;
  s.resume = true;
  const PullResult resumed = run_pull(f.plant, f.bed, f.cfg, s, "compact_plant");
  ASSERT_EQ(resumed.samples.size(), straight.samples.size());
  for (size_t k = 0; k < straight.samples.size(); ++k) {
    const Sample &a = straight.samples[k], &b = resumed.samples[k];
    ASSERT_EQ(a.t, b.t) << k;
    EXPECT_EQ(a.f_l1, b.f_l1) << "t = " << a.t;
    EXPECT_EQ(a.f_l2, b.f_l2) << "t = " << a.t;
    EXPECT_EQ(a.f_c, b.f_c) << "t = " << a.t;
    EXPECT_EQ(a.corm_bottom, b.corm_bottom) << "t = " << a.t;
    EXPECT_EQ(a.soil_bonds, b.soil_bonds) << "t = " << a.t;
  }
  EXPECT_EQ(straight.steps, resumed.steps);
  // The effects acted: the same short pull without them records another F_C.
  PullSpec bare = Fixture::spec({});
  bare.max_time = s.max_time;
  const PullResult plain = run_pull(f.plant, f.bed, f.cfg, bare, "compact_plant");
  bool differs = false;
  for (size_t k = 0; k < straight.samples.size() && k < plain.samples.size(); ++k)
    differs |= straight.samples[k].f_c != plain.samples[k].f_c;
  EXPECT_TRUE(differs);
  // Resuming with other effects is refused, naming both.
  s.effects.pop_back();
  try {
    run_pull(f.plant, f.bed, f.cfg, s, "compact_plant");
    ADD_FAILURE() << "resumed with other effects";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other effects"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
