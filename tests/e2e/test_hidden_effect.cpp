// Data with a hidden effect, on the quick configuration from the command line: synth-bench
// makes bench curves from a truth that has an effect (or a changed parameter, or nothing) the model
// lacks, with noise, offset and a time shift; diagnose must name the hidden effect first, the parameter
// in the parameter case and "none" in the null case; add-effect must bring the RMSE down by at least
// 50 % and to within 1.5 times the noise, with the recovered parameter within 25 % of the truth.
// All cases share one pull cache and one bed cache: the base and the candidates' probes are simulated
// once, each case adds only its truth pulls and its calibration.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// N, bench noise sigma given to synth-bench (under 1 % of the breakout peak). Above the quick pull's own
// floor: two pulls whose parameters differ by a fraction of a percent diverge by ~0.7 N RMS (a
// calibrated drag coefficient within 3 % of the truth left 0.97 N against a 0.5 N noise), so at 0.5 N
// the 1.5 x noise bar would measure that divergence, not the calibration.
constexpr double kNoise = 0.8;
const std::string kCaches = std::string(" --cache ") + PLANTDEM_TEST_PULL_CACHE + " --bed-cache " +
                            PLANTDEM_TEST_BED_CACHE;
// Model parameters as candidates: ones that act from the pull on (no new bed to settle per probe).
const std::string kParams = " --params X3,X4,petiole_steel.static_friction";

using plantdem::e2e::slurp;

int plantdem(const std::string& args, const fs::path& log) {
  return plantdem::e2e::run_plantdem_logged(args, log);
}

fs::path work() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("plantdem_hidden_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    plantdem::io::write_model(p / "plant.h5", plantdem::pull::compact_plant());
    return p;
  }();
  return d;
}

/// synth-bench at 0.3 and 0.5 m/s with `truth` ("--effect E --set E.P=V" or "--set X3=V" or ""); returns
/// the measured-file arguments.
std::string bench(const std::string& tag, const std::string& truth, int seed) {
  const fs::path dir = work() / ("bench_" + tag);
  const int rc = plantdem("synth-bench --model " + (work() / "plant.h5").string() +
                              " --quick --speed 0.3,0.5 " + truth + " --noise " + std::to_string(kNoise) +
                              " --offset 0.3 --rate 1000 --shift 0.05 --seed " + std::to_string(seed) + " -o " +
                              dir.string() + kCaches,
                          work() / (tag + "_synth.log"));
  EXPECT_EQ(rc, 0) << slurp(work() / (tag + "_synth.log"));
  std::string files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".csv") files += " " + e.path().string();
  return files;
}

json diagnose(const std::string& tag, const std::string& measured) {
  const fs::path out = work() / (tag + "_diagnose.json");
  const int rc = plantdem("diagnose --model " + (work() / "plant.h5").string() + " --quick --measured" + measured +
                              kParams + kCaches + " --json " + out.string(),
                          work() / (tag + "_diagnose.log"));
  EXPECT_EQ(rc, 0) << slurp(work() / (tag + "_diagnose.log"));
  return json::parse(slurp(out));
}

json add_effect(const std::string& tag, const std::string& effect, const std::string& measured) {
  const fs::path out = work() / (tag + "_add.json");
  const int rc = plantdem("add-effect " + effect + " --model " + (work() / "plant.h5").string() +
                              " --quick --measured" + measured + " --max-evaluations 16 -o " +
                              (work() / (tag + "_plant2.h5")).string() + " --ledger " +
                              (work() / (tag + "_ledger.json")).string() + kCaches + " --json " + out.string(),
                          work() / (tag + "_add.log"));
  EXPECT_EQ(rc, 0) << slurp(work() / (tag + "_add.log"));
  return json::parse(slurp(out));
}

struct EffectCase {
  std::string effect, param;
  double truth;
};

class HiddenEffect : public ::testing::TestWithParam<EffectCase> {};

TEST_P(HiddenEffect, IsRankedFirstAndCalibrated) {
  const auto& c = GetParam();
  const std::string measured =
      bench(c.effect, "--effect " + c.effect + " --set " + c.effect + "." + c.param + "=" + std::to_string(c.truth),
            static_cast<int>(c.effect.size()));
  const json d = diagnose(c.effect, measured);
  EXPECT_EQ(d.at("verdict"), c.effect) << d.at("reason");
  ASSERT_FALSE(d.at("ranking").empty());
  EXPECT_EQ(d["ranking"][0]["effect"], c.effect);

  const json a = add_effect(c.effect, c.effect, measured);
  const double before = a.at("rmse_before"), after = a.at("rmse_after"), noise = a.at("noise");
  // The bar add-effect must clear: at least 50 % down, and within 1.5 times the noise of the bench curves.
  EXPECT_LE(after, 0.5 * before);
  EXPECT_LE(after, 1.5 * noise);
  // Recovered within 25 % of the truth.
  EXPECT_NEAR(a.at("effect_params").at(c.param).get<double>() / c.truth, 1.0, 0.25);
  // The new model carries the effect.
  const auto m2 = plantdem::io::read_model(work() / (c.effect + "_plant2.h5"));
  ASSERT_EQ(m2.effects.size(), 1u);
  EXPECT_EQ(m2.effects[0].name, c.effect);
}

INSTANTIATE_TEST_SUITE_P(ThreeEffects, HiddenEffect,
                         ::testing::Values(EffectCase{"viscous_drag", "coefficient", 30.0},
                                           // Near the 20-root probe: diagnose scales the probe's signature
                                           // linearly, and 40 roots no longer let the plant out the same way
                                           // (a residual of ~400 sigma that no scaled signature follows).
                                           EffectCase{"root_anchorage", "fibres", 25.0},
                                           // A 15 Hz load cell (tau 10.6 ms) against the 20 Hz probe: a lag
                                           // and a rounded breakout, several newtons at the peak. Capillary
                                           // cohesion at saturation 0.2 was here; in the quick configuration
                                           // the model without it is at 1.26 N RMSE against ~1 N of noise.
                                           EffectCase{"measurement_chain", "cutoff", 15.0}),
                         [](const auto& p) { return p.param.effect; });

TEST(HiddenParameter, IsNamedAsAParameter) {
  const std::string measured = bench("x3", "--set X3=8.5e6", 3);
  const json d = diagnose("x3", measured);
  EXPECT_EQ(d.at("verdict"), "param:X3") << d.at("reason");
}

TEST(NoHiddenEffect, GivesNone) {
  const std::string measured = bench("null", "", 5);
  const json d = diagnose("null", measured);
  EXPECT_EQ(d.at("verdict"), "none") << d.at("reason");
}

}  // namespace
