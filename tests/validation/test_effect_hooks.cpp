// The effects' pull hooks (pull/hooks/) on small worlds, each against a closed form: drag on a corm moved
// at constant speed and its terminal velocity; the anchorage force against the fibre bundle and its mean
// field; a slider decelerating per the Stribeck coefficient; capillary forces between spheres held at a
// gap; the clamp force relaxing at a fixed gap; the recorded series against apply_measurement_chain.
// Plus: the table covers every effect, bad settings are refused, hooks at neutral parameters leave the
// world bit-identical, and hook state survives a checkpoint.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "dem_fixtures.hpp"
#include "effects/effect_table.hpp"
#include "pull/compact_plant.hpp"
#include "pull/effect_hooks.hpp"
#include "pull/hooks/hook_table.hpp"
#include "pull/protocol.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::dem;
using namespace plantdem::dem::testing;
using plantdem::pull::EffectHooks;
using plantdem::pull::EffectSetting;
using plantdem::pull::ForceReading;
using plantdem::pull::HookSite;

constexpr double kG = 9.81;

ClumpTemplate clump_of(std::vector<TemplateSphere> spheres, double rho) {
  ClumpTemplate t;
  t.name = "test";
  double m = 0.0;
  Vec3 c = Vec3::Zero();
  for (const auto& s : spheres) {
    m += sphere_mass(s.radius, rho);
    c += sphere_mass(s.radius, rho) * s.center;
  }
  c /= m;
  for (auto& s : spheres) s.center -= c;
  Mat3 inertia = Mat3::Zero();
  for (const auto& s : spheres) {
    const double ms = sphere_mass(s.radius, rho);
    inertia += ms * (0.4 * s.radius * s.radius * Mat3::Identity() + s.center.squaredNorm() * Mat3::Identity() -
                     s.center * s.center.transpose());
  }
  t.spheres = spheres;
  t.mass = m;
  t.inertia = inertia;
  return t;
}

GeometryDef box(int material, Vec3 centre, Vec3 half, Vec3 velocity_after = Vec3::Zero(), double t_move = 0.0) {
  GeometryDef g;
  g.name = "plate";
  g.kind = GeometryKind::box;
  g.material = material;
  g.point = centre;
  g.half_extents = half;
  if (velocity_after != Vec3::Zero()) g.velocity_profile = {{0.0, Vec3::Zero()}, {t_move, velocity_after}};
  return g;
}

/// Static Hertz overlap of a sphere of radius r on a flat of the same material under load f.
double static_overlap(const Material& m, double r, double f) {
  const double e_star = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
  return std::pow(3.0 * f / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
}

// ---- the table and the settings ---------------------------------------------------------------------

TEST(EffectHookTable, EveryEffectHasExactlyOneHookInTableOrder) {
  const auto effects = effects::effect_table();
  ASSERT_EQ(effects.size(), pull::kHooks.size());
  for (size_t k = 0; k < effects.size(); ++k) {
    EXPECT_EQ(effects[k].name, pull::kHooks[k].effect);
    EXPECT_EQ(pull::find_hook(effects[k].name), &pull::kHooks[k]);
    EXPECT_NE(pull::kHooks[k].make, nullptr);
  }
  EXPECT_EQ(pull::find_hook("no_such_effect"), nullptr);
}

TEST(EffectHookTable, BadSettingsAreRefusedBeforeAnythingRuns) {
  auto refused = [](std::vector<EffectSetting> e, const char* fragment) {
    try {
      pull::validate_effects(e, 0.001, "effects");
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find(fragment), std::string::npos) << err.what();
      return true;
    }
    return false;
  };
  EXPECT_TRUE(refused({{"moisture", {}}}, "unknown effect"));
  EXPECT_TRUE(refused({{"viscous_drag", {{"viscosity", 1.0}}}}, "no parameter"));
  EXPECT_TRUE(refused({{"viscous_drag", {{"coefficient", -1.0}}}}, "outside its range"));
  EXPECT_TRUE(refused({{"viscous_drag", {}}, {"viscous_drag", {}}}, "twice"));
  EXPECT_TRUE(refused({{"root_anchorage", {{"fibres", 20.5}}}}, "whole number"));
  // 1 kHz sampling: Nyquist 500 Hz; a 600 Hz platform cannot be represented.
  EXPECT_TRUE(refused({{"measurement_chain", {{"natural_frequency", 600.0}}}}, "Nyquist"));
  EXPECT_NO_THROW(pull::validate_effects({{"viscous_drag", {{"coefficient", 5.0}}}, {"root_anchorage", {}}}, 0.001,
                                         "effects"));
  // Defaults fill what a setting leaves out.
  const pull::EffectValues v = pull::resolve_effect({"viscous_drag", {{"coefficient", 5.0}}}, "effects");
  EXPECT_EQ(v.at("coefficient"), 5.0);
  EXPECT_EQ(v.at("exponent"), 1.0);
}

