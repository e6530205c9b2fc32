// Unit tests of model variants and batches of pulls (pull/simulate.hpp): the model parameters' names,
// ranges and reading (X5 as printed in both configurations), applying a variant to copies, bad
// variants refused naming the option, the variant and job keys, the cache file's exact round trip and
// a batch served entirely from the cache (no pull runs), and the recording handed to analysis.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <unistd.h>

#include "pull/compact_plant.hpp"
#include "pull/simulate.hpp"
#include "solver/error.hpp"
#include "support/job_pool.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

void expect_input_error(const std::function<void()>& f, const std::string& where, const std::string& text) {
  try {
    f();
    FAIL() << "no InputError (expected '" << text << "')";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

const Model& plant() {
  static const Model m = compact_plant();
  return m;
}

TEST(ModelParams, PaperCalibratedSetLiesInsideEveryRange) {
  // The paper's optimum (3.1.2) and Table 2's contacts are values the ranges must admit; X1-X5 are read
  // back from the compact plant (built with the calibrated set) and the paper's bin.
  const std::map<std::string, double> paper = {{"X1", 8.15e9}, {"X2", 1.22e9}, {"X3", 6.65e6}, {"X4", 1.18e5},
                                               {"X5", 4.15e6}};
  for (const auto& [name, v] : paper) {
    const ModelParam& p = find_model_param(name, "test");
    EXPECT_LT(p.min, v) << name;
    EXPECT_GT(p.max, v) << name;
    EXPECT_NEAR(model_param_value(plant(), paper_bin(), name), v, 1e-12 * v) << name;
  }
  for (const ModelParam& p : model_params()) {
    EXPECT_LT(p.min, p.max) << p.name;
    const double v = model_param_value(plant(), paper_bin(), p.name);
    EXPECT_GE(v, p.min) << p.name;
    EXPECT_LE(v, p.max) << p.name;
  }
  EXPECT_NEAR(model_param_value(plant(), paper_bin(), "petiole_steel.static_friction"), 0.6135, 1e-15);
  EXPECT_NEAR(model_param_value(plant(), paper_bin(), "soil_soil.restitution"), 0.1230, 1e-15);
}

TEST(ModelParams, X5MeansTheSameSoilInBothConfigurations) {
  // The quick bin doubles gamma with the soil radius (soil_bed.hpp); X5 as printed is the same number.
  EXPECT_NEAR(model_param_value(plant(), quick_bin(), "X5"), 4.15e6, 1e-9 * 4.15e6);
  Model m = plant();
  BinConfig paper = paper_bin(), quick = quick_bin();
  Variant v;
  v.params["X5"] = 2.0e6;
  apply_variant(v, m, paper, "--set");
  apply_variant(v, m, quick, "--set");
  // gamma = X5 x 1e-6 / 2 (taro_defaults.hpp), x2 in the quick bin.
  EXPECT_NEAR(paper.soil.contact.surface_energy, 1.0, 1e-12);
  EXPECT_NEAR(quick.soil.contact.surface_energy, 2.0, 1e-12);
}

TEST(ApplyVariant, ChangesOnlyTheCopiesAndTheNamedQuantities) {
  Model m = plant();
  BinConfig cfg = paper_bin();
  Variant v;
  v.params = {{"X1", 6.0e9}, {"X2", 9.0e8}, {"X3", 4.5e6}, {"X4", 7.0e4}, {"soil_soil.static_friction", 0.5}};
  apply_variant(v, m, cfg, "--set");
  const BondKind* pp = nullptr;
  for (const BondKind& k : m.plant.bond_kinds)
    if (k.name == "petiole_petiole") pp = &k;
  ASSERT_NE(pp, nullptr);
  // The paper sets S_n = S_t and sigma_max = tau_max (2.3.3): one number each.
  EXPECT_EQ(pp->normal_stiffness, 6.0e9);
  EXPECT_EQ(pp->shear_stiffness, 6.0e9);
  EXPECT_EQ(pp->normal_strength, 9.0e8);
  EXPECT_EQ(pp->shear_strength, 9.0e8);
  EXPECT_EQ(cfg.soil.contact.bond_stiffness, 4.5e6);
  EXPECT_EQ(cfg.soil.contact.bond_strength, 7.0e4);
  EXPECT_EQ(model_param_value(m, cfg, "soil_soil.static_friction"), 0.5);
  // Everything else as given: the other bond kind, the other pairs, the surface energy.
  EXPECT_EQ(model_param_value(m, cfg, "petiole_steel.static_friction"), 0.6135);
  EXPECT_EQ(cfg.soil.contact.surface_energy, kSoilSurfaceEnergy);
  for (const BondKind& k : m.plant.bond_kinds) {
    if (k.name != "petiole_petiole") {
      EXPECT_EQ(k.normal_stiffness, 8.15e9) << k.name;
    }
  }
  // The plant as given is untouched.
  EXPECT_EQ(model_param_value(plant(), paper_bin(), "X1"), 8.15e9);
}

TEST(ApplyVariant, PairMissingFromTheModelIsAddedFromThePaperThenChanged) {
  Model m = plant();
  std::erase_if(m.plant.interactions, [](const Interaction& x) {
    return (x.material_a == "soil" && x.material_b == "soil");
  });
  BinConfig cfg = paper_bin();
  EXPECT_EQ(model_param_value(m, cfg, "soil_soil.restitution"), 0.1230);  // Table 2 fallback
  Variant v;
  v.params["soil_soil.restitution"] = 0.3;
  apply_variant(v, m, cfg, "--set");
  EXPECT_EQ(model_param_value(m, cfg, "soil_soil.restitution"), 0.3);
  EXPECT_EQ(model_param_value(m, cfg, "soil_soil.static_friction"), 0.3853);  // the rest of the row kept
}

TEST(ApplyVariant, BadVariantsAreRefusedNamingTheOption) {
  auto apply = [](const Variant& v) {
    Model m = plant();
    BinConfig cfg = paper_bin();
    apply_variant(v, m, cfg, "--set");
  };
  Variant unknown;
  unknown.params["X9"] = 1.0;
  expect_input_error([&] { apply(unknown); }, "--set", "unknown model parameter 'X9'");
  Variant high;
  high.params["X1"] = 5.0e12;
  expect_input_error([&] { apply(high); }, "--set", "X1 = 5e+12 N/m^3 is outside its range");
  Variant nan;
  nan.params["petiole_steel.static_friction"] = std::nan("");
  expect_input_error([&] { apply(nan); }, "--set", "outside its range");
  Variant effect;
  effect.effects = {{"no_such_effect", {}}};
  expect_input_error([&] { apply(effect); }, "--set", "unknown effect 'no_such_effect'");
  Variant param;
  param.effects = {{"viscous_drag", {{"viscosity", 1.0}}}};
  expect_input_error([&] { apply(param); }, "--set", "no parameter 'viscosity'");
  Variant range;
  range.effects = {{"viscous_drag", {{"coefficient", 1e6}}}};
  expect_input_error([&] { apply(range); }, "--set", "outside its range");
  Variant twice;
  twice.effects = {{"viscous_drag", {}}, {"viscous_drag", {}}};
  expect_input_error([&] { apply(twice); }, "--set", "switched on twice");
}

TEST(Assignment, ModelAndEffectParametersByName) {
  Variant v;
  v.effects = {{"viscous_drag", {}}};
  add_assignment(v, "X3=7e6", "--set");
  add_assignment(v, "soil_soil.static_friction=0.45", "--set");
  add_assignment(v, "viscous_drag.coefficient=25", "--set");
  EXPECT_EQ(v.params.at("X3"), 7e6);
  EXPECT_EQ(v.params.at("soil_soil.static_friction"), 0.45);
  EXPECT_EQ(v.effects[0].params.at("coefficient"), 25.0);
  expect_input_error([&] { add_assignment(v, "X3", "--set"); }, "--set", "is not NAME=VALUE");
  expect_input_error([&] { add_assignment(v, "X3=abc", "--set"); }, "--set", "is not a number");
  expect_input_error([&] { add_assignment(v, "X3=1e3", "--set"); }, "--set", "outside its range");
  expect_input_error([&] { add_assignment(v, "X7=1", "--set"); }, "--set", "unknown model parameter");
  expect_input_error([&] { add_assignment(v, "root_anchorage.fibres=10", "--set"); }, "--set",
                     "effect 'root_anchorage' is not switched on");
  expect_input_error([&] { add_assignment(v, "viscous_drag.speed=1", "--set"); }, "--set", "no parameter 'speed'");
}

TEST(VariantKey, OrderFreeAndSensitiveToTheLastDigit) {
  Variant a, b;
  a.effects = {{"viscous_drag", {{"coefficient", 10.0}}}, {"root_anchorage", {}}};
  b.effects = {{"root_anchorage", {}}, {"viscous_drag", {{"coefficient", 10.0}}}};
  a.params["X1"] = b.params["X1"] = 0.1;
  EXPECT_EQ(variant_key(a), variant_key(b));
  b.params["X1"] = std::nextafter(0.1, 1.0);  // one ulp: a different pull, a different key
  EXPECT_NE(variant_key(a), variant_key(b));
  EXPECT_NE(variant_key(Variant{}), variant_key(a));
}

TEST(MergedEffects, VariantReplacesThePlantsEffectOfTheSameName) {
  Model m = plant();
  m.effects = {{"viscous_drag", {{"coefficient", 5.0}}}, {"root_anchorage", {}}};
  Variant v;
  v.effects = {{"viscous_drag", {{"coefficient", 20.0}}}, {"capillary_cohesion", {}}};
  const auto e = merged_effects(m, v);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].name, "viscous_drag");
  EXPECT_EQ(e[0].params.at("coefficient"), 20.0);
  EXPECT_EQ(e[1].name, "root_anchorage");
  EXPECT_EQ(e[2].name, "capillary_cohesion");
}

