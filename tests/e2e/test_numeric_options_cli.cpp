// Numeric options are checked for finiteness and range before the work they steer: each bad value ends
// in exit code 2 and one line naming the option, the value and the allowed range, with nothing written
// (no model, no run folder, no settled bed). The values are the ones that cost most when they got
// through: a voxel or remeshing edge a thousand times too fine, a fill overshoot of NaN, a pull at
// 10^6 m/s, plates that start outside the trough, a time-shift search of 10^9 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "../unit/pull_fixtures.hpp"
#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using plantdem::test::write_file;

namespace {

const fs::path kSource = PLANTDEM_SOURCE_DIR;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// Runs `args`; expects exit 2 and one line holding every piece of `pieces` (the option, the value,
/// the range), and `dir` holding nothing new.
void expect_refused(const std::string& args, const fs::path& dir, const std::vector<std::string>& pieces) {
  SCOPED_TRACE(args);
  std::size_t before = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) before += e.is_regular_file() || e.is_directory();
  const auto r = plantdem::e2e::run_plantdem(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& p : pieces) EXPECT_NE(r.err.find(p), std::string::npos) << "'" << p << "' in " << r.err;
  std::size_t after = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) after += e.is_regular_file() || e.is_directory();
  EXPECT_EQ(after, before) << "something was written";
}

/// A folder with the sample scan of a sister corm and a compact plant model.
fs::path inputs(const std::string& name) {
  const fs::path d = plantdem::e2e::fresh_dir("numeric", name);
  fs::copy_file(kSource / "scans" / "taro-sister-corm-1.ply", d / "scan.ply");
  plantdem::io::write_model(d / "plant.h5", plantdem::pull::compact_plant());
  return d;
}

}  // namespace

TEST(NumericOptionsCli, MeshToModelLengthsAndOvershoot) {
  const fs::path d = inputs("mesh_to_model");
  const std::string m = "mesh-to-model " + q(d / "scan.ply") + " -q -o " + q(d / "m.h5");
  expect_refused(m + " --voxel -1", d, {"--voxel", "-1 mm", "[0, inf)"});
  expect_refused(m + " --voxel nan", d, {"--voxel", "nan", "[0, inf)"});
  expect_refused(m + " --target-edge inf", d, {"--target-edge", "inf", "[0, inf)"});
  expect_refused(m + " --overshoot nan", d, {"--overshoot", "nan", "[0, 0.5]"});
  expect_refused(m + " --overshoot -0.1", d, {"--overshoot", "-0.1", "[0, 0.5]"});
  expect_refused(m + " --overshoot 0.7", d, {"--overshoot", "0.7", "[0, 0.5]"});
  // Against the scan's size (a few centimetres): a voxel of 1 um or 30 mm, a remeshing edge of 1 um.
  expect_refused(m + " --voxel 0.001", d, {"--voxel", "0.001 mm", "outside the range", "scan.ply", "/ 400"});
  expect_refused(m + " --voxel 30", d, {"--voxel", "30 mm", "outside the range", "/ 20"});
  expect_refused(m + " --target-edge 0.001", d, {"--target-edge", "0.001 mm", "outside the range", "/ 500"});
  fs::remove_all(d);
}

TEST(NumericOptionsCli, PullSpeedAndGapBeforeAnyBed) {
  const fs::path d = inputs("pull");
  const std::string p = "pull " + q(d / "plant.h5") + " --quick --threads 1 --bed-cache " + q(d / "beds") + " -o " +
                        q(d / "run");
  expect_refused(p + " --speed 1e6", d, {"--speed", "1e6 m/s", "(0, 5] m/s"});
  expect_refused(p + " --speed 0.3 --gap -0.001", d, {"--gap", "-0.001", "0 or positive"});
  expect_refused(p + " --speed 0.3 --gap nan", d, {"--gap", "nan"});
  expect_refused(p + " --speed 0.3 --gap 10", d, {"--gap", "10 m", "allowed range [0,", "trough"});
  // --set: a model parameter outside the paper's range, an unknown name, no value.
  expect_refused(p + " --speed 0.3 --set X4=-5", d, {"--set", "X4 = -5 Pa", "[10000, 160000] Pa"});
  expect_refused(p + " --speed 0.3 --set Q9=1", d, {"--set", "unknown model parameter 'Q9'", "X4"});
  expect_refused(p + " --speed 0.3 --set X4", d, {"--set", "'X4' is not NAME=VALUE"});
  expect_refused("synth-bench --model " + q(d / "plant.h5") + " --quick --speed 0.3,1e6 --threads 1 --bed-cache " +
                     q(d / "beds") + " --cache " + q(d / "pulls") + " -o " + q(d / "bench"),
                 d, {"--speed", "1e6 m/s", "(0, 5] m/s"});
  fs::remove_all(d);
}

TEST(NumericOptionsCli, BendSpeedTooFastForAQuasiStaticTest) {
  const fs::path d = inputs("bend");
  expect_refused("bend " + q(kSource / "models" / "taro-quick.toml") + " -q --speed 1e9 --json " + q(d / "b.json"), d,
                 {"--speed", "1e+09 mm/min", "allowed range (0,", "first bending periods"});
  fs::remove_all(d);
}

TEST(NumericOptionsCli, CompareMaxShiftBoundedByTheCurves) {
  const fs::path d = plantdem::e2e::fresh_dir("numeric", "compare");
  fs::create_directories(d / "run");
  plantdem::test::SynthPull p;
  write_file(d / "run" / "sensors.csv", plantdem::test::pull_csv(p, plantdem::test::sim_options()));
  write_file(d / "bench.csv", plantdem::test::pull_csv(p, plantdem::test::bench_options(1)));
  const std::string c = "compare " + q(d / "run") + " --measured " + q(d / "bench.csv") + " --json " + q(d / "c.json");
  expect_refused(c + " --max-shift 1e9", d, {"--max-shift", "1e+09 s", "longer than the longest curve", "allowed range [0,"});
  expect_refused(c + " --max-shift nan", d, {"--max-shift", "nan"});
  expect_refused(c + " --max-shift -1", d, {"--max-shift", "-1 s"});
  fs::remove_all(d);
}