// run_pull refuses bad effects, the spec's and the plant model's, before anything runs (validate_pull).
TEST(EffectHookTable, PullRefusesBadEffectsOfTheSpecAndOfThePlant) {
  Model plant = pull::compact_plant();
  const pull::BinConfig cfg = pull::quick_bin();
  pull::PullSpec s;
  pull::apply_quick(s);
  EXPECT_NO_THROW(pull::validate_pull(plant, cfg, s, "plant.h5"));
  s.effects = {{"root_anchorage", {{"strength", 1.0}}}};
  try {
    pull::run_pull(plant, pull::SettledBed{}, cfg, s, "plant.h5");
    ADD_FAILURE() << "accepted an unknown parameter";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("strength"), std::string::npos) << e.what();
  }
  s.effects = {{"root_anchorage", {}}};
  plant.effects = {{"moisture", {}}};
  try {
    pull::validate_pull(plant, cfg, s, "plant.h5");
    ADD_FAILURE() << "accepted an unknown effect in the model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plant.h5"), std::string::npos) << e.what();
  }
  // A plant effect and a spec effect of the same name: the spec's replaces it.
  plant.effects = {{"viscous_drag", {{"coefficient", 3.0}}}};
  const auto merged = pull::pull_effects(plant, {{"viscous_drag", {{"coefficient", 5.0}}}, {"root_anchorage", {}}});
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].params.at("coefficient"), 5.0);
}

// ---- neutral parameters change nothing --------------------------------------------------------------

// A sphere pressed against a box plate that rises, a free sphere beside it and a sliding one: every hook
// with a neutral value (no drag, no relaxation, mu_k = mu_s, dry soil) must leave the state bit-identical.
struct SmallPull {
  World w;
  HookSite site;
  SmallPull() {
    const int m = w.add_material(test_material("petiole"));
    const int s = w.add_material(test_material("steel", 2e9));
    InteractionParams ip;
    ip.static_friction = 0.6;
    ip.restitution = 0.3;
    w.interactions().set(m, s, ip);
    w.interactions().set(m, m, ip);
    w.add_geometry(box(s, Vec3(0.0, 0.0, -0.01), Vec3(0.1, 0.1, 0.01), Vec3(0.0, 0.0, 0.02), 0.01));
    w.add_sphere(sphere(m, 0.01, Vec3(0.0, 0.0, 0.0098), Vec3(0.05, 0.0, 0.0)));
    w.add_sphere(sphere(m, 0.01, Vec3(0.0205, 0.0, 0.0099)));
    w.add_sphere(sphere(m, 0.008, Vec3(-0.0185, 0.0, 0.0079), Vec3(-0.1, 0.0, 0.0)));
    w.initialize();
    site.corm = {0};
    site.petiole = {1, 2};
    site.clamp = {2};
    site.is_soil = {0, 0, 1};
    site.plates = {0};
    site.plate_normals = {Vec3::UnitZ()};
    site.petiole_materials = {m};
    site.plate_material = s;
    site.surface = 0.05;
    site.sample_interval = 0.001;
  }
};