SimJob job(double speed) {
  SimJob j;
  j.spec.speed = speed;
  return j;
}

TEST(JobKey, ChangesWithWhatShapesThePullOnly) {
  SimOptions opt;
  const std::string k = job_key(plant(), job(0.3), opt);
  EXPECT_EQ(k.size(), 64u);
  EXPECT_EQ(job_key(plant(), job(0.3), opt), k);
  SimJob j = job(0.3);
  j.spec.run_dir = "/elsewhere";
  j.spec.threads = 7;
  EXPECT_EQ(job_key(plant(), j, opt), k);  // output folder and threads do not shape the sensors
  EXPECT_NE(job_key(plant(), job(0.5), opt), k);
  SimJob x1 = job(0.3);
  x1.variant.params["X1"] = 6e9;
  EXPECT_NE(job_key(plant(), x1, opt), k);
  Model other = plant();
  other.plant.particles[3].radius *= 1.0 + 1e-12;
  EXPECT_NE(job_key(other, job(0.3), opt), k);
  Model with_effect = plant();
  with_effect.effects = {{"viscous_drag", {}}};
  EXPECT_NE(job_key(with_effect, job(0.3), opt), k);
  SimOptions paper;
  paper.quick = false;
  EXPECT_NE(job_key(plant(), job(0.3), paper), k);
}

