// Pull-out force cross-check against LIGGGHTS-PUBLIC 3.8 (docs/pull.md, "Cross-check with LIGGGHTS"):
// the quick bin settled by plantdem around the held paper-size corm (no petioles), exported, and the
// corm pulled out at 0.3 m/s in both engines from the same positions and parameters. The export checks
// need no LIGGGHTS; the curve comparison skips when `liggghts` is not on PATH. About 20 s of one core
// for the two pulls, plus about 20 s for the settle the first time (the bed is cached in the build tree).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "crosscheck/liggghts_crosscheck.hpp"
#include "solver/error.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

const fs::path kCache = fs::path(PLANTDEM_TEST_BED_CACHE);

/// A hand-made bed (synthetic: a 3 x 3 layer of soil spheres on the floor beside the corm) for the
/// export checks; one sphere is placed inside the corm so insertion must remove it.
CrosscheckBed tiny_bed(const Model& corm) {
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      x.emplace_back(0.02 + 0.017 * i, 0.02 + 0.017 * j, 0.008);
      r.push_back(0.008);
    }
  x.emplace_back(0.09, 0.09, 0.06);  // inside the corm placed below
  r.push_back(0.008);
  return insert_corm(corm, x, r, TroughSpec{0.18, 0.18, 0.16}, Vec3(0.09, 0.09, 0.11), "synthetic test bed");
}

TEST(PullLiggghtsExport, DataFileAndDeckCarryTheWorldsParameters) {
  const Model corm = corm_only_plant();
  const CrosscheckBed bed = tiny_bed(corm);
  EXPECT_EQ(bed.removed, 1);  // exactly the sphere put inside the corm
  EXPECT_EQ(bed.soil_x.size(), 9u);
  CrosscheckSpec spec;
  spec.pull_distance = 0.05;  // the synthetic layer has no surface to pull out of
  const CrosscheckPlan plan = crosscheck_plan(corm, bed, spec);
  // Paper Table 1 moduli reach the deck unchanged (soil, steel, corm).
  EXPECT_DOUBLE_EQ(plan.youngs[0], 7.5e7);
  EXPECT_DOUBLE_EQ(plan.youngs[1], 2.78e11);
  // Rolling friction conversion to LIGGGHTS' R* form: soil-soil mu_r (R_s + R_s) / R_s = 2 mu_r exactly
  // for equal radii; walls keep mu_r (both engines use the sphere's radius there).
  EXPECT_NEAR(liggghts_rolling(plan, 1, 1), 2.0 * plan.rolling[0][0], 1e-12);
  EXPECT_DOUBLE_EQ(liggghts_rolling(plan, 1, 2), plan.rolling[0][1]);
  // Soil on a corm sphere of radius R_c: mu_r (R_s + R_c) / R_c, so mu' R* = mu_r R_s.
  const double rc = bed.corm_r[4];
  const double rstar = 0.008 * rc / (0.008 + rc);
  EXPECT_NEAR(liggghts_rolling(plan, 1, corm_type(plan, rc)) * rstar, plan.rolling[0][2] * 0.008, 1e-12);
  // The stacked corm is symmetric about its middle: 5 distinct radii of 9 spheres, types 3-7.
  EXPECT_EQ(liggghts_types(plan), 2 + 5);
  // Whole averaging windows in both phases (fix ave/time writes on multiples of the window).
  EXPECT_EQ(plan.relax_steps % plan.window_steps, 0);
  EXPECT_EQ(plan.pull_steps % plan.window_steps, 0);

  const fs::path dir = fs::temp_directory_path() / "plantdem_test_liggghts_export";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_crosscheck_data(bed, plan, dir / "bed.data");
  std::ifstream in(dir / "bed.data");
  std::string line;
  int atoms = 0, corm_atoms = 0;
  bool in_atoms = false;
  double zhi = 0.0;
  while (std::getline(in, line)) {
    if (line.find("zlo zhi") != std::string::npos) std::istringstream(line) >> zhi >> zhi;
    if (line == "Atoms") {
      in_atoms = true;
      continue;
    }
    if (!in_atoms || line.empty()) continue;
    std::istringstream ls(line);
    int id = 0, type = 0;
    ls >> id >> type;
    ++atoms;
    corm_atoms += type >= 3;
  }
  EXPECT_EQ(atoms, 9 + static_cast<int>(corm.plant.particles.size()));
  EXPECT_EQ(corm_atoms, static_cast<int>(corm.plant.particles.size()));
  // The box holds the corm at the end of its pull (LIGGGHTS drops atoms that leave the box).
  double top = 0.0;
  for (size_t k = 0; k < bed.corm_x.size(); ++k) top = std::max(top, bed.corm_x[k].z() + bed.corm_r[k]);
  EXPECT_GT(zhi, top + pull_displacement(spec, static_cast<double>(plan.pull_steps) * plan.dt));

  const std::string deck = liggghts_crosscheck_deck(bed, plan, spec, "bed.data", "forces.txt");
  EXPECT_NE(deck.find("pair_style gran model hertz tangential history rolling_friction cdt"),
            std::string::npos);
  // The moduli read back exactly (soil, steel, then every corm type) from the deck's text.
  const std::string key = "youngsModulus peratomtype ";
  const size_t at = deck.find(key);
  ASSERT_NE(at, std::string::npos);
  std::istringstream moduli(deck.substr(at + key.size(), deck.find('\n', at) - at - key.size()));
  double e_soil = 0, e_steel = 0, e_corm = 0;
  moduli >> e_soil >> e_steel >> e_corm;
  EXPECT_EQ(e_soil, 7.5e7);
  EXPECT_EQ(e_steel, 2.78e11);
  EXPECT_EQ(e_corm, 5.30e6);  // compact_plant's corm (paper Table 1)
  EXPECT_NE(deck.find("exclude group corm corm"), std::string::npos);
  EXPECT_EQ(deck.find("sjkr"), std::string::npos);  // no cohesion model in either engine
  fs::remove_all(dir);
}

