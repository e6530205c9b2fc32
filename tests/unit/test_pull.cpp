// Unit tests of the pull experiment (pull/): the compact plant, input checks that must fail before
// anything runs, the bed key, the surface measure and the bond ledger against the engine.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>

#include "pull/bond_ledger.hpp"
#include "pull/compact_plant.hpp"
#include "pull/planting.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"
#include "solver/error.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;

// Expects an InputError whose where() equals `where` (or whose message contains `text` when given).
void expect_input_error(const std::function<void()>& f, const std::string& where, const std::string& text = "") {
  try {
    f();
    FAIL() << "no InputError for " << where;
  } catch (const InputError& e) {
    if (!where.empty()) {
      EXPECT_EQ(e.where(), where) << e.what();
    }
    if (!text.empty()) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
}

TEST(CompactPlant, CormCarriesTheEllipsoidMassAndEveryParticleIsBonded) {
  const CompactPlantSpec spec;
  const Model m = compact_plant(spec);
  const double a = spec.corm_length / 2, b = spec.corm_width / 2, c = spec.corm_height / 2;
  ASSERT_EQ(m.templates.size(), 1u);
  EXPECT_NEAR(m.templates[0].mass, 1540.0 * 4.0 / 3.0 * M_PI * a * b * c, 1e-12);
  // The petiole's particles carry the tube's real mass (paper eq 11).
  const Organ& pet = m.plant.organs[1];
  double carried = 0.0;
  for (const auto& p : m.plant.particles)
    if (p.organ == 1) carried += p.density * 4.0 / 3.0 * M_PI * std::pow(p.radius, 3);
  EXPECT_NEAR(carried, pet.mass, 1e-9 * pet.mass);
  // One connected body: clump membership plus bonds join every particle.
  const int n = static_cast<int>(m.plant.particles.size());
  std::vector<int> root(n);
  std::iota(root.begin(), root.end(), 0);
  std::function<int(int)> find = [&](int i) { return root[i] == i ? i : root[i] = find(root[i]); };
  for (const auto& bd : m.plant.bonds) root[find(bd.i)] = find(bd.j);
  int first_corm = -1;
  for (int i = 0; i < n; ++i)
    if (m.plant.particles[i].clump == 0) {
      if (first_corm < 0) first_corm = i;
      root[find(i)] = find(first_corm);
    }
  for (int i = 0; i < n; ++i) EXPECT_EQ(find(i), find(0)) << "particle " << i << " is not connected";
  // The corm top lies `cover` below the surface and the petiole reaches the plates' band.
  double corm_top = -1e9, top = -1e9;
  for (const auto& p : m.plant.particles) {
    if (p.clump == 0) corm_top = std::max(corm_top, p.position.z() + p.radius);
    top = std::max(top, p.position.z());
  }
  EXPECT_NEAR(corm_top, -spec.cover, 1e-9);
  EXPECT_GT(top, 0.10);
}

TEST(ValidatePull, RefusesBadSpeedsPlatesAndForcesBeforeRunning) {
  const Model m = compact_plant();
  const BinConfig q = quick_bin();
  PullSpec s;
  s.speed = 0.0;
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--speed");
  s.speed = -0.3;
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--speed");
  s.speed = 0.3;
  s.plates.bottom = 0.5;  // 50 cm: above the 13 cm petiole
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--plate-height", "above the petioles");
  s.plates.bottom = 0.05;
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 1e6;
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--clamp-force", "cannot reach");
  s.clamp_force = -5.0;
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--clamp-force");
  s.clamp_force = 300.0;  // the paper's set force is within reach of the compact plant
  EXPECT_NO_THROW(validate_pull(m, q, s, "plant.h5"));
}

TEST(ValidatePull, RefusesAPlantThatDoesNotFitTheTrough) {
  const BinConfig q = quick_bin();
  const PullSpec s;
  CompactPlantSpec wide;
  wide.corm_length = 0.15;  // 150 mm corm in a 180 mm trough
  wide.corm_width = 0.15;
  wide.corm_height = 0.15;
  expect_input_error([&] { validate_pull(compact_plant(wide), q, s, "wide.h5"); }, "wide.h5", "does not fit");
  CompactPlantSpec deep;
  deep.cover = 0.06;  // corm bottom 143 mm below the surface of a 140 mm bed
  expect_input_error([&] { validate_pull(compact_plant(deep), q, s, "deep.h5"); }, "deep.h5", "below the soil surface");
  // Both fit the paper's trough.
  EXPECT_NO_THROW(validate_pull(compact_plant(wide), paper_bin(), s, "wide.h5"));
}

// The soil's step may not put a plant sphere beyond 20 % of its own Rayleigh step. Quick at its 10 %:
// the soil's step (spheres of 8 mm) is 29 % of the compact plant's smallest sphere's; at the paper's
// 4.6 % it is 13 %, and allowed.
TEST(ValidatePull, RefusesASoilStepTooLongForThePlantsSpheres) {
  const Model m = compact_plant();
  const PullSpec s;
  BinConfig q = quick_bin();
  q.soil_step = true;
  const auto [t, k] = plant_rayleigh_step(m);
  ASSERT_GE(k, 0);
  EXPECT_NEAR(soil_time_step(m, q) / t, 0.29, 0.01);
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "plant.h5: particles[" + std::to_string(k) + "]",
                     "Rayleigh step");
  q.rayleigh_fraction = 0.046;
  EXPECT_NO_THROW(validate_pull(m, q, s, "plant.h5"));
}

