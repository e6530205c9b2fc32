// The diagnosis loop against a bench that is not the model: every truth is pulled on another realisation
// of the soil bed (synth-bench --bed-seed), as a real trough is never the model's grains, with strengths
// far from the probes, two effects at once, terms no library effect has, and bench artefacts. Expected:
// the right verdict (`none` and `unexplained` where that is right), estimates within 25 % of the truth's
// size, and add-effect bringing the RMSE within 1.2 x the floor diagnose reports (noise and the model's
// spread over beds together). SYNTHETIC bench curves throughout (synth-bench says so in every file).
//
// A case that fails here is a limit of the method: it stays, and docs/diagnose.md records its numbers.
#include <cmath>

#include "hidden_effect_fixture.hpp"

namespace {

using namespace plantdem::e2e::hidden;

const Suite& suite() {
  static const Suite s{work("hidden_other_bed")};
  return s;
}

/// A strength's size: its distance from the null in the coordinates where the effect is linear in it
/// (1 / value for a cut-off frequency), so "within 25 %" means the same for a fibre count and a
/// relaxed stiffness ratio.
double size_of(double value, double null_value, bool inverse) {
  return inverse ? 1.0 / value - 1.0 / null_value : value - null_value;
}

struct FarCase {
  std::string tag, effect, param;
  double truth, null_value;
  bool inverse;
  int bed;  ///< the truth's bed seed (the model's spread uses 2-4)
};

void PrintTo(const FarCase& c, std::ostream* os) { *os << c.tag; }

class FarFromTheProbe : public ::testing::TestWithParam<FarCase> {};

TEST_P(FarFromTheProbe, IsNamedEstimatedAndAdded) {
  const auto& c = GetParam();
  const auto& s = suite();
  const std::string truth = "--effect " + c.effect + " --set " + c.effect + "." + c.param + "=" +
                            std::to_string(c.truth) + " --bed-seed " + std::to_string(c.bed);
  const std::string measured = s.bench(c.tag, truth, c.bed * 7 + static_cast<int>(c.tag.size()));
  const json d = s.diagnose(c.tag, measured);
  EXPECT_EQ(d.at("verdict"), c.effect) << d.at("reason");
  const json k = confirmed(d, c.effect);
  ASSERT_FALSE(k.is_null()) << c.effect << " was not among the confirmed candidates: " << d.at("reason");
  const double est = k.at("best").at("estimate");
  EXPECT_NEAR(size_of(est, c.null_value, c.inverse) / size_of(c.truth, c.null_value, c.inverse), 1.0, 0.25)
      << c.param << " estimated at " << est << " against " << c.truth;

  // add-effect from the diagnosis' estimate: within 1.2 x the floor, the truth within 25 %.
  const json a = s.add_effect(c.tag, c.effect, measured, " --start " + c.param + "=" + std::to_string(est));
  // The floor of the model the verdict stands on: the base's, or for an effect with random draws of its
  // own (root fibres' breaking strains) the noise and that model's own spread over the beds.
  const double floor = d.at("verdict_floor_N");
  EXPECT_LE(a.at("rmse_after").get<double>(), 1.2 * floor)
      << "before " << a.at("rmse_before") << " N, floor " << floor << " N";
  const double got = a.at("effect_params").at(c.param);
  EXPECT_NEAR(size_of(got, c.null_value, c.inverse) / size_of(c.truth, c.null_value, c.inverse), 1.0, 0.25)
      << c.param << " calibrated to " << got << " against " << c.truth;
}

// Strengths at 0.3 and 3 times each probe's size (diagnosis/candidates.cpp), or the range's end where
// 3 times does not exist (a relaxed ratio below 0, a kinetic friction below 0, a saturation above the
// pendular range's 0.3).
INSTANTIATE_TEST_SUITE_P(
    Strengths, FarFromTheProbe,
    ::testing::Values(FarCase{"drag_0_3x", "viscous_drag", "coefficient", 12.0, 0.0, false, 11},
                      FarCase{"drag_3x", "viscous_drag", "coefficient", 120.0, 0.0, false, 12},
                      FarCase{"roots_0_3x", "root_anchorage", "fibres", 6.0, 0.0, false, 11},
                      FarCase{"roots_3x", "root_anchorage", "fibres", 60.0, 0.0, false, 12},
                      FarCase{"capillary_0_3x", "capillary_cohesion", "saturation", 0.075, 0.0, false, 11},
                      FarCase{"capillary_max", "capillary_cohesion", "saturation", 0.3, 0.0, false, 12},
                      FarCase{"visco_0_3x", "petiole_viscoelasticity", "relaxed_ratio", 0.85, 1.0, false, 11},
                      FarCase{"visco_min", "petiole_viscoelasticity", "relaxed_ratio", 0.05, 1.0, false, 12},
                      FarCase{"friction_0_3x", "velocity_friction", "kinetic_friction", 0.5495, 0.6135, false, 11},
                      FarCase{"friction_min", "velocity_friction", "kinetic_friction", 0.05, 0.6135, false, 12},
                      FarCase{"cutoff_0_3x", "measurement_chain", "cutoff", 66.0, 5000.0, true, 11},
                      FarCase{"cutoff_3x", "measurement_chain", "cutoff", 6.7, 5000.0, true, 12}),
    [](const auto& p) { return p.param.tag; });

TEST(OtherBed, NothingHiddenGivesNone) {
  const auto& s = suite();
  const json d = s.diagnose("null", s.bench("null", "--bed-seed 11", 5));
  EXPECT_EQ(d.at("verdict"), "none") << d.at("reason");
  EXPECT_TRUE(d.at("verdict_effects").empty());
}

TEST(OtherBed, TwoEffectsAtOnceAreBothNamedAndAdded) {
  const auto& s = suite();
  const std::string measured =
      s.bench("pair", "--effect root_anchorage --set root_anchorage.fibres=40 --effect viscous_drag "
                      "--set viscous_drag.coefficient=80 --bed-seed 12", 17);
  const json d = s.diagnose("pair", measured);
  const auto names = d.at("verdict_effects");
  ASSERT_EQ(names.size(), 2u) << d.at("verdict") << ": " << d.at("reason");
  EXPECT_TRUE((names[0] == "root_anchorage" && names[1] == "viscous_drag") ||
              (names[0] == "viscous_drag" && names[1] == "root_anchorage"))
      << d.at("verdict");
  const json a = s.add_effect("pair", "root_anchorage,viscous_drag", measured);
  EXPECT_LE(a.at("rmse_after").get<double>(), 1.2 * d.at("verdict_floor_N").get<double>());
  EXPECT_NEAR(a.at("effect_params").at("root_anchorage").at("fibres").get<double>() / 40.0, 1.0, 0.25);
  EXPECT_NEAR(a.at("effect_params").at("viscous_drag").at("coefficient").get<double>() / 80.0, 1.0, 0.25);
}

/// A stick-slip of `amplitude` N at 35 Hz on F_L while the plant is pulled: no library effect makes an
/// oscillation. The verdict must be `unexplained`, and what is left after the best partial candidate must
/// still hold the oscillation, named by its frequency.
void stick_slip_is_unexplained(const std::string& tag, double amplitude, int seed) {
  const auto& s = suite();
  const json d = s.diagnose(tag, s.bench(tag, "--stick-slip " + std::to_string(amplitude) + ",35 --bed-seed 11", seed));
  EXPECT_EQ(d.at("verdict"), "unexplained") << d.at("reason");
  EXPECT_TRUE(d.at("verdict_effects").empty());
  EXPECT_FALSE(d.at("best_partial").get<std::string>().empty());
  bool found = false;
  for (const auto& p : d.at("residual_after").at("spectrum").at("peaks"))
    found = found || std::abs(p.at("frequency_Hz").get<double>() - 35.0) < 2.0;
  EXPECT_TRUE(found) << d.at("residual_after").at("text");
}

TEST(OtherBed, AStickSlipOutsideTheLibraryIsUnexplained) {
  // 10 N (7 N RMS while pulling): clearly above the quick pull's floor (about 3.7 N on this plant).
  stick_slip_is_unexplained("stick", 10.0, 23);
}

TEST(OtherBed, AWeakStickSlipOutsideTheLibraryIsUnexplained) {
  // 4 N (2.8 N RMS while pulling), under the floor on the RMS scale: a known limit (docs/diagnose.md).
  stick_slip_is_unexplained("stick_weak", 4.0, 24);
}

TEST(OtherBed, AForceGrowingWithRiseIsUnexplained) {
  // F_L += 150 N/m x plate rise: 15 N after 0.1 m, a term no library effect has.
  const auto& s = suite();
  const json d = s.diagnose("rise", s.bench("rise", "--rise-force 150 --bed-seed 12", 29));
  EXPECT_EQ(d.at("verdict"), "unexplained") << d.at("reason");
  EXPECT_TRUE(d.at("verdict_effects").empty());
  // What is left grows with the rise: the last displacement bin's bias above the first's.
  const auto& bins = d.at("residual_after").at("by_displacement");
  ASSERT_GE(bins.size(), 2u);
  EXPECT_GT(bins.back().at("bias_N").get<double>(), bins.front().at("bias_N").get<double>() + 3.0)
      << d.at("residual_after").at("text");
}

TEST(OtherBed, DriftAndHumDoNotHideAnEffect) {
  // A drag 3 x the probe's on a bench sampled at 500 Hz whose zeros drift by 1.5 N over the record and
  // carry 0.8 N of 50 Hz mains hum.
  const auto& s = suite();
  const std::string measured =
      s.bench("hum", "--effect viscous_drag --set viscous_drag.coefficient=120 --bed-seed 11", 31,
              " --noise 0.8 --offset 0.3 --rate 500 --shift 0.05 --drift 1.5 --hum 0.8");
  const json d = s.diagnose("hum", measured);
  EXPECT_EQ(d.at("verdict"), "viscous_drag") << d.at("reason");
  const json k = confirmed(d, "viscous_drag");
  ASSERT_FALSE(k.is_null());
  EXPECT_NEAR(k.at("best").at("estimate").get<double>() / 120.0, 1.0, 0.25);
}

TEST(OtherBed, AParameterChangeIsNamedAsAParameter) {
  // The corm-soil bond stiffness 28 % above the model's (8.5e6 against 6.65e6 N/m^3).
  const auto& s = suite();
  const json d = s.diagnose("x3", s.bench("x3", "--set X3=8.5e6 --bed-seed 12", 3));
  EXPECT_EQ(d.at("verdict"), "param:X3") << d.at("reason");
}

}  // namespace