TEST(PullLiggghtsExport, RampIsContinuousAndReachesTheSpeed) {
  CrosscheckSpec spec;
  spec.speed = 0.3;
  spec.ramp_time = 0.01;
  const double h = 1e-7;
  // Displacement and velocity are continuous at the end of the ramp; the speed is reached there.
  EXPECT_NEAR(pull_displacement(spec, 0.01 - h), pull_displacement(spec, 0.01 + h), 1e-7);
  EXPECT_NEAR((pull_displacement(spec, 0.02 + h) - pull_displacement(spec, 0.02 - h)) / (2 * h), 0.3, 1e-6);
  EXPECT_NEAR(pull_displacement(spec, 0.01), 0.5 * 0.3 * 0.01, 1e-15);
  EXPECT_EQ(pull_displacement(spec, -1.0), 0.0);
}

TEST(PullLiggghtsExport, BadSpecIsRefusedBeforeAnythingRuns) {
  const Model corm = corm_only_plant();
  const CrosscheckBed bed = tiny_bed(corm);
  CrosscheckSpec spec;
  spec.speed = 0.0;
  EXPECT_THROW(crosscheck_plan(corm, bed, spec), InputError);
  spec.speed = -0.1;
  EXPECT_THROW(crosscheck_plan(corm, bed, spec), InputError);
  spec = {};
  spec.window = 0.0;
  EXPECT_THROW(crosscheck_plan(corm, bed, spec), InputError);
  EXPECT_THROW(insert_corm(corm, bed.soil_x, bed.soil_r, bed.trough, Vec3(0.01, 0.09, 0.11), "t"),
               InputError);
  EXPECT_THROW(crosscheck_size("huge"), InputError);
}

TEST(PullLiggghts, QuickBedPullOutCurvesAgreeWithLiggghts) {
  if (!liggghts_available())
    GTEST_SKIP() << "liggghts is not on PATH (Debian package liggghts; tools/install-deps.sh)";
  const CrosscheckSize size = crosscheck_size("quick");
  const Model corm = corm_only_plant(size.corm);
  const SettledBed settled = prepare_bed(corm, size.bin, kCache, "corm_only_plant");
  const CrosscheckBed bed = crosscheck_bed(corm, settled, size.bin.trough);
  CrosscheckSpec spec;
  spec.speed = 0.3;
  spec.rayleigh_fraction = size.bin.rayleigh_fraction;
  const CrosscheckPlan plan = crosscheck_plan(corm, bed, spec);
  const fs::path dir = fs::temp_directory_path() / "plantdem_test_liggghts_pull";
  fs::remove_all(dir);
  const ForceCurve lig = run_liggghts_crosscheck(bed, plan, spec, dir);
  const ForceCurve pdm = run_plantdem_crosscheck(corm, bed, plan, spec);
  ASSERT_EQ(pdm.t.size(), lig.t.size());
  const CrosscheckResult r = compare_crosscheck(pdm, lig);
  RecordProperty("peak_plantdem_N", std::to_string(r.peak_plantdem));
  RecordProperty("peak_liggghts_N", std::to_string(r.peak_liggghts));
  RecordProperty("pearson_r", std::to_string(r.pearson_r));
  // The cross-check's bar: peaks within 15 %, Pearson r >= 0.8 on the common time base. Measured here:
  // peaks 10.7 N (plantdem) and 10.2 N (LIGGGHTS), 5 % apart, r = 0.986 over 0.2 s (40 windows); an
  // earlier settle of the same inputs gave 10.2 N and 9.3 N (9 %), r = 0.986 (docs/pull.md).
  EXPECT_LE(r.peak_difference, 0.15) << "plantdem " << r.peak_plantdem << " N, LIGGGHTS " << r.peak_liggghts
                                     << " N";
  EXPECT_GE(r.pearson_r, 0.8);
  EXPECT_GE(r.samples, 10u);  // a curve, not a point: at least ten 5 ms windows in contact
  // The curve is a pull-out: the peak is a real load (well above the soil's noise floor of 1 % of it,
  // and above the weight of the cover soil over the corm's top, ~0.05 N) and the force is gone at the
  // end, when the corm's bottom is a soil diameter above the surface (last window under 2 % of the peak).
  EXPECT_GT(r.peak_plantdem, 1.0);
  EXPECT_LT(std::abs(pdm.f.back()), 0.02 * r.peak_plantdem);
  EXPECT_LT(std::abs(lig.f.back()), 0.02 * r.peak_liggghts);
  fs::remove_all(dir);
}

}  // namespace