// The pull's own share of the Rayleigh step: refused outside (0, kMaxRayleighShare] and beside
// --soil-step (two rules for one step), before anything runs; it leaves the bed's key alone, since the
// bed settles at the configuration's share whatever the pull's.
TEST(ValidatePull, RefusesAPullRayleighShareOutOfRange) {
  const Model m = compact_plant();
  const PullSpec s;
  BinConfig q = paper_bin();
  const std::string bed = bed_key(m, q);
  for (const double bad : {-0.05, 0.25, std::nan("")}) {
    q.pull_rayleigh_fraction = bad;
    expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--rayleigh-fraction", "allowed range");
  }
  q.pull_rayleigh_fraction = 0.08;
  EXPECT_NO_THROW(validate_pull(m, q, s, "plant.h5"));
  EXPECT_EQ(bed_key(m, q), bed);
  q.soil_step = true;
  expect_input_error([&] { validate_pull(m, q, s, "plant.h5"); }, "--rayleigh-fraction", "--soil-step");
}

TEST(BedKey, ChangesWithWhatShapesTheBedOnly) {
  const Model m = compact_plant();
  const BinConfig q = quick_bin();
  const std::string k = bed_key(m, q);
  EXPECT_EQ(k.size(), 16u);
  EXPECT_EQ(k, bed_key(compact_plant(), quick_bin()));
  BinConfig other = q;
  other.soil.contact.surface_energy *= 3.0;   // X5 acts from the pull on
  other.soil.contact.bond_strength *= 2.0;    // X4 too
  EXPECT_EQ(k, bed_key(m, other));
  other.soil.seed = 7;
  EXPECT_NE(k, bed_key(m, other));
  CompactPlantSpec moved;
  moved.cover = 0.02;
  EXPECT_NE(k, bed_key(compact_plant(moved), q));
}

TEST(SoilBed, SurfaceIsTheMedianColumnTop) {
  const TroughSpec t{0.1, 0.1, 0.1};
  std::vector<Vec3> x;
  std::vector<double> r;
  for (int i = 0; i < 25; ++i)
    for (int j = 0; j < 25; ++j)
      for (int k = 0; k < 5; ++k) {
        x.emplace_back(0.002 + 0.004 * i, 0.002 + 0.004 * j, 0.002 + 0.004 * k);
        r.push_back(0.002);
      }
  EXPECT_NEAR(measure_surface(x, r, t), 0.020, 1e-12);
  x.emplace_back(0.05, 0.05, 0.08);  // one stray sphere does not move the median
  r.push_back(0.002);
  EXPECT_NEAR(measure_surface(x, r, t), 0.020, 1e-12);
}

TEST(SoilBed, QuickCountFillsTheDepth) {
  const Model m = compact_plant();
  const BinConfig q = quick_bin();
  const int n = soil_count(m, q);
  const double rm3 = (std::pow(q.soil.radius_max, 4) - std::pow(q.soil.radius_min, 4)) /
                     (4 * (q.soil.radius_max - q.soil.radius_min));
  const double solid = n * 4.0 / 3.0 * M_PI * rm3;
  const double bed = q.trough.length * q.trough.width * q.soil.fill_depth;
  // Solid fraction of the bed without the plant's underground volume, about the assumed 0.55.
  EXPECT_GT(solid / bed, 0.50);
  EXPECT_LT(solid / bed, 0.55);
  EXPECT_EQ(soil_count(m, paper_bin()), 37875);
}

