// The pipeline of the README's main command on the quick configuration: a plant built from a recipe
// (`plantdem build models/taro-quick.toml`: the sample scan's corm, two 12 cm petioles, leaves at 15 cm)
// and pulled by `plantdem pull --quick`, both from the command line. The checks are test_pull_quick's
// on the built plant: the protocol's order (touch, pull start, slip stop, peak, detachment), a breakout
// peak well above the hanging weight (at least 3x), F_L after detachment at the weight of the plant and
// its carried soil within 5 %, nothing lost or created, and the pulled plant is the built one
// (its mass equals the build report's to round-off). Label slow: the build, the settling of a bed and
// the pull take a few minutes of one core.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

using plantdem::e2e::CliRun;

CliRun plantdem(const std::string& args) { return plantdem::e2e::run_plantdem(args); }

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(PullBuiltPlant, TheQuickRecipeBuildsAndPullsOutWithThePhasesAndTheHangingWeight) {
  const fs::path dir = fs::path(testing::TempDir()) / "pull_built_plant";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path recipe = fs::path(PLANTDEM_SOURCE_DIR) / "models" / "taro-quick.toml";
  const CliRun built = plantdem("build " + recipe.string() + " -o " + (dir / "plant.h5").string() + " --json " +
                                (dir / "plant.json").string());
  ASSERT_EQ(built.code, 0) << built.err;
  const CliRun pulled = plantdem("pull " + (dir / "plant.h5").string() + " --quick --speed 0.3 -o " +
                                 (dir / "run").string() + " --json " + (dir / "summary.json").string() +
                                 " --bed-cache " + PLANTDEM_TEST_BED_CACHE + " --threads 1");
  ASSERT_EQ(pulled.code, 0) << pulled.err;
  const nlohmann::json plant = read_json(dir / "plant.json");
  const nlohmann::json r = read_json(dir / "summary.json");
  ASSERT_TRUE(r["detached"].get<bool>()) << r["notes"].dump();
  EXPECT_TRUE(r["bond_ledger_consistent"].get<bool>());
  EXPECT_EQ(r["config"], "quick");
  // The built plant is the pulled one.
  const double plant_mass = r["plant_mass_kg"].get<double>();
  EXPECT_NEAR(plant_mass / plant["total_mass_kg"].get<double>(), 1.0, 1e-9);
  // Nothing lost or created.
  EXPECT_EQ(r["particles"]["start"], r["particles"]["end"]);
  EXPECT_EQ(r["particles"]["outside_trough"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(r["mass_kg"]["start"].get<double>(), r["mass_kg"]["end"].get<double>());
  // The step respects the bonds: at most the default 0.8 of the critical bond step (solver/timestep.hpp).
  EXPECT_LE(r["time_step_s"].get<double>(), 0.8 * r["bond_step_s"].get<double>() * (1.0 + 1e-12));
  // Order of the protocol.
  const double t_touch = r["t_touch_s"], t_start = r["t_pull_start_s"], t_slip = r["t_slip_stop_s"];
  const double t_peak = r["t_peak_s"], t_detach = r["t_detach_s"];
  EXPECT_GT(t_touch, 0.0);
  EXPECT_GE(t_start, t_touch);
  EXPECT_GT(t_slip, t_start);
  EXPECT_GT(r["F_C_N"].get<double>(), 0.0);
  EXPECT_GT(t_peak, t_start);
  EXPECT_LT(t_peak, t_detach);
  // Breakout peak well above the hanging weight, then F_L settles at that weight within 5 %.
  const double hang = r["hanging_weight_N"], f_hang = r["F_L_hang_N"], peak = r["F_L_peak_N"];
  EXPECT_GT(hang, 9.81 * plant_mass);
  EXPECT_GT(peak, 3.0 * hang);
  EXPECT_NEAR(f_hang, hang, 0.05 * hang);
  EXPECT_TRUE(fs::exists(dir / "run" / "sensors.csv"));
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "run" / "pull.png"));
  }
}

}  // namespace
