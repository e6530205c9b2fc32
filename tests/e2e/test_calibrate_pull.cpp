// A calibration that must find known answers, on the DEM pull (slow): SYNTHETIC bench curves
// of the compact plant in the quick configuration with the paper's calibrated X3 and X4 (corm-soil bond
// stiffness and critical stress; made with pull::simulate directly, no hidden effect), calibrated by
// BOBYQA from the middle of Table 3's ranges of X3, X4 and X5. Every parameter the curves identify is
// recovered within 10 %, mean r reaches 0.95, and a parameter reported as not identified gets no value.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "calibration/evaluator.hpp"
#include "calibration/farm.hpp"
#include "calibration/methods.hpp"
#include "calibration/sim_model.hpp"
#include "pull/compact_plant.hpp"

namespace fs = std::filesystem;
using namespace plantdem;
using namespace plantdem::calibration;

TEST(CalibratePull, BobyqaRecoversTheCormSoilBondsOfSyntheticBenchCurves) {
  const Model plant = pull::compact_plant();  // built with the paper's calibrated set
  const fs::path dir = fs::temp_directory_path() / ("plantdem_calibrate_pull_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  auto say = [](const std::string& l) { std::cerr << "  " << l << "\n"; };
  SimModel model(plant, "compact plant", "compact-plant-test", true, dir / "simulations", 0, say,
                 PLANTDEM_TEST_BED_CACHE);

  // The truth: the plant as built, at 0.3 m/s, clamped until no slip.
  Plan plan;
  plan.source = "test plan";
  plan.quick = true;
  analysis::PullCondition c;
  c.pull_speed = 0.3;
  plan.conditions = {c};
  const auto truth_params = pull_params(plant, true);
  std::map<std::string, double> truth;
  for (const auto& p : truth_params) truth[p.name] = p.value;
  {
    CurveModel::Job j;
    j.condition = c;
    auto rec = model.run({j});
    rec[0].source = "synthetic bench (truth)";
    plan.measured = rec;
  }
  for (const char* name : {"X3", "X4", "X5"}) {
    const auto& info = *std::find_if(truth_params.begin(), truth_params.end(), [&](const ParamInfo& p) { return p.name == name; });
    PlanParam p;
    p.name = name;
    p.unit = info.unit;
    // Table 3's ranges of the paper (X3 5e5-1e7 N/m^3, X4 1e4-1.6e5 Pa, X5 1e5-1e7), inside the model's.
    if (p.name == "X3") p.lower = 5.0e5, p.upper = 1.0e7;
    if (p.name == "X4") p.lower = 1.0e4, p.upper = 1.6e5;
    if (p.name == "X5") p.lower = 1.0e5, p.upper = 1.0e7;
    p.lower = std::max(p.lower, info.min), p.upper = std::min(p.upper, info.max);
    p.start = 0.5 * (p.lower + p.upper);
    p.fixed = info.value;
    plan.params.push_back(p);
  }
  plan.method = Method::bobyqa;
  plan.max_evaluations = 24;
  plan.output = dir / "out";

  Farm farm(false);
  EvaluatorOptions eo;
  eo.progress = say;
  Evaluator ev(plan, model, farm, eo);
  const MethodResult r = run_bobyqa(ev);
  ASSERT_TRUE(r.optimum);
  EXPECT_GE(0.5 * (r.optimum->r_c + r.optimum->r_l), 0.95);
  int identified = 0;
  const auto j = result_json(ev, r);
  for (std::size_t i = 0; i < plan.params.size(); ++i) {
    const auto& name = plan.params[i].name;
    std::cerr << name << ": " << r.optimum->x[i] << " (truth " << truth.at(name) << "), sensitivity "
              << r.sensitivity[i].delta_index << (r.sensitivity[i].identifiable ? "" : " (flat)") << "\n";
    if (r.sensitivity[i].identifiable) {
      ++identified;
      EXPECT_NEAR(r.optimum->x[i] / truth.at(name), 1.0, 0.10) << name;
    } else {
      EXPECT_TRUE(j["optimum"]["params"][name].is_null()) << name;
    }
  }
  // The corm-soil bonds hold the plant in the soil: the pulling curve must see at least one of them.
  EXPECT_GE(identified, 1);
}
