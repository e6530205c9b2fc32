// The calibration machinery (calibration/) on the closed-form SYNTHETIC surrogate curves of
// calibration/surrogate.hpp, whose true parameters are known and whose X5 has no effect at all: plan
// checks, the four methods, identifiability, and resume after an interruption.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "calibration/evaluator.hpp"
#include "calibration/farm.hpp"
#include "calibration/methods.hpp"
#include "calibration/plan.hpp"
#include "calibration/surrogate.hpp"
#include "solver/error.hpp"

namespace fs = std::filesystem;
using namespace plantdem;
using namespace plantdem::calibration;

namespace {

// The truth: the paper's calibrated set (section 3.1.2).
const std::map<std::string, double> kTruth = {{"X1", 8.15e9}, {"X2", 1.22e9}, {"X3", 6.65e6}, {"X4", 1.18e5}, {"X5", 4.15e6}};

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("plantdem_calibration_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& f, const std::string& text) {
  std::ofstream o(f);
  o << text;
}

/// Bench files of the truth at the given speeds, and a plan around them.
fs::path make_plan(const fs::path& dir, const std::string& method_and_params, std::vector<double> speeds = {0.2, 0.4}) {
  std::string files;
  for (double v : speeds) {
    const std::string name = "bench_" + std::to_string(static_cast<int>(std::lround(v * 10))) + ".csv";
    write_surrogate_bench(kTruth, v, dir / name);
    files += (files.empty() ? "\"" : ", \"") + name + "\"";
  }
  const fs::path plan = dir / "plan.toml";
  write(plan, "[model]\nsurrogate = \"analytic\"\n\n[measured]\nfiles = [" + files + "]\n\n" + method_and_params +
                  "\n[output]\ndir = \"out\"\n");
  return plan;
}

std::string expect_input_error(const fs::path& plan, const std::vector<ParamInfo>& cat = surrogate_params()) {
  try {
    load_plan(plan, cat);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << plan;
  return "";
}

const char* kBobyqaAll = R"([method]
name = "bobyqa"
max_evaluations = 150

[[parameter]]
name = "X1"
lower = 1.0e9
upper = 1.2e10
[[parameter]]
name = "X2"
lower = 5.0e8
upper = 1.5e9
[[parameter]]
name = "X3"
lower = 5.0e5
upper = 1.0e7
[[parameter]]
name = "X4"
lower = 1.0e4
upper = 1.6e5
[[parameter]]
name = "X5"
lower = 1.0e5
upper = 1.0e7
)";

/// A curve model that counts its jobs and fails after a set number (an interrupted calibration).
class CountingModel : public CurveModel {
 public:
  mutable std::size_t jobs = 0;
  std::size_t fail_after = SIZE_MAX;
  std::vector<analysis::Recording> run(const std::vector<Job>& batch) const override {
    if (jobs + batch.size() > fail_after) throw StageError("test", "interrupted");
    jobs += batch.size();
    return inner.run(batch);
  }
  std::string key() const override { return inner.key(); }
  SurrogateModel inner;
};

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Bad plans: one InputError naming the plan line and the fix, before anything runs.

TEST(CalibrationPlan, LowerAboveUpperNamesTheLineAndTheFix) {
  const auto d = fresh_dir("lohi");
  const auto plan = make_plan(d, "[method]\nname = \"bobyqa\"\n\n[[parameter]]\nname = \"X1\"\nlower = 9e9\nupper = 2e9\n"
                                 "[[parameter]]\nname = \"X3\"\nlower = 1e6\nupper = 9e6\n");
  const std::string msg = expect_input_error(plan);
  EXPECT_NE(msg.find("plan.toml:12 [parameter] lower"), std::string::npos) << msg;  // X1's lower key
  EXPECT_NE(msg.find("lower 9e+09 is not below upper 2e+09"), std::string::npos) << msg;
  EXPECT_NE(msg.find("swap them"), std::string::npos) << msg;
}

TEST(CalibrationPlan, UnknownParameterListsTheKnownNames) {
  const auto d = fresh_dir("unknown");
  const auto plan = make_plan(d, "[method]\nname = \"bobyqa\"\n\n[[parameter]]\nname = \"X9\"\nlower = 1\nupper = 2\n");
  const std::string msg = expect_input_error(plan);
  EXPECT_NE(msg.find("unknown parameter 'X9'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("use one of: X1, X2, X3, X4, X5"), std::string::npos) << msg;
}

TEST(CalibrationPlan, AConditionWithoutMeasuredCurveIsRefused) {
  const auto d = fresh_dir("cond");
  const auto plan = make_plan(d, "[method]\nname = \"bobyqa\"\n\n[[parameter]]\nname = \"X1\"\nlower = 1e9\nupper = 9e9\n"
                                 "[[parameter]]\nname = \"X3\"\nlower = 1e6\nupper = 9e6\n");
  // The same plan asking for 0.5 m/s, which no measured file has.
  std::string text;
  {
    std::ifstream in(plan);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  const auto pos = text.find("]\n\n[method]");
  text.insert(pos + 1, "\nspeeds = [0.2, 0.5]");
  write(plan, text);
  const std::string msg = expect_input_error(plan);
  EXPECT_NE(msg.find("[measured] speeds"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no measured curve at 0.5 m/s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("# pull_speed_m_s = 0.5"), std::string::npos) << msg;
}

TEST(CalibrationPlan, PlackettBurmanRefusesMoreThanTenFactors) {
  const auto d = fresh_dir("pb11");
  std::vector<ParamInfo> cat;
  std::string params;
  for (int i = 1; i <= 11; ++i) {
    cat.push_back({"P" + std::to_string(i), "-", 0.0, 1.0, 0.5});
    params += "[[parameter]]\nname = \"P" + std::to_string(i) + "\"\nlower = 0.1\nupper = 0.9\n";
  }
  const auto plan = make_plan(d, "[method]\nname = \"plackett_burman\"\n\n" + params);
  const std::string msg = expect_input_error(plan, cat);
  EXPECT_NE(msg.find("[method]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at most 10 factors"), std::string::npos) << msg;
  EXPECT_NE(msg.find("drop factors to 10 or fewer"), std::string::npos) << msg;
}

TEST(CalibrationPlan, RangeOutsideThePhysicalRangeAndUnknownKeysAreRefused) {
  const auto d = fresh_dir("phys");
  auto plan = make_plan(d, "[method]\nname = \"bobyqa\"\n\n[[parameter]]\nname = \"X1\"\nlower = 1e8\nupper = 9e9\n"
                           "[[parameter]]\nname = \"X3\"\nlower = 1e6\nupper = 9e6\n");
  EXPECT_NE(expect_input_error(plan).find("leaves the physical range"), std::string::npos);
  plan = make_plan(d, "[method]\nname = \"bobyqa\"\nmax_evaluation = 10\n\n[[parameter]]\nname = \"X1\"\nlower = 1e9\n"
                      "upper = 9e9\n[[parameter]]\nname = \"X3\"\nlower = 1e6\nupper = 9e6\n");
  EXPECT_NE(expect_input_error(plan).find("unknown key 'max_evaluation'"), std::string::npos);
}

TEST(CalibrationPlan, SingleFactorDefaultsToTable4) {
  const auto d = fresh_dir("t4");
  const Plan p = load_plan(make_plan(d, "[method]\nname = \"single_factor\"\n"), surrogate_params());
  ASSERT_EQ(p.params.size(), 5u);
  // Paper Table 4: six levels per factor; fixed X1 read as 8.0e9 (printed 0.8e9).
  for (const auto& q : p.params) EXPECT_EQ(q.levels.size(), 6u) << q.name;
  EXPECT_DOUBLE_EQ(p.params[0].fixed, 8.0e9);
  EXPECT_DOUBLE_EQ(p.params[2].levels[3], 6.5e6);
  EXPECT_DOUBLE_EQ(p.params[4].fixed, 6.0e6);
  EXPECT_EQ(p.conditions.size(), 2u);
}

TEST(CalibrationPlan, SingleFactorLevelsFromTheMethodSpanEachRange) {
  const auto d = fresh_dir("levels");
  const Plan p = load_plan(make_plan(d, "[method]\nname = \"single_factor\"\nlevels = 3\n\n[[parameter]]\nname = \"X3\"\n"
                                        "lower = 1e6\nupper = 9e6\n[[parameter]]\nname = \"X4\"\nlevels = [2e4, 9e4]\n"),
                           surrogate_params());
  ASSERT_EQ(p.params.size(), 2u);
  // Three equal levels over X3's range; X4 keeps its own, and its range is their span.
  EXPECT_EQ(p.params[0].levels, (std::vector<double>{1e6, 5e6, 9e6}));
  EXPECT_EQ(p.params[1].levels, (std::vector<double>{2e4, 9e4}));
  EXPECT_EQ(p.params[1].lower, 2e4);
  EXPECT_EQ(p.params[1].upper, 9e4);
  // Fixed values default to the model's own (the paper's X3 = 6.65e6), inside the range.
  EXPECT_EQ(p.params[0].fixed, 6.65e6);
}

// ---------------------------------------------------------------------------------------------------
// Known answers on the surrogate.

// A budget too small to get far from a corner (one parameter, so COBYLA): the identifiability check's
// probe a tenth of a range towards the truth scores above the optimizer's last point, so it must become
// the optimum. The invariant: the reported optimum is the best point the run evaluated.
TEST(CalibrationMethods, BobyqaNeverReportsAPointWorseThanAProbeOfItsCheck) {
  const auto d = fresh_dir("bobyqa_probe");
  const Plan plan = load_plan(make_plan(d, R"([method]
name = "bobyqa"
max_evaluations = 4
initial_step = 0.02

[[parameter]]
name = "X3"
lower = 5.0e5
upper = 1.0e7
start = 5.0e5
)"),
                              surrogate_params());
  Farm farm(false);
  SurrogateModel model;
  Evaluator ev(plan, model, farm, {});
  const MethodResult r = run_bobyqa(ev);
  ASSERT_TRUE(r.optimum);
  // Each probe up the slope wins, so the check re-centres twice and the third win is taken without a
  // new check: 4 optimizer points (5e5 ... 1.07e6), then the probes 2.02e6, 2.97e6 and 3.92e6 (each
  // probe down the slope is a point already evaluated).
  EXPECT_EQ(r.result["recentred_on_probe"].get<int>(), 3);
  EXPECT_TRUE(r.result.value("sensitivity_one_step_away", false));
  EXPECT_EQ(ev.all().size(), 7u);
  double best = -1e300;
  for (const auto& e : ev.all()) best = std::max(best, e.index);
  EXPECT_EQ(r.optimum->index, best);
}

TEST(CalibrationMethods, BobyqaRecoversTheIdentifiableParametersAndFlagsTheFlatOne) {
  const auto d = fresh_dir("bobyqa");
  const Plan plan = load_plan(make_plan(d, kBobyqaAll), surrogate_params());
  Farm farm(false);
  SurrogateModel model;
  Evaluator ev(plan, model, farm, {});
  const MethodResult r = run_bobyqa(ev);
  ASSERT_TRUE(r.optimum);
  // From the middle of Table 3's ranges: mean r >= 0.95 (the calibration's acceptance level) and each
  // identifiable parameter within 10 % of the truth.
  EXPECT_GE(r.optimum->index, 0.95);
  ASSERT_EQ(r.sensitivity.size(), 5u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& name = plan.params[i].name;
    EXPECT_TRUE(r.sensitivity[i].identifiable) << name << " sensitivity " << r.sensitivity[i].delta_index;
    EXPECT_NEAR(r.optimum->x[i] / kTruth.at(name), 1.0, 0.10) << name << " = " << r.optimum->x[i];
  }
  // X5 does not enter the surrogate: its index change is exactly zero, so it is reported as flat.
  EXPECT_FALSE(r.sensitivity[4].identifiable);
  EXPECT_EQ(r.sensitivity[4].delta_index, 0.0);
  const auto j = result_json(ev, r);
  EXPECT_TRUE(j["optimum"]["params"]["X5"].is_null());
  EXPECT_EQ(j["optimum"]["unidentified"], nlohmann::json::array({"X5"}));
  // The budget holds: at most max_evaluations optimizer points plus 2n neighbours of the check.
  EXPECT_LE(ev.all().size(), static_cast<std::size_t>(plan.max_evaluations) + 10);
  EXPECT_EQ(ev.simulations(), ev.all().size() * 2);
}

TEST(CalibrationMethods, SteepestAscentFindsTheStepOfATruthOnItsLine) {
  // The paper's Plackett-Burman ranges: the truth (the paper's own optimum) sits at step ~6.37 of an
  // 11-step climb from the lower to the upper set (eq 22).
  const auto d = fresh_dir("sa");
  const Plan plan = load_plan(make_plan(d, R"([method]
name = "steepest_ascent"
steps = 11
[[parameter]]
name = "X1"
lower = 6.0e9
upper = 1.0e10
[[parameter]]
name = "X2"
lower = 9.0e8
upper = 1.5e9
[[parameter]]
name = "X3"
lower = 4.5e6
upper = 8.5e6
[[parameter]]
name = "X4"
lower = 7.0e4
upper = 1.6e5
[[parameter]]
name = "X5"
lower = 2.0e6
upper = 6.0e6
)"),
                              surrogate_params());
  Farm farm(false);
  SurrogateModel model;
  Evaluator ev(plan, model, farm, {});
  const MethodResult r = run_steepest_ascent(ev);
  ASSERT_TRUE(r.optimum_step);
  // The fitted polynomials peak within half a step of the truth's step (fit error of 11 points).
  EXPECT_NEAR(*r.optimum_step, 6.37, 0.5);
  EXPECT_GE(r.optimum->index, 0.99);
  // eq 22 at the optimum step.
  const double x = *r.optimum_step;
  EXPECT_NEAR(r.optimum->x[0], 6.0e9 + (x - 1) * 0.4e9, 1.0);
  EXPECT_TRUE(r.result["fits"]["R_C"]["cubic"]["r_squared"].get<double>() > 0.5);
  EXPECT_EQ(ev.all().front().x[0], 6.0e9);
}

TEST(CalibrationMethods, PlackettBurmanEffectsDoNotChangeWithAnInertFactor) {
  // X5 does not enter the surrogate. Adding it as a fourth factor fills one more column of the same 12
  // runs, so every run's response, and with them the effects of X1, X3 and X4, must stay the same to the
  // last digit; only the error estimate loses a dummy column (8 -> 7).
  const std::string three = R"([method]
name = "plackett_burman"
[[parameter]]
name = "X1"
lower = 6.0e9
upper = 1.0e10
[[parameter]]
name = "X3"
lower = 4.5e6
upper = 8.5e6
[[parameter]]
name = "X4"
lower = 7.0e4
upper = 1.6e5
)";
  const std::string x5 = "[[parameter]]\nname = \"X5\"\nlower = 2.0e6\nupper = 6.0e6\n";
  Farm farm(false);
  SurrogateModel model;
  const auto d3 = fresh_dir("pb3"), d4 = fresh_dir("pb4");
  const Plan p3 = load_plan(make_plan(d3, three), surrogate_params());
  const Plan p4 = load_plan(make_plan(d4, three + x5), surrogate_params());
  Evaluator e3(p3, model, farm, {}), e4(p4, model, farm, {});
  const MethodResult r3 = run_plackett_burman(e3), r4 = run_plackett_burman(e4);
  // 12 runs; with 3 factors some runs share their levels (2^3 = 8 corners) and are simulated once.
  EXPECT_EQ(r4.result["runs"].size(), 12u);
  EXPECT_EQ(e3.all().size(), 8u);
  EXPECT_EQ(r3.result["dummy_columns"], 8);
  EXPECT_EQ(r4.result["dummy_columns"], 7);
  for (const char* resp : {"R_C", "R_L", "index"}) {
    const auto &a = r3.result["effects"][resp], &b = r4.result["effects"][resp];
    ASSERT_EQ(a.size(), 3u);
    ASSERT_EQ(b.size(), 4u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(a[k]["name"], b[k]["name"]);
      EXPECT_EQ(a[k]["effect"].get<double>(), b[k]["effect"].get<double>()) << resp << " " << a[k]["name"];
    }
  }
  // The design is the screen of the real factors: X1 (the clamp curve's rise) moves R_C far beyond the
  // rounding of the sums.
  EXPECT_GT(std::fabs(r4.result["effects"]["R_C"][0]["effect"].get<double>()), 1e-6);
}

TEST(CalibrationMethods, SingleFactorSweepsTable4AndFindsX5Flat) {
  const auto d = fresh_dir("sf");
  const Plan plan = load_plan(make_plan(d, "[method]\nname = \"single_factor\"\n"), surrogate_params());
  Farm farm(false);
  SurrogateModel model;
  Evaluator ev(plan, model, farm, {});
  const MethodResult r = run_single_factor(ev);
  // 5 factors x 6 levels; the fixed set recurs as a level of X1 (8e9), X2, X3, X4 and X5 (6e6): those
  // repeats are one point, evaluated once.
  EXPECT_EQ(ev.all().size(), 26u);
  ASSERT_EQ(r.sensitivity.size(), 5u);
  EXPECT_EQ(r.sensitivity[4].delta_index, 0.0);
  EXPECT_FALSE(r.sensitivity[4].identifiable);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(r.sensitivity[i].identifiable) << plan.params[i].name;
}

// ---------------------------------------------------------------------------------------------------
// Resume.

TEST(CalibrationResume, AnInterruptedCalibrationEndsAsAnUninterruptedOne) {
  const auto d = fresh_dir("resume");
  const std::string small = R"([method]
name = "bobyqa"
max_evaluations = 30
[[parameter]]
name = "X1"
lower = 1.0e9
upper = 1.2e10
[[parameter]]
name = "X3"
lower = 5.0e5
upper = 1.0e7
)";
  Farm farm(false);
  // Uninterrupted, in its own folder.
  const Plan ref_plan = load_plan(make_plan(d, small), surrogate_params());
  CountingModel ref_model;
  Evaluator ref(ref_plan, ref_model, farm, {});
  const MethodResult want = run_bobyqa(ref);
  fs::remove_all(ref_plan.output);

  // Interrupted after 20 jobs (10 evaluations of 2 conditions) ...
  const Plan plan = load_plan(d / "plan.toml", surrogate_params());
  CountingModel first;
  first.fail_after = 20;
  {
    Evaluator ev(plan, first, farm, {});
    EXPECT_THROW(run_bobyqa(ev), StageError);
  }
  ASSERT_TRUE(fs::exists(plan.output / "evaluations.json"));
  // ... and resumed: the 10 evaluations come from the file, the rest are simulated, and the result is
  // the uninterrupted one to the last digit.
  CountingModel second;
  Evaluator ev(plan, second, farm, {});
  const MethodResult got = run_bobyqa(ev);
  EXPECT_EQ(ev.reused_points(), 10u);
  EXPECT_EQ(second.jobs + 20, ref_model.jobs);
  EXPECT_EQ(result_json(ev, got).dump(), result_json(ref, want).dump());
  // A third run simulates nothing.
  CountingModel third;
  Evaluator again(plan, third, farm, {});
  run_bobyqa(again);
  EXPECT_EQ(third.jobs, 0u);
}