PullResult fake_result(double speed) {
  PullResult r;
  r.spec.speed = speed;
  r.config = "quick";
  for (int i = 0; i < 50; ++i) {
    Sample s;
    s.t = 0.001 * (i + 1);
    s.f_l1 = std::sin(0.37 * i) * 12.3456789012345;
    s.f_l2 = 1.0 / 3.0 + i;
    s.f_c = 0.1 * i * i;
    s.eta = 1.0 + 1.0 / (i + 7);
    s.v_plate = speed;
    s.v_plant = speed * 0.99;
    s.rise = 1e-4 * i;
    s.gap = 0.02 - 1e-5 * i;
    s.corm_bottom = -0.093 + 1e-3 * i;
    s.soil_bonds = 400 - i;
    s.anchoring_bonds = 300 - i;
    r.samples.push_back(s);
  }
  r.t_touch = 0.012;
  r.t_pull_start = 0.0123;
  r.t_slip_stop = -1.0;
  r.f_c_slip_stop = 123.456;
  r.f_l_peak = 98.7654321;
  r.t_peak = 0.2;
  r.t_detach = 0.41;
  r.detached = true;
  r.f_l_hang = 14.2;
  r.plant_mass = 0.31;
  r.carried_soil_mass = 0.12;
  r.carried_soil = 17;
  r.hanging_weight = 4.2;
  r.bonds = {{"soil_plant", 400, 380}, {"petiole_petiole", 900, 2}};
  r.ledger_consistent = true;
  r.soil_particles = 1114;
  r.plant_particles = 65;
  r.particles_start = r.particles_end = 1179;
  r.mass_start = r.mass_end = 3.3;
  r.energy_kinetic_end = 1e-3;
  r.energy_elastic_end = std::numeric_limits<double>::quiet_NaN();  // not finite: kept as NaN
  r.steps = 123456789012L;
  r.dt = 2.2e-6;
  r.rayleigh = 2.2e-5;
  r.wall_seconds = 20.5;
  r.surface = 0.139;
  r.notes = {"contact soil-steel from paper Table 2"};
  return r;
}