TEST(EffectHooks, NeutralParametersLeaveTheWorldBitIdentical) {
  SmallPull plain, hooked;
  const std::vector<EffectSetting> neutral = {
      {"viscous_drag", {{"coefficient", 0.0}}},
      {"petiole_viscoelasticity", {{"relaxed_ratio", 1.0}}},
      {"velocity_friction", {{"kinetic_friction", 0.6}}},
      {"capillary_cohesion", {{"saturation", 0.0}}},
      {"measurement_chain", {}},
  };
  EffectHooks hooks(neutral, hooked.site, hooked.w);
  ASSERT_FALSE(hooks.empty());
  for (int k = 0; k < 3000; ++k) {
    plain.w.step();
    hooks.before_step(hooked.w);
    hooked.w.step();
  }
  EXPECT_EQ(plain.w.state_hash(), hooked.w.state_hash());
  EXPECT_EQ(plain.w.geometries()[0].force, hooked.w.geometries()[0].force);
  // And no effect at all: an empty EffectHooks touches nothing.
  SmallPull a, b;
  EffectHooks none({}, b.site, b.w);
  EXPECT_TRUE(none.empty());
  for (int k = 0; k < 1000; ++k) {
    a.w.step();
    none.before_step(b.w);
    b.w.step();
  }
  EXPECT_EQ(a.w.state_hash(), b.w.state_hash());
}

// ---- viscous_drag -----------------------------------------------------------------------------------

