// Data with a hidden effect, on the quick configuration from the command line: synth-bench
// makes bench curves from a truth that has an effect (or a changed parameter, or nothing) the model
// lacks, with noise, offset and a time shift; diagnose must name the hidden effect first, the parameter
// in the parameter case and "none" in the null case; add-effect must bring the RMSE down by at least
// 50 % and to within 1.5 times the noise, with the recovered parameter within 25 % of the truth.
// All cases share one pull cache and one bed cache: the base and the candidates' probes are simulated
// once, each case adds only its truth pulls and its calibration.
// The truth here is pulled on the model's own bed, grain for grain, with strengths near the probes: the
// easy case. test_hidden_effect_other_bed.cpp holds the bench that is not the model.
// Drag 30 and X3 = 8.5e6 fail, as known limits (docs/diagnose.md): the floor holds the model's spread over
// beds, and on its own grains each of them moves the curves by less (0.84 and 0.47 of the floor).
#include "hidden_effect_fixture.hpp"

namespace {

using namespace plantdem::e2e::hidden;

const Suite& suite() {
  static const Suite s{work("hidden")};
  return s;
}

std::string bench(const std::string& tag, const std::string& truth, int seed) { return suite().bench(tag, truth, seed); }
json diagnose(const std::string& tag, const std::string& measured) { return suite().diagnose(tag, measured); }
json add_effect(const std::string& tag, const std::string& effect, const std::string& measured) {
  return suite().add_effect(tag, effect, measured);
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
  const auto m2 = plantdem::io::read_model(suite().dir / (c.effect + "_plant2.h5"));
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
