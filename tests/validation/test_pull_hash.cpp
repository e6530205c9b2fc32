// A fixed fingerprint of one short pull: a small compact plant settled in a small quick-scaled bin and
// pulled through approach, clamping until no slip, the pull and the hang. The settled bed and the
// sampled sensor series are hashed bit for bit (FNV-1a over the raw doubles) and compared with literals
// recorded when this test was written, so an unintended numeric change of the engine, the bed or the
// protocol is caught between versions, not only between thread counts or between a straight and a
// resumed run.
//
// The literals change legitimately only with a deliberate change of the numbers: the physics (a contact
// or bond law, the integrator, the time step rule), the protocol (phase rules, sampling), the bed
// generation, or the order of floating-point operations in any of them. Then re-record them, and say
// in the commit message which change moved them and why the new numbers are the intended ones.
//
// The same pull interrupted after a checkpoint and resumed must give the same hash (the protocol's
// state is saved whole). About 15 s of one core in a release build.
//
// A sweep of speeds with a clamp force shares the approach and squeeze (pull/speed_sweep.hpp): each
// speed's series must hash as its own pull from the start does, on two threads against one.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"
#include "pull/speed_sweep.hpp"
#include "solver/error.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

// 64-bit FNV-1a over the bytes of the values it is fed.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  template <class T>
  void add(const T& v) {
    unsigned char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    for (unsigned char c : b) {
      h ^= c;
      h *= 1099511628211ull;
    }
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
  }
};

// A plant half the compact plant's size: a 30 x 30 x 36 mm corm of 3 spheres under 5 mm of soil and a
// tube of 4-sphere rings up to 70 mm, so the plates (50-100 mm above the soil) grip its top rings.
Model small_plant() {
  CompactPlantSpec s;
  s.corm_length = 0.030;
  s.corm_width = 0.030;
  s.corm_height = 0.036;
  s.corm_spheres = 3;
  s.cover = 0.005;
  s.petiole_top = 0.070;
  s.petiole_radius = 0.004;
  return compact_plant(s);
}

// The quick bin's soil in a 120 x 120 mm trough filled 80 mm deep: a few hundred spheres, two soil
// diameters under and around the corm.
BinConfig small_bin() {
  BinConfig c = quick_bin();
  c.trough = {0.120, 0.120, 0.150};
  c.soil.fill_depth = 0.080;
  return c;
}

PullSpec short_pull() {
  PullSpec s;
  apply_quick(s);
  s.speed = 0.5;
  s.hang_time = 0.02;
  s.max_time = 0.2;
  s.threads = 1;
  return s;
}

std::string bed_hash(const SettledBed& b) {
  Fnv f;
  f.add(b.plant_offset.x());
  f.add(b.plant_offset.y());
  f.add(b.plant_offset.z());
  f.add(b.surface);
  for (std::size_t i = 0; i < b.x.size(); ++i) {
    f.add(b.x[i].x());
    f.add(b.x[i].y());
    f.add(b.x[i].z());
    f.add(b.r[i]);
  }
  return f.hex();
}

std::string pull_hash(const PullResult& r) {
  Fnv f;
  for (const Sample& s : r.samples) {
    for (double v : {s.t, s.f_l1, s.f_l2, s.f_c, s.eta, s.v_plate, s.v_plant, s.rise, s.gap, s.corm_bottom})
      f.add(v);
    f.add(s.soil_bonds);
    f.add(s.anchoring_bonds);
  }
  for (double v : {r.t_touch, r.t_pull_start, r.t_slip_stop, r.f_c_slip_stop, r.f_l_peak, r.t_peak,
                   r.t_detach, r.carried_soil_mass, r.mass_end, r.energy_kinetic_end, r.energy_elastic_end})
    f.add(v);
  f.add(r.steps);
  return f.hex();
}

SettledBed settled_bed(const Model& plant, const BinConfig& cfg) {
  const fs::path cache = fs::path(testing::TempDir()) / "pull_hash_beds";
  fs::remove_all(cache);  // settled here, so the hash covers the settling too
  return prepare_bed(plant, cfg, cache, "small_plant");
}

TEST(PullHash, ShortPullGivesTheRecordedBedAndSensorHashes) {
  const Model plant = small_plant();
  const BinConfig cfg = small_bin();
  const SettledBed bed = settled_bed(plant, cfg);
  const PullResult r = run_pull(plant, bed, cfg, short_pull(), "small_plant");
  // The phases the hash is meant to cover all ran: the plates touched, rose, stopped closing, and the
  // plant came out and hung.
  EXPECT_GT(r.t_touch, 0.0);
  EXPECT_GT(r.t_pull_start, 0.0);
  EXPECT_GT(r.t_slip_stop, r.t_pull_start);
  EXPECT_TRUE(r.detached);
  EXPECT_EQ(bed_hash(bed), "f2f0779cef6a243e");
  EXPECT_EQ(pull_hash(r), "3bfad08e8d444d02");
}