TEST(SoilBed, OverlappingCormSpheresDoNotShrinkTheSoilCount) {
  // A sphere-filled corm overlaps itself: the same corm given as ten copies of each of its spheres has
  // the same real volume, so the bin gets the same soil (the count follows the organ's volume, not the
  // spheres' sum, which would be ten times too large).
  const Model m = compact_plant();
  Model dup = m;
  for (const PlantParticle& q : m.plant.particles)
    for (int c = 0; c < 9; ++c) dup.plant.particles.push_back(q);
  const BinConfig q = quick_bin();
  EXPECT_EQ(soil_count(dup, q), soil_count(m, q));
}

TEST(Planting, RefusesTwoBondKindsOnOneOrganPair) {
  Model m = compact_plant();
  m.plant.bond_kinds.push_back({"other", 1e9, 1e9, 1e8, 1e8});
  m.plant.bonds.back().kind = 2;  // a petiole-petiole bond of another kind
  dem::World w;
  expect_input_error([&] { setup_materials(w, m, {1.0, 1e6, 1e5}, "two.h5"); }, "two.h5: /plant/bonds", "two kinds");
}

// The ledger follows the engine's break decisions by kind: a free sphere and a two-sphere clump, bonded
// to a third sphere and pulled apart by opposite loads until their bonds break.
TEST(BondLedger, FollowsTheEngineThroughBreakage) {
  dem::WorldSettings ws;
  ws.gravity = Vec3::Zero();
  dem::World w(ws);
  const int mat = w.add_material({"m", 1000.0, 1e7, 0.3});
  dem::InteractionParams ip;
  ip.restitution = 0.5;
  ip.static_friction = 0.5;
  ip.bond = dem::BondParams{1e9, 1e9, 2e5, 2e5, {}};  // ~23 N in pure tension (R_B = 6 mm)
  w.interactions().set(mat, mat, ip);
  dem::SphereDef s;
  s.material = mat;
  s.radius = 0.005;
  s.contact_radius = 0.006;
  s.position = Vec3(0, 0, 0);
  const int centre = w.add_sphere(s);
  s.position = Vec3(0.0105, 0.001, 0);
  s.external_force = Vec3(60.0, 10.0, 0.0);
  const int side = w.add_sphere(s);
  ClumpTemplate t;
  t.name = "pair";
  t.spheres = {{Vec3(-0.004, 0, 0), 0.004}, {Vec3(0.004, 0, 0), 0.004}};
  t.mass = 2 * 1000.0 * 4.0 / 3.0 * M_PI * std::pow(0.004, 3);
  t.inertia = Eigen::Matrix3d::Identity() * t.mass * 4e-5;
  t.inertia(0, 0) = t.mass * 1e-5;
  dem::ClumpDef c;
  c.shape = t;
  c.material = mat;
  c.position = Vec3(-0.0145, -0.002, 0.001);
  c.contact_radius_scale = 1.2;
  w.add_clump(c);
  const int member = w.particles().size() - 1;  // the member nearer the centre sphere
  w.particles_mutable().f_ext[member - 1] = Vec3(-30.0, 0.0, 8.0);
  BondLedger ledger;
  const int k = ledger.add_kind("test");
  w.add_bond(centre, side);
  ledger.add(centre, side, k);
  w.add_bond(member, centre);
  ledger.add(member, centre, k);
  w.initialize();
  ledger.attach(w);
  int steps_with_one = 0;
  for (int n = 0; n < 200000 && w.bond_counts().broken < 2; ++n) {
    w.step();
    ledger.after_step(w);
    ASSERT_TRUE(ledger.consistent()) << "step " << n;
    ASSERT_EQ(ledger.broken_total(), w.bond_counts().broken);
    if (ledger.broken(k) == 1) ++steps_with_one;
  }
  EXPECT_EQ(ledger.broken(k), 2);
  EXPECT_EQ(ledger.intact(k), 0);
  EXPECT_GT(steps_with_one, 0);  // the two bonds broke at different steps, both followed
}

}  // namespace
