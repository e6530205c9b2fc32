// `plantdem calibrate` as a user meets it, on the closed-form SYNTHETIC surrogate curves
// (calibration/surrogate.hpp; truth: the paper's calibrated set): a BOBYQA plan ends with its tables,
// JSON and plots and reports the inert X5 as not identified; a rerun resumes from the evaluations file
// and gives the same JSON; `mpirun -np 2` gives the serial JSON byte for byte; bad plans end in one line
// naming the plan and the fix with nothing written; `--evaluations` still reproduces the paper's Table 5.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "calibration/surrogate.hpp"
#include "cli_runner.hpp"

namespace fs = std::filesystem;

namespace {

using plantdem::e2e::run_shell;
using plantdem::e2e::slurp;

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("calibrate", name); }

const std::map<std::string, double> kTruth = {{"X1", 8.15e9}, {"X2", 1.22e9}, {"X3", 6.65e6}, {"X4", 1.18e5}, {"X5", 4.15e6}};

/// Bench files at 0.2 and 0.4 m/s and a small BOBYQA plan over X1, X3, X4 and the inert X5.
fs::path make_plan(const fs::path& dir, const std::string& extra_params = "", const std::string& method = "bobyqa",
                   const std::string& measured_extra = "") {
  for (double v : {0.2, 0.4})
    plantdem::calibration::write_surrogate_bench(kTruth, v, dir / ("bench_" + std::to_string(int(v * 10 + 0.5)) + ".csv"));
  const fs::path plan = dir / "plan.toml";
  std::ofstream o(plan);
  o << "[model]\nsurrogate = \"analytic\"\n\n[measured]\nfiles = [\"bench_2.csv\", \"bench_4.csv\"]\n" << measured_extra
    << "\n[method]\nname = \"" << method << "\"\n" << (method == "bobyqa" ? "max_evaluations = 60\n" : "")
    << "\n[[parameter]]\nname = \"X1\"\nlower = 1.0e9\nupper = 1.2e10\n"
       "[[parameter]]\nname = \"X3\"\nlower = 5.0e5\nupper = 1.0e7\n"
       "[[parameter]]\nname = \"X4\"\nlower = 1.0e4\nupper = 1.6e5\n"
       "[[parameter]]\nname = \"X5\"\nlower = 1.0e5\nupper = 1.0e7\n"
    << extra_params << "\n[output]\ndir = \"out\"\n";
  return plan;
}

std::string exe() { return PLANTDEM_EXE; }

}  // namespace

TEST(CalibrateCli, BobyqaPlanWritesTablesJsonAndPlotsAndFlagsTheInertParameter) {
  const auto d = fresh_dir("bobyqa");
  const auto plan = make_plan(d);
  const auto r =
      run_shell(exe() + " calibrate " + plan.string() + " --json " + (d / "summary.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  EXPECT_EQ(slurp(d / "summary.json"), slurp(d / "out" / "results.json"));
  EXPECT_EQ(j["method"], "bobyqa");
  // Truth within 10 % for the identifiable parameters; mean r >= 0.95.
  EXPECT_GE(j["optimum"]["R_C"].get<double>() * 0.5 + j["optimum"]["R_L"].get<double>() * 0.5, 0.95);
  for (const char* p : {"X1", "X3", "X4"})
    EXPECT_NEAR(j["optimum"]["params"][p].get<double>() / kTruth.at(p), 1.0, 0.10) << p;
  EXPECT_TRUE(j["optimum"]["params"]["X5"].is_null());
  EXPECT_NE(r.out.find("X5 = not identified"), std::string::npos) << r.out;
  // Table-5-like CSV: one row per evaluation.
  const std::string csv = slurp(d / "out" / "results.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "run,X1,X3,X4,X5,F_C,R_C,F_L,R_L,NRMSE_C,NRMSE_L,index");
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), j["evaluations"].get<std::size_t>() + 1);
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    ASSERT_EQ(j["plots"].size(), 1u);
    EXPECT_GT(fs::file_size(d / "out" / j["plots"][0].get<std::string>()), 1000u);
  }
}

