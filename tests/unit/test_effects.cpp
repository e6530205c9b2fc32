// The effects table (effects/effect_table.hpp) and the kernels' contracts: every effect has a source and
// parameters with units and min <= default <= max; the typed parameter structs take their defaults from
// the table; the root defaults are the measured ones of analysis/root_data.hpp; lookups of unknown
// names fail with the known names; the JSON lists everything; the kernels reject bad input and keep
// their history (broken roots stay broken, same seed same roots).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>
#include <set>
#include <string>

#include "analysis/root_data.hpp"
#include "effects/effect_table.hpp"
#include "effects/effects_json.hpp"
#include "solver/error.hpp"

using namespace plantdem::effects;
using plantdem::InputError;

TEST(EffectTable, EveryEffectHasSourceAndValidParams) {
  std::set<std::string> names;
  ASSERT_GE(effect_table().size(), 6u);  // the six first candidates, and any added since
  for (const auto& e : effect_table()) {
    SCOPED_TRACE(std::string(e.name));
    EXPECT_TRUE(names.insert(std::string(e.name)).second) << "duplicate effect name";
    EXPECT_FALSE(e.summary.empty());
    EXPECT_GE(e.reference.size(), 20u) << "a reference names authors, year and journal";
    EXPECT_TRUE(std::regex_search(std::string(e.reference), std::regex("(18|19|20)[0-9]{2}")))
        << "a reference carries a year";
    ASSERT_FALSE(e.params.empty());
    std::set<std::string> pnames;
    for (const auto& p : e.params) {
      SCOPED_TRACE(std::string(p.name));
      EXPECT_TRUE(pnames.insert(std::string(p.name)).second) << "duplicate parameter name";
      EXPECT_FALSE(p.unit.empty());
      EXPECT_FALSE(p.description.empty());
      EXPECT_TRUE(std::isfinite(p.min) && std::isfinite(p.max) && std::isfinite(p.default_value));
      EXPECT_LT(p.min, p.max);
      EXPECT_LE(p.min, p.default_value);
      EXPECT_LE(p.default_value, p.max);
    }
  }
  for (const char* n : {"root_anchorage", "capillary_cohesion", "viscous_drag", "petiole_viscoelasticity",
                        "velocity_friction", "measurement_chain"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(EffectTable, UnknownEffectNamesTheKnownOnes) {
  EXPECT_EQ(find_effect("viscous_drag").name, "viscous_drag");
  try {
    find_effect("root_anchorge", "--effect");
    FAIL() << "no error for an unknown effect";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.where(), "--effect");
    EXPECT_NE(m.find("root_anchorge"), std::string::npos);
    for (const auto& eff : effect_table()) EXPECT_NE(m.find(std::string(eff.name)), std::string::npos);
  }
}

TEST(EffectTable, UnknownParamAndOutOfRangeValue) {
  const auto& e = find_effect("viscous_drag");
  EXPECT_EQ(find_param(e, "exponent").unit, "-");
  try {
    find_param(e, "viscosity");
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("coefficient"), std::string::npos);
  }
  EXPECT_NO_THROW(check_param_value(e, find_param(e, "exponent"), 1.5));
  EXPECT_THROW(check_param_value(e, find_param(e, "exponent"), 3.0), InputError);
  EXPECT_THROW(check_param_value(e, find_param(e, "exponent"), std::nan("")), InputError);
}

TEST(EffectTable, TypedDefaultsAreTheTableDefaults) {
  // Exact equality: the structs read their defaults from the table (param_default), so any
  // difference means a struct field was given its own number.
  const RootAnchorageParams r;
  EXPECT_EQ(r.fibres, static_cast<int>(find_param(kRootAnchorage, "fibres").default_value));
  EXPECT_EQ(r.modulus, find_param(kRootAnchorage, "modulus").default_value);
  EXPECT_EQ(r.strain_scale, find_param(kRootAnchorage, "strain_scale").default_value);
  const CapillaryCohesionParams c;
  EXPECT_EQ(c.surface_tension, find_param(kCapillaryCohesion, "surface_tension").default_value);
  const ViscousDragParams d;
  EXPECT_EQ(d.exponent, find_param(kViscousDrag, "exponent").default_value);
  const PetioleViscoelasticityParams v;
  EXPECT_EQ(v.relaxation_time, find_param(kPetioleViscoelasticity, "relaxation_time").default_value);
  const VelocityFrictionParams f;
  EXPECT_EQ(f.stribeck_velocity, find_param(kVelocityFriction, "stribeck_velocity").default_value);
  const MeasurementChainParams m;
  EXPECT_EQ(m.natural_frequency, find_param(kMeasurementChain, "natural_frequency").default_value);
}

TEST(EffectTable, RootDefaultsAreTheMeasuredRootProperties) {
  // Exact: both are the same three-significant-figure values of the 45 measured roots.
  const auto m = plantdem::analysis::default_root_properties();
  const RootAnchorageParams r;
  EXPECT_EQ(r.modulus, m.modulus_median);
  EXPECT_EQ(r.diameter, m.diameter_median);
  EXPECT_EQ(r.strain_shape, m.ultimate_strain.shape);
  EXPECT_EQ(r.strain_scale, m.ultimate_strain.scale);
}

TEST(EffectTable, JsonListsEveryEffectAndParam) {
  const auto j = effects_json();
  ASSERT_TRUE(j.contains("effects"));
  ASSERT_EQ(j["effects"].size(), effect_table().size());
  for (std::size_t i = 0; i < effect_table().size(); ++i) {
    const auto& e = effect_table()[i];
    const auto& je = j["effects"][i];
    EXPECT_EQ(je["name"], std::string(e.name));
    EXPECT_EQ(je["reference"], std::string(e.reference));
    ASSERT_EQ(je["params"].size(), e.params.size());
    for (std::size_t k = 0; k < e.params.size(); ++k) {
      EXPECT_EQ(je["params"][k]["name"], std::string(e.params[k].name));
      EXPECT_EQ(je["params"][k]["unit"], std::string(e.params[k].unit));
      EXPECT_EQ(je["params"][k]["default"].get<double>(), e.params[k].default_value);
      EXPECT_EQ(je["params"][k]["min"].get<double>(), e.params[k].min);
      EXPECT_EQ(je["params"][k]["max"].get<double>(), e.params[k].max);
    }
  }
}

TEST(RootAnchorage, SameSeedSameRootsOtherSeedOther) {
  const RootAnchorageParams p;
  const auto a = make_fibre_bundle(p, 7), b = make_fibre_bundle(p, 7), c = make_fibre_bundle(p, 8);
  EXPECT_EQ(a.breaking_extension, b.breaking_extension);
  EXPECT_NE(a.breaking_extension, c.breaking_extension);
  ASSERT_EQ(a.breaking_extension.size(), 20u);
  for (double x : a.breaking_extension) EXPECT_GT(x, 0.0);
}

TEST(RootAnchorage, BrokenFibresStayBrokenAndSlackCarriesNothing) {
  const RootAnchorageParams p;
  auto b = make_fibre_bundle(p, 3);
  EXPECT_EQ(stretch(b, -0.01).force, 0.0);
  // Stretch past the weakest fibre: exactly the fibres with breaking extension <= x break.
  const double x = p.length * p.strain_scale;  // the Weibull scale: about 63 % break
  std::size_t expect_broken = 0;
  for (double e : b.breaking_extension) expect_broken += e <= x ? 1 : 0;
  const auto r1 = stretch(b, x);
  EXPECT_EQ(r1.breaking.size(), expect_broken);
  EXPECT_EQ(r1.intact, b.breaking_extension.size() - expect_broken);
  for (std::size_t i : r1.breaking) EXPECT_LE(b.breaking_extension[i], x);
  // Unload to half: no fibre heals, none breaks, the force is linear in the intact ones
  // (relative 1e-12: one multiplication of exact products).
  const auto r2 = stretch(b, 0.5 * x);
  EXPECT_TRUE(r2.breaking.empty());
  EXPECT_EQ(r2.intact, r1.intact);
  EXPECT_NEAR(r2.force, root_stiffness(p) * 0.5 * x * static_cast<double>(r1.intact), 1e-12 * r2.force + 1e-300);
}

TEST(RootAnchorage, StiffnessIsEAOverL) {
  RootAnchorageParams p;
  p.modulus = 2.0e8;
  p.diameter = 2.0e-3;
  p.length = 0.1;
  EXPECT_NEAR(root_stiffness(p), 2.0e8 * std::numbers::pi * 1.0e-6 / 0.1, 1e-9);  // 6283.185... N/m
  p.length = 0.0;
  EXPECT_THROW(root_stiffness(p), InputError);
}

TEST(Kernels, RejectBadInput) {
  EXPECT_THROW(drag_force({.coefficient = -1.0, .exponent = 1.0}, 0.1), InputError);
  EXPECT_THROW(friction_coefficient({.kinetic_friction = 0.4, .stribeck_velocity = 0.0}, 0.6, 0.1), InputError);
  EXPECT_THROW(capillary_force(0.0, 1e-3, 0.0, 1e-12, 0.07, 0.0), InputError);
  EXPECT_THROW(bridge_volume({}, -1.0), InputError);
  MaxwellState s;
  EXPECT_THROW(viscoelastic_step({.relaxed_ratio = 0.0, .relaxation_time = 1.0}, 1.0, s, 0, 1, 0.1), InputError);
  EXPECT_THROW(low_pass({1.0, 2.0}, 0.0, 10.0), InputError);
  // f_n at or above Nyquist (500 Hz at 1 kHz) cannot be represented: a clear error, not aliasing.
  EXPECT_THROW(resonance({1.0, 2.0}, 1e-3, 600.0, 0.1), InputError);
}

TEST(MeasurementChain, ConstantSeriesPassesUnchanged) {
  // Filters start at rest at the first sample and have unit DC gain: a constant force is recorded as
  // itself to rounding (1e-12 relative), with no drift by default.
  const std::vector<double> f(500, 3.25);
  const auto y = apply_measurement_chain({}, f, 1e-3);
  for (double v : y) EXPECT_NEAR(v, 3.25, 1e-12 * 3.25);
}
