// The pull's run.h5 and run.xdmf: the compact plant pulled in the quick configuration
// with particle snapshots every 0.005 s. The snapshot count and spacing follow the interval, the last
// snapshot is the run's final state (its time, step and plate rise equal the run's last sample), every
// particle carries its organ (soil its own id), and every dataset the XDMF sidecar names exists. A run
// interrupted after a checkpoint and resumed equals the straight run bit for bit.
// Label slow: the pull takes about a minute of one core.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "pull/compact_plant.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"

namespace {

using namespace plantdem;
using namespace plantdem::pull;
namespace fs = std::filesystem;

double attr_num(const H5::Group& g, const char* key) {
  double v = 0.0;
  g.openAttribute(key).read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}
long long attr_ll(const H5::Group& g, const char* key) {
  long long v = 0;
  g.openAttribute(key).read(H5::PredType::NATIVE_LLONG, &v);
  return v;
}
std::vector<double> read_doubles(const H5::DataSet& d) {
  hsize_t dims[2] = {0, 1};
  const int rank = d.getSpace().getSimpleExtentDims(dims);
  std::vector<double> v(dims[0] * (rank == 2 ? dims[1] : 1));
  if (!v.empty()) d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}
std::vector<int> read_ints(const H5::DataSet& d) {
  hsize_t n = 0;
  d.getSpace().getSimpleExtentDims(&n);
  std::vector<int> v(n);
  if (n) d.read(v.data(), H5::PredType::NATIVE_INT);
  return v;
}
std::vector<std::string> read_strings(const H5::DataSet& d) {
  hsize_t n = 0;
  d.getSpace().getSimpleExtentDims(&n);
  std::vector<char*> raw(n);
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  if (n) d.read(raw.data(), t);
  std::vector<std::string> out(raw.begin(), raw.end());
  H5Dvlen_reclaim(t.getId(), d.getSpace().getId(), H5P_DEFAULT, raw.data());
  return out;
}

TEST(PullSnapshots, RunFileHoldsSnapshotsWithOrgansAndTheXdmfNamesThem) {
  const Model plant = compact_plant();
  const BinConfig cfg = quick_bin();
  const SettledBed bed = prepare_bed(plant, cfg, fs::path(PLANTDEM_TEST_BED_CACHE), "compact_plant");
  const fs::path dir = fs::path(testing::TempDir()) / "pull_snapshots";
  fs::remove_all(dir);
  PullSpec spec;
  spec.speed = 0.5;
  apply_quick(spec);
  spec.run_dir = dir.string();
  spec.snapshot_interval = 0.005;
  const PullResult r = run_pull(plant, bed, cfg, spec, "compact_plant");
  ASSERT_FALSE(r.samples.empty());
  const Sample& last = r.samples.back();

  ASSERT_TRUE(fs::exists(dir / "run.h5"));
  ASSERT_TRUE(fs::exists(dir / "run.xdmf"));
  EXPECT_FALSE(fs::exists(dir / "run.h5.tmp"));  // renamed by finish()
  H5::Exception::dontPrint();
  H5::H5File f((dir / "run.h5").string(), H5F_ACC_RDONLY);
  H5::Group snaps = f.openGroup("/snapshots");
  const hsize_t n_snap = snaps.getNumObjs();
  // One at t = 0, one per elapsed interval, and the final state unless it fell on an interval: the count
  // is floor(T / interval) + 1 or + 2 (exact counting; T is the run's last sample time).
  const long full = static_cast<long>(std::floor(last.t / spec.snapshot_interval + 1e-9));
  EXPECT_GE(static_cast<long>(n_snap), full + 1) << "T = " << last.t;
  EXPECT_LE(static_cast<long>(n_snap), full + 2) << "T = " << last.t;
  // Snapshot k (before the final one) is written at the first step at or after k * interval: within one
  // time step of it.
  for (hsize_t k = 0; k + 1 < n_snap; ++k) {
    const double t = attr_num(snaps.openGroup(snaps.getObjnameByIdx(k)), "time_s");
    EXPECT_NEAR(t, static_cast<double>(k) * spec.snapshot_interval, r.dt * (1 + 1e-9)) << "snapshot " << k;
  }

  // The last snapshot is the final state: the same time and step as the run's last sample, and its plate
  // position gives the sampled plate rise (both read the same doubles; 1e-12 m is rounding only).
  const H5::Group first = snaps.openGroup(snaps.getObjnameByIdx(0));
  const H5::Group final_snap = snaps.openGroup(snaps.getObjnameByIdx(n_snap - 1));
  EXPECT_DOUBLE_EQ(attr_num(final_snap, "time_s"), last.t);
  EXPECT_EQ(attr_ll(final_snap, "step"), r.steps);
  const std::vector<std::string> geoms = read_strings(f.openDataSet("/geometry_names"));
  const auto left = std::find(geoms.begin(), geoms.end(), "plate_left");
  ASSERT_NE(left, geoms.end());
  const size_t gl = static_cast<size_t>(left - geoms.begin());
  const std::vector<double> g0 = read_doubles(first.openDataSet("geometry_position_m"));
  const std::vector<double> g1 = read_doubles(final_snap.openDataSet("geometry_position_m"));
  EXPECT_NEAR(g1[3 * gl + 2] - g0[3 * gl + 2], last.rise, 1e-12);
  EXPECT_NE(std::find(geoms.begin(), geoms.end(), "plate_right"), geoms.end());

  // Organs: every plant particle carries its model organ, the soil the extra id named "soil".
  const std::vector<std::string> organ_names = read_strings(f.openDataSet("/organ_names"));
  ASSERT_EQ(organ_names.size(), plant.plant.organs.size() + 1);
  EXPECT_EQ(organ_names.back(), "soil");
  const std::vector<int> organ = read_ints(final_snap.openDataSet("organ"));
  ASSERT_EQ(static_cast<int>(organ.size()), r.particles_end);
  const int soil_id = static_cast<int>(plant.plant.organs.size());
  const long soil = std::count(organ.begin(), organ.end(), soil_id);
  EXPECT_EQ(soil, r.soil_particles);
  EXPECT_EQ(static_cast<long>(organ.size()) - soil, r.plant_particles);
  for (int o : organ) EXPECT_TRUE(o >= 0 && o <= soil_id);
  const std::vector<double> x = read_doubles(final_snap.openDataSet("position_m"));
  for (double v : x) ASSERT_TRUE(std::isfinite(v));

  // Sensor series: one row per CSV row, the same last time.
  const std::vector<double> time = read_doubles(f.openDataSet("/sensors/time_s"));
  ASSERT_EQ(time.size(), r.samples.size());
  EXPECT_DOUBLE_EQ(time.back(), last.t);

  // The sidecar: one time step per snapshot, the organ attribute, and every referenced dataset exists.
  std::ifstream in(dir / "run.xdmf");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xdmf = ss.str();
  size_t times = 0;
  for (size_t p = xdmf.find("<Time Value="); p != std::string::npos; p = xdmf.find("<Time Value=", p + 1)) ++times;
  EXPECT_EQ(times, n_snap);
  EXPECT_NE(xdmf.find("Attribute Name=\"organ\""), std::string::npos);
  const std::regex ref(R"(>run\.h5:([^<]+)</DataItem>)");
  size_t refs = 0;
  for (auto it = std::sregex_iterator(xdmf.begin(), xdmf.end(), ref); it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[1].str();
    EXPECT_GT(H5Lexists(f.getId(), path.c_str(), H5P_DEFAULT), 0) << path;
    ++refs;
  }
  EXPECT_GT(refs, n_snap * 8);  // at least the particles' geometry and attributes per snapshot
}

std::vector<double> final_positions(const fs::path& h5, hsize_t* count) {
  H5::H5File f(h5.string(), H5F_ACC_RDONLY);
  H5::Group snaps = f.openGroup("/snapshots");
  *count = snaps.getNumObjs();
  return read_doubles(snaps.openGroup(snaps.getObjnameByIdx(*count - 1)).openDataSet("position_m"));
}

TEST(PullSnapshots, ResumedRunEqualsTheStraightRun) {
  const Model plant = compact_plant();
  const BinConfig cfg = quick_bin();
  const SettledBed bed = prepare_bed(plant, cfg, fs::path(PLANTDEM_TEST_BED_CACHE), "compact_plant");
  const fs::path straight_dir = fs::path(testing::TempDir()) / "pull_straight";
  const fs::path resumed_dir = fs::path(testing::TempDir()) / "pull_resumed";
  fs::remove_all(straight_dir);
  fs::remove_all(resumed_dir);
  PullSpec spec;
  spec.speed = 0.5;
  apply_quick(spec);
  spec.snapshot_interval = 0.005;
  spec.checkpoint_interval = 0.02;
  spec.run_dir = straight_dir.string();
  const PullResult a = run_pull(plant, bed, cfg, spec, "compact_plant");
  ASSERT_TRUE(a.detached);
  ASSERT_TRUE(fs::exists(straight_dir / "checkpoint.bin"));

  // Interrupted half way through the pull, then resumed in the same folder.
  spec.run_dir = resumed_dir.string();
  spec.interrupt_at = 0.5 * a.samples.back().t;
  EXPECT_THROW(run_pull(plant, bed, cfg, spec, "compact_plant"), std::exception);
  ASSERT_TRUE(fs::exists(resumed_dir / "checkpoint.bin"));
  EXPECT_TRUE(fs::exists(resumed_dir / "run.h5.tmp"));
  EXPECT_FALSE(fs::exists(resumed_dir / "run.h5"));
  spec.interrupt_at = 0.0;
  spec.resume = true;
  const PullResult b = run_pull(plant, bed, cfg, spec, "compact_plant");

  // Bit-identical continuation (World::save_state's contract, the ledger and the protocol state saved
  // whole): every sample and every summary value equal exactly.
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &x = a.samples[k], &y = b.samples[k];
    ASSERT_EQ(x.t, y.t) << k;
    EXPECT_EQ(x.f_l1, y.f_l1) << k;
    EXPECT_EQ(x.f_l2, y.f_l2) << k;
    EXPECT_EQ(x.f_c, y.f_c) << k;
    EXPECT_EQ(x.eta, y.eta) << k;
    EXPECT_EQ(x.v_plant, y.v_plant) << k;
    EXPECT_EQ(x.rise, y.rise) << k;
    EXPECT_EQ(x.gap, y.gap) << k;
    EXPECT_EQ(x.corm_bottom, y.corm_bottom) << k;
    EXPECT_EQ(x.soil_bonds, y.soil_bonds) << k;
    EXPECT_EQ(x.anchoring_bonds, y.anchoring_bonds) << k;
  }
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.t_touch, b.t_touch);
  EXPECT_EQ(a.t_pull_start, b.t_pull_start);
  EXPECT_EQ(a.t_slip_stop, b.t_slip_stop);
  EXPECT_EQ(a.f_c_slip_stop, b.f_c_slip_stop);
  EXPECT_EQ(a.f_l_peak, b.f_l_peak);
  EXPECT_EQ(a.t_peak, b.t_peak);
  EXPECT_EQ(a.t_detach, b.t_detach);
  EXPECT_EQ(a.f_l_hang, b.f_l_hang);
  EXPECT_EQ(a.carried_soil, b.carried_soil);
  EXPECT_EQ(a.energy_kinetic_end, b.energy_kinetic_end);
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (size_t k = 0; k < a.bonds.size(); ++k) EXPECT_EQ(a.bonds[k].broken, b.bonds[k].broken) << a.bonds[k].kind;
  // The resumed run.h5 was trimmed to the checkpoint and continued: the same snapshots, the same end.
  hsize_t na = 0, nb = 0;
  const std::vector<double> xa = final_positions(straight_dir / "run.h5", &na);
  const std::vector<double> xb = final_positions(resumed_dir / "run.h5", &nb);
  EXPECT_EQ(na, nb);
  EXPECT_EQ(xa, xb);
  H5::H5File fb((resumed_dir / "run.h5").string(), H5F_ACC_RDONLY);
  EXPECT_EQ(read_doubles(fb.openDataSet("/sensors/time_s")).size(), b.samples.size());
}

TEST(PullSnapshots, NegativeIntervalIsRefusedBeforeAnythingRuns) {
  PullSpec spec;
  apply_quick(spec);
  spec.snapshot_interval = -0.005;
  try {
    validate_pull(compact_plant(), quick_bin(), spec, "compact_plant");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--snapshot-interval"), std::string::npos) << e.what();
  }
}

}  // namespace