// A corm sphere moved at constant speed (prescribed) down through the soil surface: the force on it is
// drag_force(v) times its buried volume fraction, computed from its position after the last step (the
// hook's one-step lag), to round-off; well below the surface the fraction is 1.
TEST(ViscousDragHook, DragOnACormMovedAtConstantSpeedIsDragForceTimesTheBuriedFraction) {
  WorldSettings ws;
  ws.gravity = Vec3::Zero();
  World w(ws);
  const int m = w.add_material(test_material());
  SphereDef d = sphere(m, 0.01, Vec3(0.0, 0.0, 0.015), Vec3(0.0, 0.0, -0.2));
  d.motion = Motion::prescribed;
  w.add_sphere(d);
  w.initialize();
  HookSite site;
  site.corm = {0};
  site.surface = 0.0;
  effects::ViscousDragParams p;
  p.coefficient = 40.0;
  p.exponent = 0.7;
  EffectHooks hooks({{"viscous_drag", {{"coefficient", p.coefficient}, {"exponent", p.exponent}}}}, site, w);
  const double r = 0.01;
  int checked = 0;
  while (w.time() < 0.2) {
    const double z = w.particles().x[0].z();  // the state the hook reads
    hooks.before_step(w);
    w.step();
    const double h = std::clamp(0.0 - (z - r), 0.0, 2.0 * r);
    const double fraction = h * h * (3.0 * r - h) / (4.0 * r * r * r);
    const double expected = effects::drag_force(p, -0.2) * fraction;
    const double got = w.particles().f[0].z();
    if (fraction == 0.0) {
      EXPECT_EQ(got, 0.0);
    } else {
      EXPECT_NEAR(got, expected, 1e-9 * std::abs(effects::drag_force(p, -0.2)));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(w.particles().f[0].z(), 0.0);  // drag opposes the downward motion
  EXPECT_NEAR(w.particles().f[0].z(), effects::drag_force(p, -0.2), 1e-9);  // fully buried at the end
}

// A free two-sphere corm (a clump) falling through the buried region reaches v(t) = -v_t (1 - exp(-t/tau)),
// v_t = m g / c, tau = m / c for linear drag (within 1 %: the one-step lag is ~1e-3 of tau); with
// exponent n = 2 the terminal speed is sqrt(m g / c).
TEST(ViscousDragHook, FallingCormReachesTheTerminalVelocityOfTheDragLaw) {
  for (double n : {1.0, 2.0}) {
    World w;
    const int m = w.add_material(test_material());
    ClumpDef c;
    c.shape = clump_of({{Vec3(0, 0, 0), 0.01}, {Vec3(0, 0, 0.015), 0.008}}, 2600.0);
    c.material = m;
    c.position = Vec3(0.0, 0.0, -0.1);
    w.add_clump(c);
    w.initialize();
    HookSite site;
    site.corm = {0, 1};
    site.surface = 0.5;  // far above: always buried
    const double coef = n == 1.0 ? 1.0 : 20.0;
    EffectHooks hooks({{"viscous_drag", {{"coefficient", coef}, {"exponent", n}}}}, site, w);
    const double mass = c.shape.mass;
    const double tau = mass / coef, vt = n == 1.0 ? mass * kG / coef : std::sqrt(mass * kG / coef);
    bool checked_tau = false;
    while (w.time() < (n == 1.0 ? 8.0 * tau : 0.3)) {
      hooks.before_step(w);
      w.step();
      if (n == 1.0 && !checked_tau && w.time() >= tau) {
        EXPECT_NEAR(w.bodies().v[0].z(), -vt * (1.0 - std::exp(-w.time() / tau)), 0.01 * vt) << "at t = tau";
        checked_tau = true;
      }
    }
    EXPECT_NEAR(w.bodies().v[0].z(), -vt, 0.01 * vt) << "exponent " << n;
  }
}

// ---- root_anchorage ---------------------------------------------------------------------------------

// A corm sphere resting on a plate that rises slowly (quasi-static: 10 mm/s against a root-spring period
// of ~7 ms): the plate carries the corm's weight plus the roots' tension. Against the same bundle
// (same seed) stretched through the measured rises: rms within 0.5 % of the peak force, and at worst
// 4 % (when fibres snap the corm rings on the contact spring by up to the force they dropped, a few
// fibres' worth); against Daniels' mean field within 10 % of the peak (200 fibres: the intact count's
// binomial spread is ~4 % of it), the peak itself within 5 %; and once every root has broken the plate
// carries the weight alone (1 %).
TEST(RootAnchorageHook, AnchorageForceFollowsTheFibreBundle) {
  World w;
  const Material mat = test_material();
  const int m = w.add_material(mat);
  InteractionParams ip;
  ip.restitution = 0.2;
  w.interactions().set(m, m, ip);
  const double r = 0.02;
  const double weight = sphere_mass(r, mat.density) * kG;
  const int plate = w.add_geometry(box(m, Vec3(0, 0, -0.01), Vec3(0.05, 0.05, 0.01), Vec3(0, 0, 0.01), 0.02));
  w.add_sphere(sphere(m, r, Vec3(0.0, 0.0, r - static_overlap(mat, r, weight))));
  w.initialize();
  HookSite site;
  site.corm = {0};
  site.seed = 7;
  effects::RootAnchorageParams p;
  p.fibres = 200;
  p.modulus = 1e7;
  const EffectSetting s{"root_anchorage", {{"fibres", 200.0}, {"modulus", p.modulus}}};
  EffectHooks hooks({s}, site, w);
  effects::FibreBundle replay = effects::make_fibre_bundle(p, site.seed);
  const double z0 = w.particles().x[0].z();
  const double x_peak = effects::mean_field_peak_extension(p);
  const double f_peak = effects::mean_field_force(p, x_peak);
  double worst_replay = 0.0, worst_mean = 0.0, max_force = 0.0, sum2 = 0.0;
  long n = 0;
  while (w.time() < 0.02 + 3.0 * x_peak / 0.01) {
    const double x = w.particles().x[0].z() - z0;  // what the hook stretches the roots to
    hooks.before_step(w);
    w.step();
    const double tension = effects::stretch(replay, x).force;
    if (w.time() < 0.03) continue;  // the plate starts at 0.02 s
    const double carried = -w.geometries()[plate].force.z() - weight;
    max_force = std::max(max_force, carried);
    worst_replay = std::max(worst_replay, std::abs(carried - tension));
    sum2 += (carried - tension) * (carried - tension);
    ++n;
    worst_mean = std::max(worst_mean, std::abs(carried - effects::mean_field_force(p, x)));
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(n));
  std::printf("anchorage: worst %.3g N, rms %.3g N against the bundle; worst %.3g N against the mean field; peak %.4g N (mean field %.4g N)\n",
              worst_replay, rms, worst_mean, max_force, f_peak);
  EXPECT_LT(rms, 0.005 * f_peak);
  EXPECT_LT(worst_replay, 0.04 * f_peak);
  EXPECT_LT(worst_mean, 0.10 * f_peak);
  EXPECT_NEAR(max_force, f_peak, 0.05 * f_peak);
  EXPECT_NEAR(-w.geometries()[plate].force.z(), weight, 0.01 * weight) << "every root broken";
  EXPECT_GT(max_force, 50.0 * weight);
}

// ---- velocity_friction ------------------------------------------------------------------------------

// A flat three-sphere slider (a clump: it slides without rolling) launched at v0 on a plate decelerates
// by g mu(v), mu(v) = mu_k + (mu_s - mu_k) exp(-v / v_c). Closed form of the time to slow to v:
// t(v) = [v0 - v + v_c ln((a + b e^(-v0/v_c)) / (a + b e^(-v/v_c)))] / (g a), a = mu_k, b = mu_s - mu_k.
// Within 2 % of the elapsed time (the contact's tangential spring loads over the first steps).
TEST(VelocityFrictionHook, SliderDeceleratesPerTheStribeckCoefficient) {
  World w;
  const Material mat = test_material("petiole");
  const int m = w.add_material(mat);
  const int s = w.add_material(test_material("steel", 2e9));
  const double mu_s = 0.6, mu_k = 0.3, vc = 0.05, v0 = 0.3;
  InteractionParams ip;
  ip.static_friction = mu_s;
  ip.restitution = 0.2;
  w.interactions().set(m, s, ip);
  const double r = 0.005, a = 0.012;
  std::vector<TemplateSphere> tri;
  for (int k = 0; k < 3; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / 3.0;
    tri.push_back({Vec3(a * std::cos(phi), a * std::sin(phi), 0.0), r});
  }
  ClumpDef c;
  c.shape = clump_of(tri, mat.density);
  c.material = m;
  const Material steel = test_material("steel", 2e9);
  const double e_star = 1.0 / ((1 - 0.09) / mat.youngs_modulus + (1 - 0.09) / steel.youngs_modulus);
  const double load = c.shape.mass * kG / 3.0;
  c.position = Vec3(0.0, 0.0, r - std::pow(3.0 * load / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0));
  c.velocity = Vec3(v0, 0.0, 0.0);
  w.add_clump(c);
  GeometryDef floor = floor_plane(s);
  floor.name = "plate";
  const int plate = w.add_geometry(floor);
  w.initialize();
  HookSite site;
  site.clamp = {0, 1, 2};
  site.plates = {plate};
  site.plate_normals = {Vec3::UnitZ()};
  site.petiole_materials = {m};
  site.plate_material = s;
  EffectHooks hooks({{"velocity_friction", {{"kinetic_friction", mu_k}, {"stribeck_velocity", vc}}}}, site, w);
  const double A = mu_k, B = mu_s - mu_k;
  auto t_of = [&](double v) {
    return (v0 - v + vc * std::log((A + B * std::exp(-v0 / vc)) / (A + B * std::exp(-v / vc)))) / (kG * A);
  };
  int checked = 0;
  for (double target : {0.75 * v0, 0.5 * v0, 0.25 * v0, 0.05 * v0}) {
    while (w.bodies().v[0].x() > target && w.time() < 1.0) {
      hooks.before_step(w);
      w.step();
    }
    EXPECT_NEAR(w.time(), t_of(target), 0.02 * t_of(target)) << "v = " << target;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  // The coefficient the pair carries now is the Stribeck value at the slider's speed.
  const double v_now = w.bodies().v[0].x();
  EXPECT_NEAR(w.interactions().pair(m, s).mu_s, mu_k + B * std::exp(-v_now / vc), 0.01 * mu_k);
}

// ---- capillary_cohesion -----------------------------------------------------------------------------

// Pairs of spheres held at gaps (prescribed, no gravity): each feels capillary_force with the bridge
// volume of its ends' water (soil-soil: bridge_volume; soil-plant: half; plant-plant: none), equal and
// opposite along the centre line, to round-off; beyond the rupture distance nothing.
TEST(CapillaryCohesionHook, SpheresHeldAtAGapFeelTheCapillaryForce) {
  WorldSettings ws;
  ws.gravity = Vec3::Zero();
  World w(ws);
  const int m = w.add_material(test_material());
  const effects::CapillaryCohesionParams cp{0.2, 0.4, 6.0, 0.0728, 0.3};
  const double r1 = 0.004, r2 = 0.005;
  const double v_soil = 0.5 * (effects::bridge_volume(cp, r1) + effects::bridge_volume(cp, r2));
  const double rup = effects::rupture_distance(v_soil, cp.contact_angle);
  struct Pair {
    double gap;
    bool soil_i, soil_j;
  };
  const std::vector<Pair> pairs = {{0.1 * rup, true, true},  {0.6 * rup, true, true}, {-0.0001, true, true},
                                   {1.2 * rup, true, true},  {0.3 * rup, true, false}, {0.3 * rup, false, false}};
  HookSite site;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const double x0 = 0.1 * static_cast<double>(k);
    SphereDef a = sphere(m, r1, Vec3(x0, 0.0, 0.0)), b = sphere(m, r2, Vec3(x0, 0.0, r1 + r2 + pairs[k].gap));
    a.motion = b.motion = Motion::prescribed;
    w.add_sphere(a);
    w.add_sphere(b);
    site.is_soil.push_back(pairs[k].soil_i);
    site.is_soil.push_back(pairs[k].soil_j);
  }
  w.initialize();
  EffectHooks hooks({{"capillary_cohesion",
                      {{"saturation", cp.saturation}, {"porosity", cp.porosity}, {"coordination", cp.coordination},
                       {"surface_tension", cp.surface_tension}, {"contact_angle", cp.contact_angle}}}},
                    site, w);
  hooks.before_step(w);
  w.step();
  for (size_t k = 0; k < pairs.size(); ++k) {
    const Pair& q = pairs[k];
    double volume = 0.0;
    if (q.soil_i) volume += 0.5 * effects::bridge_volume(cp, r1);
    if (q.soil_j) volume += 0.5 * effects::bridge_volume(cp, r2);
    const double f = volume > 0.0 ? effects::capillary_force(r1, r2, q.gap, volume, cp.surface_tension, cp.contact_angle)
                                  : 0.0;
    const Vec3 fa = w.particles().f[2 * k], fb = w.particles().f[2 * k + 1];
    // The contact law adds the Hertz force of the overlapping pair; take it out through the pair's symmetry.
    if (q.gap < 0.0) {
      EXPECT_NEAR((fa + fb).norm(), 0.0, 1e-12);
      continue;
    }
    EXPECT_NEAR(fa.z(), f, 1e-12 + 1e-12 * f) << "pair " << k;  // a is below: pulled up towards b
    EXPECT_NEAR(fb.z(), -f, 1e-12 + 1e-12 * f) << "pair " << k;
    EXPECT_NEAR(fa.x(), 0.0, 1e-15);
  }
  EXPECT_GT(w.particles().f[0].z(), 1e-5) << "a real attraction (a fraction of 2 pi R gamma ~ 1e-3 N)";
  EXPECT_EQ(w.particles().f[6].z(), 0.0) << "beyond the rupture distance";
  EXPECT_EQ(w.particles().f[10].z(), 0.0) << "plant-plant pairs have no bridge";
}

// A free soil sphere beside a held one is pulled in: after a short time T its speed is F(gap) T / m
// (within 1 %: it moves 0.2 % of the gap, so the force hardly changes, and a step of 1e-7 s makes the
// hook's one-step lag 0.3 % of T).
TEST(CapillaryCohesionHook, AFreeSphereAcceleratesTowardsItsNeighbour) {
  WorldSettings ws;
  ws.gravity = Vec3::Zero();
  ws.time_step = 1e-7;
  World w(ws);
  const Material mat = test_material();
  const int m = w.add_material(mat);
  const double r = 0.004;
  const effects::CapillaryCohesionParams cp;
  const double volume = effects::bridge_volume(cp, r);
  const double gap = 0.3 * effects::rupture_distance(volume, cp.contact_angle);
  SphereDef held = sphere(m, r, Vec3::Zero());
  held.motion = Motion::prescribed;
  w.add_sphere(held);
  w.add_sphere(sphere(m, r, Vec3(2.0 * r + gap, 0.0, 0.0)));
  w.initialize();
  HookSite site;
  site.is_soil = {1, 1};
  EffectHooks hooks({{"capillary_cohesion", {}}}, site, w);
  const double f = effects::capillary_force(r, r, gap, volume, cp.surface_tension, cp.contact_angle);
  const double mass = sphere_mass(r, mat.density);
  const double t_end = std::sqrt(2.0 * 0.002 * gap * mass / f);  // moves 0.2 % of the gap
  while (w.time() < t_end) {
    hooks.before_step(w);
    w.step();
  }
  EXPECT_NEAR(w.particles().v[1].x(), -f * w.time() / mass, 0.01 * f * w.time() / mass);
}

// ---- petiole_viscoelasticity ------------------------------------------------------------------------

// A petiole sphere held against a plate at a fixed overlap: the plate's sensed force relaxes as
// F_H relaxation_fraction(t) (within 1 %: the hook lags one step, dt / tau ~ 1e-4), and the sphere feels
// the same force (Newton's third law through World::set_geometry_load).
TEST(PetioleViscoelasticityHook, ClampForceAtAFixedGapRelaxesPerTheRelaxationFunction) {
  WorldSettings ws;
  ws.gravity = Vec3::Zero();
  World w(ws);
  const Material mat = test_material("petiole");
  const int m = w.add_material(mat);
  const int s = w.add_material(test_material("steel", 2e9));
  const double r = 0.005, overlap = 0.02 * r;
  const int plate = w.add_geometry(box(s, Vec3(-0.01, 0.0, 0.0), Vec3(0.01, 0.05, 0.05)));
  SphereDef d = sphere(m, r, Vec3(r - overlap, 0.0, 0.0));
  d.motion = Motion::prescribed;
  w.add_sphere(d);
  w.initialize();
  const double f_h = -w.geometries()[plate].force.x();  // the engine's force before any relaxation
  ASSERT_GT(f_h, 0.0);
  HookSite site;
  site.petiole = {0};
  site.plates = {plate};
  effects::PetioleViscoelasticityParams p;
  p.relaxed_ratio = 0.4;
  p.relaxation_time = 0.02;
  EffectHooks hooks({{"petiole_viscoelasticity", {{"relaxed_ratio", p.relaxed_ratio}, {"relaxation_time", p.relaxation_time}}}},
                    site, w);
  int checked = 0;
  for (double t : {0.1 * p.relaxation_time, p.relaxation_time, 2.0 * p.relaxation_time, 6.0 * p.relaxation_time}) {
    while (w.time() < t) {
      hooks.before_step(w);
      w.step();
    }
    const double sensed = -w.geometries()[plate].force.x();
    EXPECT_NEAR(sensed, f_h * effects::relaxation_fraction(p, w.time()), 0.01 * f_h) << "t = " << w.time();
    EXPECT_NEAR(w.particles().f[0].x(), sensed, 1e-12 * f_h);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  EXPECT_NEAR(-w.geometries()[plate].force.x(), p.relaxed_ratio * f_h, 0.01 * f_h) << "fully relaxed";
}

// ---- measurement_chain ------------------------------------------------------------------------------

// Samples recorded one by one through the hook equal apply_measurement_chain of the whole raw series,
// exactly (the chain is causal), also across a checkpoint of the hook state.
TEST(MeasurementChainHook, RecordedSeriesIsTheChainOfTheRawSeries) {
  effects::MeasurementChainParams p;
  p.cutoff = 120.0;
  p.natural_frequency = 80.0;
  p.damping_ratio = 0.1;
  p.drift = 0.3;
  const double dt = 0.001;
  std::vector<double> raw[3];
  for (int k = 0; k < 800; ++k) {
    const double t = k * dt;
    raw[0].push_back(t > 0.1 ? 100.0 : 0.0);
    raw[1].push_back(50.0 * std::sin(2.0 * std::numbers::pi * 30.0 * t));
    raw[2].push_back(200.0 * t * std::exp(-t / 0.2));
  }
  const std::vector<EffectSetting> on = {
      {"measurement_chain",
       {{"cutoff", p.cutoff}, {"natural_frequency", p.natural_frequency}, {"damping_ratio", p.damping_ratio}, {"drift", p.drift}}}};
  World w;
  w.initialize();
  HookSite site;
  site.sample_interval = dt;
  EffectHooks hooks(on, site, w);
  std::vector<double> rec[3];
  std::stringstream saved;
  for (int k = 0; k < 800; ++k) {
    if (k == 400) {  // resume half-way from a checkpoint into a fresh hook
      hooks.save_state(saved);
      hooks = EffectHooks(on, site, w);
      hooks.load_state(saved, "checkpoint");
    }
    ForceReading r{raw[0][k], raw[1][k], raw[2][k]};
    hooks.on_sample(r);
    rec[0].push_back(r.f_l1);
    rec[1].push_back(r.f_l2);
    rec[2].push_back(r.f_c);
  }
  for (int c = 0; c < 3; ++c) EXPECT_EQ(rec[c], effects::apply_measurement_chain(p, raw[c], dt)) << "channel " << c;
  EXPECT_GT(*std::max_element(rec[0].begin(), rec[0].end()), 110.0) << "the 10 % damped platform overshoots";
}

// ---- checkpoints ------------------------------------------------------------------------------------

// Stateful hooks (broken roots, Maxwell arms, the capillary list) saved with the world half-way and
// restored into a rebuilt world and fresh hooks continue bit-identically.
TEST(EffectHooks, HookStateSurvivesACheckpoint) {
  const std::vector<EffectSetting> on = {
      {"root_anchorage", {{"fibres", 50.0}, {"modulus", 1e7}, {"length", 0.005}}},
      {"petiole_viscoelasticity", {{"relaxed_ratio", 0.5}, {"relaxation_time", 0.01}}},
      {"capillary_cohesion", {{"saturation", 0.2}}},
      {"viscous_drag", {{"coefficient", 2.0}}},
  };
  SmallPull ref;
  EffectHooks ref_hooks(on, ref.site, ref.w);
  std::stringstream world_state, hook_state;
  for (int k = 0; k < 6000; ++k) {
    if (k == 3000) {
      ref.w.save_state(world_state);
      ref_hooks.save_state(hook_state);
    }
    ref_hooks.before_step(ref.w);
    ref.w.step();
  }
  SmallPull resumed;
  EffectHooks hooks(on, resumed.site, resumed.w);
  resumed.w.load_state(world_state);
  hooks.load_state(hook_state, "checkpoint");
  for (int k = 3000; k < 6000; ++k) {
    hooks.before_step(resumed.w);
    resumed.w.step();
  }
  EXPECT_EQ(ref.w.state_hash(), resumed.w.state_hash());
  // The effects did act: without them the run ends elsewhere.
  SmallPull free_run;
  for (int k = 0; k < 6000; ++k) free_run.w.step();
  EXPECT_NE(free_run.w.state_hash(), ref.w.state_hash());
}

}  // namespace
