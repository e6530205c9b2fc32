// No verb writes over one of its inputs: for each verb, an output path that names one of its inputs (by
// another spelling, a hard or a symbolic link) is refused before any work with exit code 2 and one line
// on stderr naming the option, and the input is byte for byte what it was; so are two outputs that are
// one file and an output under a regular file. The check comes before any settling, pulling, building
// or simulation, which is why every case here is quick: the inputs need only be there, and the few the
// refusal must not even read are real files all the same (a compact plant, bench curves, a ledger).
// The verbs without inputs (synth-scan, effects) are shown refusing an output they cannot write.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "../unit/pull_fixtures.hpp"
#include "cli_runner.hpp"
#include "diagnosis/ledger.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using plantdem::e2e::slurp;
using plantdem::test::write_file;

namespace {

const fs::path kSource = PLANTDEM_SOURCE_DIR;

/// A fresh folder for one verb's cases.
fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("outputs", name); }

/// Every regular file under `dir` with its bytes: what a refused command must leave as it was.
std::map<fs::path, std::string> contents(const fs::path& dir) {
  std::map<fs::path, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[e.path()] = slurp(e.path());
  return out;
}

/// Runs `args`; expects exit 2, one line on stderr naming `option` (and `also`, when given), and the
/// folder `dir` exactly as it was: the input byte-identical, nothing written beside it.
void expect_refused(const std::string& args, const fs::path& dir, const std::string& option,
                    const std::string& also = "") {
  SCOPED_TRACE(args);
  const auto before = contents(dir);
  ASSERT_FALSE(before.empty());
  const auto r = plantdem::e2e::run_plantdem(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("plantdem: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(option), std::string::npos) << "names " << option << ": " << r.err;
  if (!also.empty()) {
    EXPECT_NE(r.err.find(also), std::string::npos) << r.err;
  }
  EXPECT_EQ(contents(dir), before) << "the folder changed";
}

/// `p` spelled another way: through "sub/..", then ".", which is the same file.
std::string respelled(const fs::path& p) {
  return (p.parent_path() / "sub" / ".." / "." / p.filename()).string();
}

/// A plant model file (the compact SYNTHETIC plant of the pull's tests).
fs::path write_plant(const fs::path& dir, const std::string& name = "plant.h5") {
  fs::create_directories(dir / "sub");
  plantdem::io::write_model(dir / name, plantdem::pull::compact_plant());
  return dir / name;
}

/// A SYNTHETIC bench CSV at `speed` m/s.
fs::path write_bench(const fs::path& dir, const std::string& name, double speed) {
  plantdem::test::SynthPull p;
  p.speed = speed;
  write_file(dir / name, plantdem::test::pull_csv(p, plantdem::test::bench_options(1)));
  return dir / name;
}

/// models/taro-quick.toml with its corm read from the model file `corm` instead of the sample scan.
fs::path write_recipe(const fs::path& dir, const fs::path& corm) {
  std::string text = slurp(kSource / "models" / "taro-quick.toml");
  const std::string scan_line = "scan = \"../scans/taro-mother-corm.stl\"";
  const auto at = text.find(scan_line);
  EXPECT_NE(at, std::string::npos) << "taro-quick.toml no longer names its scan so";
  text.replace(at, scan_line.size(), "model = \"" + corm.filename().string() + "\"");
  write_file(dir / "recipe.toml", text);
  return dir / "recipe.toml";
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(OutputsCli, MeshToModelKeepsTheScan) {
  const fs::path d = fresh_dir("mesh_to_model");
  fs::create_directories(d / "sub");
  fs::copy_file(kSource / "scans" / "taro-sister-corm-1.ply", d / "scan.ply");
  const std::string m = "mesh-to-model " + q(d / "scan.ply") + " -q -o " + q(d / "out" / "m.h5");
  fs::create_directories(d / "out");
  expect_refused(m + " --json " + respelled(d / "scan.ply"), d, "--json", "SCAN");
  expect_refused(m + " --clean-mesh " + respelled(d / "scan.ply"), d, "--clean-mesh");
  fs::create_hard_link(d / "scan.ply", d / "hard.ply");
  expect_refused(m + " --clean-mesh " + q(d / "hard.ply"), d, "--clean-mesh");
  // Two outputs that are one file, and a report under a regular file.
  expect_refused(m + " --json " + q(d / "out" / "m.h5"), d, "--json", "-o");
  expect_refused(m + " --json " + q(d / "scan.ply" / "r.json"), d, "--json", "not a folder");
  fs::remove_all(d);
}

TEST(OutputsCli, BuildKeepsTheRecipeAndTheCormModelItReads) {
  const fs::path d = fresh_dir("build");
  const fs::path corm = write_plant(d, "corm.h5");
  const fs::path recipe = write_recipe(d, corm);
  const std::string b = "build " + q(recipe) + " -q";
  expect_refused(b + " -o " + respelled(corm), d, "-o", "mother corm");
  expect_refused(b + " -o " + q(d / "plant.h5") + " --json " + respelled(recipe), d, "--json", "RECIPE");
  expect_refused(b + " -o " + q(d / "plant.h5") + " --json " + q(d / "plant.h5"), d, "--json");
  // An export beside the model would replace the recipe's corm: plant.h5's CSV beside it.
  fs::rename(corm, d / "plant.particles.csv");
  write_recipe(d, d / "plant.particles.csv");
  expect_refused(b + " -o " + q(d / "plant.h5"), d, "-o (export beside it)");
  fs::remove_all(d);
}

TEST(OutputsCli, LibraryKeepsTheLibraryAndTheCormModelItsRecipesRead) {
  const fs::path d = fresh_dir("library");
  fs::create_directories(d / "out");
  // The recipe reads out/m0001.h5, the file the library's first model would be.
  const fs::path corm = write_plant(d / "out", "m0001.h5");
  std::string recipe = slurp(write_recipe(d, corm));
  const auto at = recipe.find("model = \"m0001.h5\"");
  ASSERT_NE(at, std::string::npos);
  recipe.replace(at, 18, "model = \"out/m0001.h5\"");
  write_file(d / "recipe.toml", recipe);
  write_file(d / "lib.toml", "name = \"l\"\nrecipe = \"recipe.toml\"\nseed = 1\n\n[vary]\n\"scale\" = [1.0, 1.1]\n");
  expect_refused("library " + q(d / "lib.toml") + " -q -o " + q(d / "out"), d, "-o (model m0001)");
  expect_refused("library " + q(d / "lib.toml") + " -q -o " + respelled(d / "lib.toml"), d, "-o", "LIBRARY");
  fs::remove_all(d);
}

TEST(OutputsCli, BendKeepsItsModel) {
  const fs::path d = fresh_dir("bend");
  const fs::path plant = write_plant(d);
  fs::create_symlink(plant, d / "link.json");
  const std::string b = "bend " + q(plant) + " -q";
  expect_refused(b + " --json " + q(d / "link.json"), d, "--json", "INPUT");
  expect_refused(b + " --curve " + respelled(plant), d, "--curve");
  expect_refused(b + " --curve " + q(d / "c.csv") + " --json " + q(d / "sub" / ".." / "c.csv"), d, "--json");
  fs::remove_all(d);
}

TEST(OutputsCli, PullKeepsItsPlantBeforeAnyBedIsSettled) {
  const fs::path d = fresh_dir("pull");
  const fs::path plant = write_plant(d);
  const std::string p = "pull " + q(plant) + " --quick --threads 1 --bed-cache " + q(d / "beds");
  expect_refused(p + " -o " + q(d / "run") + " --json " + respelled(plant), d, "--json", "PLANT");
  expect_refused(p + " -o " + q(plant), d, "-o");
  // A plant kept in its run folder as run.h5, the file the run writes there.
  fs::create_directories(d / "run");
  fs::rename(plant, d / "run" / "run.h5");
  expect_refused("pull " + q(d / "run" / "run.h5") + " --quick --threads 1 --bed-cache " + q(d / "beds") + " -o " +
                     q(d / "run"),
                 d, "-o (run.h5 in it)");
  EXPECT_FALSE(fs::exists(d / "beds"));
  fs::remove_all(d);
}

TEST(OutputsCli, SynthBenchKeepsItsModel) {
  const fs::path d = fresh_dir("synth_bench");
  const fs::path plant = write_plant(d);
  const std::string s = "synth-bench --model " + q(plant) + " --quick --speed 0.3 --threads 1 --bed-cache " +
                        q(d / "beds") + " --cache " + q(d / "pulls");
  expect_refused(s + " -o " + q(d / "bench") + " --json " + respelled(plant), d, "--json", "--model");
  expect_refused(s + " -o " + q(plant), d, "-o");
  EXPECT_FALSE(fs::exists(d / "beds"));
  fs::remove_all(d);
}

TEST(OutputsCli, DiagnoseKeepsItsModelAndItsCurves) {
  const fs::path d = fresh_dir("diagnose");
  const fs::path plant = write_plant(d);
  const fs::path bench = write_bench(d, "bench.csv", 0.3);
  const std::string g = "diagnose --model " + q(plant) + " --measured " + q(bench) + " --quick --threads 1 --cache " +
                        q(d / "pulls") + " --bed-cache " + q(d / "beds");
  expect_refused(g + " --json " + respelled(bench), d, "--json", "--measured");
  expect_refused(g + " --json " + respelled(plant), d, "--json", "--model");
  fs::remove_all(d);
}

TEST(OutputsCli, AddEffectKeepsItsInputsAndRefusesAnOutputOntoTheLedger) {
  const fs::path d = fresh_dir("add_effect");
  const fs::path plant = write_plant(d);
  const fs::path bench = write_bench(d, "bench.csv", 0.3);
  write_file(d / "ledger.json", "{}\n");  // only its bytes matter: nothing may read or write it here
  const std::string a = "add-effect viscous_drag --model " + q(plant) + " --measured " + q(bench) +
                        " --quick --threads 1 --cache " + q(d / "pulls") + " --bed-cache " + q(d / "beds");
  expect_refused(a + " -o " + respelled(plant), d, "-o", "--model");
  expect_refused(a + " -o " + q(d / "p2.h5") + " --json " + respelled(bench), d, "--json", "--measured");
  // The ledger is appended to by design; the new model and the JSON must not be written over it.
  expect_refused(a + " -o " + q(d / "ledger.json"), d, "-o", "ledger");
  expect_refused(a + " -o " + q(d / "p2.h5") + " --json " + respelled(d / "ledger.json"), d, "--json", "ledger");
  expect_refused(a + " -o " + q(d / "p2.h5") + " --ledger " + respelled(plant), d, "--ledger", "--model");
  fs::remove_all(d);
}

TEST(OutputsCli, HistoryKeepsItsLedger) {
  const fs::path d = fresh_dir("history");
  fs::create_directories(d / "sub");
  using plantdem::diagnosis::LedgerEntry;
  LedgerEntry a{0, "plant.h5", "s0", "", "", {}, 6.0, 0.5, {{"0.3 m/s", 0.3, 6.0, 0.5}}, {"b.csv"},
                "2026-12-17T08:00:00Z", "c"};
  plantdem::diagnosis::append_to_ledger(d / "ledger.json", {a});
  const std::string h = "history " + q(d / "ledger.json");
  expect_refused(h + " --plot " + respelled(d / "ledger.json"), d, "--plot", "LEDGER");
  expect_refused(h + " --json " + respelled(d / "ledger.json"), d, "--json", "LEDGER");
  expect_refused(h + " --json " + q(d / "h.png") + " --plot " + q(d / "h.png"), d, "--plot");
  fs::remove_all(d);
}

TEST(OutputsCli, CompareKeepsItsRunsAndCurves) {
  const fs::path d = fresh_dir("compare");
  fs::create_directories(d / "run");
  fs::create_directories(d / "sub");
  plantdem::test::SynthPull p;
  write_file(d / "run" / "sensors.csv", plantdem::test::pull_csv(p, plantdem::test::sim_options()));
  const fs::path bench = write_bench(d, "bench.csv", 0.3);
  const std::string c = "compare " + q(d / "run") + " --measured " + q(bench);
  expect_refused(c + " --json " + respelled(bench), d, "--json", "--measured");
  expect_refused(c + " --json " + q(d / "run" / "sensors.csv"), d, "--json", "RUN_DIR");
  // The report folder is written anew as a whole: it must hold no input.
  expect_refused(c + " --report " + q(d / "run"), d, "--report");
  expect_refused(c + " --report " + q(d), d, "--report");
  fs::remove_all(d);
}

TEST(OutputsCli, CalibrateKeepsItsPlanAndItsEvaluations) {
  const fs::path d = fresh_dir("calibrate");
  fs::create_directories(d / "sub");
  fs::copy_file(kSource / "tests" / "data" / "paper_table5.csv", d / "table5.csv");
  expect_refused("calibrate --evaluations " + q(d / "table5.csv") + " --json " + respelled(d / "table5.csv"), d,
                 "--json", "--evaluations");
  write_bench(d, "bench.csv", 0.3);
  write_file(d / "plan.toml",
             "[model]\nsurrogate = \"analytic\"\n\n[measured]\nfiles = [\"bench.csv\"]\n\n[method]\n"
             "name = \"bobyqa\"\nmax_evaluations = 20\n\n[[parameter]]\nname = \"X1\"\nlower = 1.0e9\n"
             "upper = 1.2e10\n\n[output]\ndir = \"out\"\n");
  expect_refused("calibrate " + q(d / "plan.toml") + " -q --json " + respelled(d / "plan.toml"), d, "--json", "PLAN");
  expect_refused("calibrate " + q(d / "plan.toml") + " -q --json " + respelled(d / "bench.csv"), d, "--json",
                 "[measured]");
  // The plan's output folder is the plan file itself.
  std::string plan = slurp(d / "plan.toml");
  plan.replace(plan.find("dir = \"out\""), 11, "dir = \"plan.toml\"");
  write_file(d / "plan.toml", plan);
  expect_refused("calibrate " + q(d / "plan.toml") + " -q", d, "[output]");
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

TEST(OutputsCli, ModulusKeepsItsCurve) {
  const fs::path d = fresh_dir("modulus");
  fs::create_directories(d / "sub");
  write_file(d / "bend.csv", "deflection_mm,force_N\n0,0\n0.1,1\n0.2,2\n0.3,3\n0.4,4\n0.5,4.5\n");
  expect_refused("modulus " + q(d / "bend.csv") + " --span 40 --diameter 12 --wall 2 --json " +
                     respelled(d / "bend.csv"),
                 d, "--json", "CSV");
  fs::remove_all(d);
}

TEST(OutputsCli, RunKeepsItsScenarioAndTheFilesItReads) {
  const fs::path d = fresh_dir("run");
  fs::create_directories(d / "sub");
  const std::string scenario =
      "[simulation]\nduration = 0.001\n[[materials]]\nname = \"soil\"\ndensity = 2600.0\nyoungs_modulus = 7.5e7\n"
      "poisson_ratio = 0.3\n[default_interaction]\nrestitution = 0.5\nstatic_friction = 0.3\n[[particles]]\n"
      "material = \"soil\"\nradius = 0.004\nposition = [0.0, 0.0, 0.01]\n";
  write_file(d / "case.toml", scenario);
  const std::string r = "run " + q(d / "case.toml");
  expect_refused(r + " -o " + q(d / "out") + " --json " + respelled(d / "case.toml"), d, "--json", "SCENARIO");
  expect_refused(r + " -o " + respelled(d / "case.toml"), d, "-o", "SCENARIO");
  // A model file the scenario reads, kept in the run folder under the name of the run's own file.
  fs::create_directories(d / "out");
  plantdem::io::write_model(d / "out" / "run.h5", plantdem::pull::compact_plant());
  write_file(d / "case.toml", "model_files = [\"out/run.h5\"]\n" + scenario);
  expect_refused(r + " -o " + q(d / "out"), d, "-o (run.h5 in it)");
  fs::remove_all(d);
}

TEST(OutputsCli, SynthScanRefusesAnOutputItCannotWrite) {
  const fs::path d = fresh_dir("synth_scan");
  write_file(d / "file.txt", "a regular file, not a folder\n");
  expect_refused("synth-scan --preset sister2 --resolution 8 -o " + q(d / "file.txt" / "scan.stl"), d, "-o",
                 "not a folder");
  expect_refused("synth-scan --preset sister2 --resolution 8 -o " + q(d / "nowhere" / "scan.stl"), d, "-o",
                 "does not exist");
  fs::remove_all(d);
}

TEST(OutputsCli, EffectsRefusesAnOutputItCannotWrite) {
  const fs::path d = fresh_dir("effects");
  write_file(d / "file.txt", "a regular file, not a folder\n");
  expect_refused("effects --json " + q(d / "file.txt" / "effects.json"), d, "--json", "not a folder");
  fs::create_directories(d / "folder");
  expect_refused("effects --json " + q(d / "folder"), d, "--json", "names a folder");
  fs::remove_all(d);
}