void expect_same(const PullResult& a, const PullResult& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const Sample &x = a.samples[i], &y = b.samples[i];
    EXPECT_EQ(x.t, y.t);
    EXPECT_EQ(x.f_l1, y.f_l1);
    EXPECT_EQ(x.f_l2, y.f_l2);
    EXPECT_EQ(x.f_c, y.f_c);
    EXPECT_EQ(x.eta, y.eta);
    EXPECT_EQ(x.v_plate, y.v_plate);
    EXPECT_EQ(x.v_plant, y.v_plant);
    EXPECT_EQ(x.rise, y.rise);
    EXPECT_EQ(x.gap, y.gap);
    EXPECT_EQ(x.corm_bottom, y.corm_bottom);
    EXPECT_EQ(x.soil_bonds, y.soil_bonds);
    EXPECT_EQ(x.anchoring_bonds, y.anchoring_bonds);
  }
  EXPECT_EQ(a.config, b.config);
  EXPECT_EQ(a.t_touch, b.t_touch);
  EXPECT_EQ(a.t_pull_start, b.t_pull_start);
  EXPECT_EQ(a.t_slip_stop, b.t_slip_stop);
  EXPECT_EQ(a.f_c_slip_stop, b.f_c_slip_stop);
  EXPECT_EQ(a.f_l_peak, b.f_l_peak);
  EXPECT_EQ(a.t_peak, b.t_peak);
  EXPECT_EQ(a.t_detach, b.t_detach);
  EXPECT_EQ(a.detached, b.detached);
  EXPECT_EQ(a.f_l_hang, b.f_l_hang);
  EXPECT_EQ(a.plant_mass, b.plant_mass);
  EXPECT_EQ(a.carried_soil_mass, b.carried_soil_mass);
  EXPECT_EQ(a.carried_soil, b.carried_soil);
  EXPECT_EQ(a.hanging_weight, b.hanging_weight);
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (std::size_t i = 0; i < a.bonds.size(); ++i) {
    EXPECT_EQ(a.bonds[i].kind, b.bonds[i].kind);
    EXPECT_EQ(a.bonds[i].formed, b.bonds[i].formed);
    EXPECT_EQ(a.bonds[i].broken, b.bonds[i].broken);
  }
  EXPECT_EQ(a.ledger_consistent, b.ledger_consistent);
  EXPECT_EQ(a.soil_particles, b.soil_particles);
  EXPECT_EQ(a.plant_particles, b.plant_particles);
  EXPECT_EQ(a.particles_start, b.particles_start);
  EXPECT_EQ(a.particles_end, b.particles_end);
  EXPECT_EQ(a.mass_start, b.mass_start);
  EXPECT_EQ(a.energy_kinetic_end, b.energy_kinetic_end);
  EXPECT_EQ(std::isnan(a.energy_elastic_end), std::isnan(b.energy_elastic_end));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.wall_seconds, b.wall_seconds);
  EXPECT_EQ(a.surface, b.surface);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.spec.speed, b.spec.speed);
}

TEST(ResultCache, RoundTripIsExactAndForeignOrTruncatedEntriesAreMisses) {
  const PullResult r = fake_result(0.3);
  const std::string key(64, 'a');
  const std::string text = result_cache_text(r, key);
  const auto back = parse_result_cache(text, key, r.spec);
  ASSERT_TRUE(back.has_value());
  expect_same(r, *back);
  EXPECT_FALSE(parse_result_cache(text, std::string(64, 'b'), r.spec).has_value());
  EXPECT_FALSE(parse_result_cache(text.substr(0, text.size() / 2), key, r.spec).has_value());
  EXPECT_FALSE(parse_result_cache("", key, r.spec).has_value());
}