TEST(CalibrateCli, ARerunResumesFromTheEvaluationsFileWithTheSameResult) {
  const auto d = fresh_dir("resume");
  const auto plan = make_plan(d, "", "steepest_ascent");
  const auto a = run_shell(exe() + " calibrate " + plan.string());
  ASSERT_EQ(a.code, 0) << a.err;
  const std::string first = slurp(d / "out" / "results.json");
  const auto b = run_shell(exe() + " calibrate " + plan.string());
  ASSERT_EQ(b.code, 0) << b.err;
  const auto j = nlohmann::json::parse(first);
  // Every evaluation of the second run comes from the first run's file.
  EXPECT_NE(b.out.find("(" + std::to_string(j["evaluations"].get<int>()) + " evaluations from an earlier run)"),
            std::string::npos)
      << b.out;
  EXPECT_EQ(slurp(d / "out" / "results.json"), first);
  ASSERT_TRUE(fs::exists(d / "out" / "table5.csv"));
  EXPECT_EQ(slurp(d / "out" / "table5.csv").substr(0, 33), "step,X1,X3,X4,X5,F_C,R_C,F_L,R_L\n");
}

TEST(CalibrateCli, MpiTaskFarmGivesTheSerialJson) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not installed";
  const auto d = fresh_dir("mpi");
  const fs::path serial = d / "serial", farm = d / "farm";
  fs::create_directories(serial);
  fs::create_directories(farm);
  const auto ps = make_plan(serial), pf = make_plan(farm);
  const auto a = run_shell(exe() + " calibrate -q " + ps.string());
  ASSERT_EQ(a.code, 0) << a.err;
  const auto b = run_shell(
      // ASAN_OPTIONS: under AddressSanitizer, Open MPI's components leak at MPI_Finalize and are
      // unloaded before LeakSanitizer reports, so no suppression can name them; the ranks run without
      // the leak check (the other checks stay on). Nothing in other builds.
      "ASAN_OPTIONS=detect_leaks=0 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
      "OMPI_MCA_rmaps_base_oversubscribe=1 mpirun -np 2 " +
      exe() + " calibrate -q " + pf.string());
  ASSERT_EQ(b.code, 0) << b.err;
  if (b.err.find("built without MPI") != std::string::npos) GTEST_SKIP() << "plantdem built without MPI";
  // The plan paths differ; everything else is the same to the last digit.
  auto j1 = nlohmann::json::parse(slurp(serial / "out" / "results.json"));
  auto j2 = nlohmann::json::parse(slurp(farm / "out" / "results.json"));
  j1.erase("plan");
  j2.erase("plan");
  EXPECT_EQ(j1.dump(), j2.dump());
  EXPECT_EQ(slurp(serial / "out" / "results.csv"), slurp(farm / "out" / "results.csv"));
}

TEST(CalibrateCli, BadPlansStopBeforeAnySimulationWithOneLine) {
  struct Case {
    std::string name, params, measured, expect;
  };
  const std::vector<Case> cases = {
      {"lohi", "[[parameter]]\nname = \"X2\"\nlower = 1.4e9\nupper = 6e8\n", "", "lower 1.4e+09 is not below upper 6e+08"},
      {"unknown", "[[parameter]]\nname = \"X7\"\nlower = 1\nupper = 2\n", "", "unknown parameter 'X7'; use one of: X1"},
      {"condition", "", "speeds = [0.2, 0.3]\n", "no measured curve at 0.3 m/s"},
  };
  for (const auto& c : cases) {
    const auto d = fresh_dir("bad_" + c.name);
    const auto plan = make_plan(d, c.params, "bobyqa", c.measured);
    const auto r = run_shell(exe() + " calibrate " + plan.string() + " --json " + (d / "s.json").string());
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(plan.string()), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << c.name;
    EXPECT_FALSE(fs::exists(d / "s.json")) << c.name;
  }
}

TEST(CalibrateCli, EvaluationsOfTable5StillGiveThePapersOptimum) {
  const auto d = fresh_dir("table5");
  const fs::path csv = fs::path(PLANTDEM_SOURCE_DIR) / "tests" / "data" / "paper_table5.csv";
  const auto r =
      run_shell(exe() + " calibrate --evaluations " + csv.string() + " --json " + (d / "t5.json").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "t5.json"));
  // The paper's optimum: step 6.3-6.45 and X1 = 8.15e9 N/m^3 within 1.5 %.
  EXPECT_GE(j["optimum"]["step"].get<double>(), 6.3);
  EXPECT_LE(j["optimum"]["step"].get<double>(), 6.45);
  EXPECT_NEAR(j["optimum"]["params"]["X1"].get<double>() / 8.15e9, 1.0, 0.015);
}