TEST(PullHash, ResumedShortPullGivesTheSameHash) {
  const Model plant = small_plant();
  const BinConfig cfg = small_bin();
  const SettledBed bed = settled_bed(plant, cfg);
  PullSpec s = short_pull();
  const PullResult straight = run_pull(plant, bed, cfg, s, "small_plant");
  const fs::path dir = fs::path(testing::TempDir()) / "pull_hash_resumed";
  fs::remove_all(dir);
  s.run_dir = dir.string();
  s.snapshot_interval = 0.0;
  s.checkpoint_interval = 0.01;
  s.interrupt_at = 0.5 * straight.samples.back().t;
  EXPECT_THROW(run_pull(plant, bed, cfg, s, "small_plant"), StageError);
  s.interrupt_at = 0.0;
  s.resume = true;
  const PullResult resumed = run_pull(plant, bed, cfg, s, "small_plant");
  EXPECT_EQ(pull_hash(resumed), pull_hash(straight));
}

// The short pull with a 20 N clamp, as a sweep's speeds are pulled.
PullSpec sweep_pull() {
  PullSpec s = short_pull();
  s.mode = ClampMode::fixed_force;
  s.clamp_force = 20.0;
  s.max_time = 0.0;  // each speed's time limit is its own, set again from the shared rise start
  s.snapshot_interval = 0.0;
  return s;
}

TEST(PullHash, SpeedsSharingTheSqueezeGiveTheHashesOfTheirOwnPulls) {
  const Model plant = small_plant();
  const BinConfig cfg = small_bin();
  const SettledBed bed = settled_bed(plant, cfg);
  PullSpec s = sweep_pull();
  const fs::path dir = fs::path(testing::TempDir()) / "pull_hash_sweep";
  fs::remove_all(dir);
  std::vector<PullSpec> specs;
  std::vector<PullResult> own;
  for (double v : {0.3, 0.5}) {
    s.speed = v;
    own.push_back(run_pull(plant, bed, cfg, s, "small_plant"));
    s.run_dir = (dir / ("pull_" + std::to_string(v))).string();
    specs.push_back(s);
    s.run_dir.clear();
  }
  ASSERT_TRUE(shares_squeeze(specs));
  const std::vector<PullResult> swept = run_speed_sweep(plant, bed, cfg, specs, "small_plant", 2, dir / "shared");
  ASSERT_EQ(swept.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    SCOPED_TRACE(specs[k].speed);
    EXPECT_GT(own[k].t_pull_start, 0.0);
    EXPECT_TRUE(own[k].detached);
    EXPECT_EQ(swept[k].t_pull_start, own[k].t_pull_start);
    EXPECT_EQ(swept[k].spec.speed, specs[k].speed);
    EXPECT_EQ(pull_hash(swept[k]), pull_hash(own[k]));
    EXPECT_TRUE(fs::exists(fs::path(specs[k].run_dir) / "run.h5"));
    EXPECT_FALSE(fs::exists(fs::path(specs[k].run_dir) / "checkpoint.bin")) << "the sweep's own checkpoint is left";
  }
  // The two speeds differ from the rise on, so the hashes above are not one curve twice.
  EXPECT_NE(pull_hash(own[0]), pull_hash(own[1]));
  EXPECT_FALSE(fs::exists(dir / "shared"));
}

// A speed that fails after the shared squeeze (here one that cannot be pulled, found when it starts)
// leaves the other speeds' results standing when the caller collects the failures; without, the
// failure is rethrown once every run has ended.
TEST(PullHash, ASweptSpeedThatFailsLeavesTheOthersResults) {
  const Model plant = small_plant();
  const BinConfig cfg = small_bin();
  const SettledBed bed = settled_bed(plant, cfg);
  PullSpec s = sweep_pull();
  const fs::path dir = fs::path(testing::TempDir()) / "pull_hash_sweep_fails";
  fs::remove_all(dir);
  std::vector<PullSpec> specs;
  for (double v : {0.3, -0.3}) {
    s.speed = v;
    s.run_dir = (dir / ("pull_" + std::to_string(v))).string();
    specs.push_back(s);
  }
  ASSERT_TRUE(shares_squeeze(specs));
  std::vector<std::exception_ptr> errors;
  const std::vector<PullResult> swept =
      run_speed_sweep(plant, bed, cfg, specs, "small_plant", 2, dir / "shared", {}, true, &errors);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_FALSE(errors[0]);
  ASSERT_TRUE(errors[1]);
  EXPECT_THROW(std::rethrow_exception(errors[1]), support::InputError);
  EXPECT_TRUE(swept[0].detached);
  EXPECT_EQ(swept[0].spec.speed, 0.3);
  EXPECT_TRUE(fs::exists(fs::path(specs[0].run_dir) / "run.h5"));
  EXPECT_FALSE(fs::exists(dir / "shared"));
  EXPECT_THROW(run_speed_sweep(plant, bed, cfg, specs, "small_plant", 2, dir / "shared"), support::InputError);
}

}  // namespace