TEST(Simulate, BatchServedFromTheCacheRunsNoPull) {
  const fs::path dir = fs::temp_directory_path() / ("plantdem_simulate_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SimOptions opt;
  opt.cache_dir = dir;
  // A bed folder that does not exist and may not be created: a batch that needed a bed would fail.
  opt.bed_cache = "/proc/plantdem-no-bed-here";
  std::vector<std::string> lines;
  opt.progress = [&](const std::string& l) { lines.push_back(l); };
  std::vector<SimJob> jobs = {job(0.1), job(0.5)};
  jobs[1].variant.params["X4"] = 9e4;
  fs::create_directories(dir);
  std::vector<PullResult> fakes = {fake_result(0.1), fake_result(0.5)};
  fakes[1].f_l_peak = 55.0;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    std::ofstream(dir / (job_key(plant(), jobs[k], opt) + ".json")) << result_cache_text(fakes[k], job_key(plant(), jobs[k], opt));
  }
  const auto res = simulate(plant(), "compact_plant", jobs, opt);
  ASSERT_EQ(res.size(), 2u);
  expect_same(fakes[0], res[0]);
  expect_same(fakes[1], res[1]);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines[0].find("2 from the cache, 0 to run"), std::string::npos) << lines[0];
  fs::remove_all(dir);
}

TEST(Simulate, BadVariantIsRefusedBeforeAnythingRuns) {
  SimOptions opt;
  opt.bed_cache = "/proc/plantdem-no-bed-here";
  std::vector<SimJob> jobs = {job(0.3), job(0.3)};
  jobs[1].variant.effects = {{"root_anchorage", {{"fibres", -3.0}}}};
  expect_input_error([&] { simulate(plant(), "compact_plant", jobs, opt); }, "compact_plant", "outside its range");
  jobs[1] = job(-0.3);
  expect_input_error([&] { simulate(plant(), "compact_plant", jobs, opt); }, "--speed", "must be positive");
}

TEST(ToRecording, ChannelsInSiWithTheConditionOfTheSpec) {
  PullResult r = fake_result(0.3);
  r.spec.mode = ClampMode::fixed_force;
  r.spec.clamp_force = 300.0;
  const support::Recording rec = to_recording(r, "sim 0.3");
  EXPECT_EQ(rec.source, "sim 0.3");
  EXPECT_EQ(rec.condition.pull_speed, 0.3);
  EXPECT_EQ(rec.condition.clamp_mode, support::ClampMode::fixed_force);
  EXPECT_EQ(rec.condition.clamp_force, 300.0);
  ASSERT_EQ(rec.t.size(), r.samples.size());
  for (std::size_t i = 0; i < rec.t.size(); ++i) {
    EXPECT_EQ(rec.t[i], r.samples[i].t);
    EXPECT_EQ(rec.channels.at("F_L")[i], r.samples[i].f_l1 + r.samples[i].f_l2);  // the two load cells
    EXPECT_EQ(rec.channels.at("F_C")[i], r.samples[i].f_c);
  }
  EXPECT_EQ(rec.units.at("F_L"), "N");
}

// The batch's pool (support/job_pool.hpp): every job runs once into its own slot, whatever the number of
// workers, and a failing job neither stops the others nor hides which job failed first.
TEST(JobPool, EveryJobRunsOnceAndTheLowestFailureIsRethrown) {
  for (int workers : {1, 3, 16}) {
    std::vector<int> runs(10, 0);
    support::run_jobs(runs.size(), workers, [&](std::size_t k) { runs[k] += static_cast<int>(k) + 1; });
    for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k], static_cast<int>(k) + 1) << workers;
  }
  std::vector<int> ran(6, 0);
  try {
    support::run_jobs(ran.size(), 2, [&](std::size_t k) {
      ran[k] = 1;
      if (k == 2 || k == 4) throw std::runtime_error("job " + std::to_string(k));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 2");
  }
  for (int r : ran) EXPECT_EQ(r, 1);
  support::run_jobs(0, 4, [](std::size_t) { FAIL() << "no job to run"; });
  EXPECT_EQ(support::resolve_threads(3), 3);
  EXPECT_GE(support::resolve_threads(0), 1);
}

}  // namespace
