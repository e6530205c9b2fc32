// Checkpoint and restart, and the run's HDF5/XDMF output (scenario tests/validation/scenarios/
// checkpoint_bed.toml: synthetic; spheres, a bonded block, clumps, a trough and a servo plate).
//  - N steps straight and N/2 + save_state + load_state into a freshly built world + N/2 give the same
//    World::state_hash and the same complete state, byte for byte (tolerance: none; the claim is
//    bit-identity at a given thread count).
//  - The same through `plantdem run --checkpoint-interval` / `--resume` (PLANTDEM_EXE), after the
//    interrupted run's outputs ran past the checkpoint: the resumed run's state hash, sensor summaries,
//    sensors.csv rows and run.h5 (snapshots and time series) equal the straight run's exactly.
//  - run.h5 holds one snapshot per snapshot interval (and t = 0), the last one equal to the world's final
//    positions and velocities bit for bit (they are copied, not computed); its time series equals
//    sensors.csv to the CSV's 10 printed digits (relative 1e-9) and carries units.
//  - run.xdmf is well-formed XML (expat) and every array it names exists in run.h5 with the dimensions
//    it states.
//  - A checkpoint of another version, a truncated or corrupted one, or one of another set-up is refused
//    with an InputError saying so.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#ifdef PLANTDEM_HAVE_EXPAT
#include <expat.h>
#endif

#include "solver/error.hpp"
#include "solver/io/run_output.hpp"
#include "solver/scenario/scenario.hpp"

namespace fs = std::filesystem;
using namespace plantdem;

namespace {

fs::path scenario_file(const char* name) {
  return fs::path(PLANTDEM_SOURCE_DIR) / "tests/validation/scenarios" / name;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("plantdem_ckpt_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string state_bytes(const dem::World& w) {
  std::ostringstream o(std::ios::binary);
  w.save_state(o);
  return o.str();
}

/// The bed with its duration changed (the first half of a run), written beside `dir`.
fs::path bed_with_duration(const fs::path& dir, double duration, const std::string& name = "bed_half.toml") {
  std::string text = slurp(scenario_file("checkpoint_bed.toml"));
  const std::string key = "duration = 0.03";
  const auto at = text.find(key);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, key.size(), "duration = " + std::to_string(duration));
  const fs::path f = dir / name;
  std::ofstream(f) << text;
  return f;
}

/// Data rows of a sensors.csv (comment lines and the column header dropped).
std::vector<std::string> csv_rows(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> rows;
  bool header = false;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    rows.push_back(line);
  }
  return rows;
}

template <class T>
std::vector<T> read_all(const H5::H5File& f, const std::string& path, const H5::PredType& type) {
  H5::DataSet d = f.openDataSet(path);
  const hssize_t n = d.getSpace().getSimpleExtentNpoints();
  std::vector<T> v(static_cast<size_t>(n));
  if (n > 0) d.read(v.data(), type);
  return v;
}

std::vector<std::string> snapshot_names(const H5::H5File& f) {
  H5::Group g = f.openGroup("/snapshots");
  std::vector<std::string> out;
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) out.push_back(g.getObjnameByIdx(k));
  return out;
}

struct CliRun {
  int code = 0;
  std::string err;
};

CliRun run_cli(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / ".stderr.txt";
  const std::string cmd = std::string(PLANTDEM_EXE) + " " + args + " 2> " + err.string() + " > /dev/null";
  const int status = std::system(cmd.c_str());
  const std::string text = slurp(err);
  fs::remove(err);
  return {WEXITSTATUS(status), text};
}

std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Checkpoint, WorldRestoredHalfwayContinuesBitIdentically) {
  const scenario::ScenarioSpec spec = scenario::parse_scenario_file(scenario_file("checkpoint_bed.toml"));
  const long n = 2800;  // bonds form at step 1 and break from about step 1700
  dem::World straight = scenario::build_world(spec);
  straight.run_steps(n);

  dem::World first = scenario::build_world(spec);
  first.run_steps(n / 2);
  std::stringstream saved(std::ios::in | std::ios::out | std::ios::binary);
  first.save_state(saved);
  dem::World second = scenario::build_world(spec);  // a fresh world of the same set-up, at step 0
  ASSERT_NE(second.state_hash(), first.state_hash());
  second.load_state(saved);
  EXPECT_EQ(second.state_hash(), first.state_hash());
  EXPECT_EQ(second.step_count(), n / 2);
  second.run_steps(n / 2);

  EXPECT_EQ(second.state_hash(), straight.state_hash());
  EXPECT_EQ(second.time(), straight.time());
  EXPECT_EQ(second.rebuild_count(), straight.rebuild_count());
  // Every saved member, caches included, is the same bytes.
  EXPECT_TRUE(state_bytes(second) == state_bytes(straight));

  // The case exercises what a checkpoint must carry: contacts, list rebuilds after N/2, bonds intact at
  // the checkpoint that break after it (the contact law taking over), clumps, and the servo plate.
  EXPECT_GT(straight.contact_count(), 50);
  EXPECT_GT(straight.rebuild_count(), first.rebuild_count());
  EXPECT_GT(first.bond_counts().intact, 0);
  EXPECT_GT(straight.bond_counts().broken, first.bond_counts().broken)
      << "no bond broke after the checkpoint: the case no longer tests bond breakage across a restart";
  EXPECT_EQ(straight.bodies().size(), 2);
  const auto& plate = straight.geometries().back();
  EXPECT_EQ(plate.def.name, "plate");
  EXPECT_LT(plate.position.z(), 0.047 - 0.01) << "the servo plate did not come down";
}

TEST(Checkpoint, RefusesOtherVersionTruncationCorruptionAndOtherSetup) {
  const scenario::ScenarioSpec spec = scenario::parse_scenario_file(scenario_file("checkpoint_bed.toml"));
  dem::World w = scenario::build_world(spec);
  w.run_steps(50);
  const std::string good = state_bytes(w);
  const std::uint64_t hash = w.state_hash();
  auto load = [&](const std::string& bytes) {
    return input_error_of([&] {
      dem::World into = scenario::build_world(spec);
      std::istringstream in(bytes, std::ios::binary);
      into.load_state(in);
    });
  };
  EXPECT_EQ(load(good), "");

  std::string other = good;
  const std::uint32_t v = dem::World::kStateVersion + 1;
  std::memcpy(&other[16], &v, sizeof v);  // the version follows the 16 magic bytes
  std::string e = load(other);
  EXPECT_NE(e.find("version " + std::to_string(v)), std::string::npos) << e;
  EXPECT_NE(e.find("reads version " + std::to_string(dem::World::kStateVersion)), std::string::npos) << e;

  for (size_t cut : {size_t{10}, good.size() / 2, good.size() - 1}) {
    e = load(good.substr(0, cut));
    EXPECT_NE(e.find("truncated"), std::string::npos) << "cut at " << cut << ": " << e;
  }
  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x10);
  e = load(flipped);
  EXPECT_FALSE(e.empty()) << "a flipped byte was accepted";

  e = input_error_of([&] {
    dem::World drop = scenario::build_world(scenario::parse_scenario_file(scenario_file("hertz_drop.toml")));
    std::istringstream in(good, std::ios::binary);
    drop.load_state(in);
  });
  EXPECT_NE(e.find("another set-up"), std::string::npos) << e;

  // A refused load leaves the world as it was.
  dem::World keep = scenario::build_world(spec);
  keep.run_steps(50);
  std::istringstream in(good.substr(0, good.size() / 2), std::ios::binary);
  EXPECT_THROW(keep.load_state(in), InputError);
  EXPECT_EQ(keep.state_hash(), hash);
}

TEST(Checkpoint, RunH5HoldsSnapshotsAndTheTimeSeries) {
  const scenario::ScenarioSpec spec = scenario::parse_scenario_file(scenario_file("checkpoint_bed.toml"));
  const fs::path dir = fresh_dir("h5");
  dem::World w;
  const scenario::RunSummary s = scenario::run_scenario(spec, dir, &w);
  ASSERT_TRUE(fs::exists(dir / "run.h5"));
  EXPECT_FALSE(fs::exists(dir / "run.h5.tmp"));
  ASSERT_TRUE(fs::exists(dir / "run.xdmf"));

  H5::H5File f((dir / "run.h5").string(), H5F_ACC_RDONLY);
  // t = 0 and every 0.005 s up to the 0.03 s duration.
  const auto snaps = snapshot_names(f);
  ASSERT_EQ(snaps.size(), 7u);
  EXPECT_EQ(s.snapshots, 7);
  const std::string last = "/snapshots/" + snaps.back();
  long long step = 0;
  f.openGroup(last).openAttribute("step").read(H5::PredType::NATIVE_LLONG, &step);
  EXPECT_EQ(step, w.step_count());
  const auto& p = w.particles();
  const auto x = read_all<double>(f, last + "/position_m", H5::PredType::NATIVE_DOUBLE);
  const auto v = read_all<double>(f, last + "/velocity_m_s", H5::PredType::NATIVE_DOUBLE);
  const auto r = read_all<double>(f, last + "/radius_m", H5::PredType::NATIVE_DOUBLE);
  const auto body = read_all<int>(f, last + "/body", H5::PredType::NATIVE_INT);
  ASSERT_EQ(x.size(), 3u * p.size());
  for (int i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(x[3 * i + k], p.x[i][k]) << "particle " << i;
      ASSERT_EQ(v[3 * i + k], p.v[i][k]) << "particle " << i;
    }
  for (int i = 0; i < p.size(); ++i) {
    EXPECT_EQ(r[i], p.r[i]);
    EXPECT_EQ(body[i], p.body[i]);
  }
  const auto pair = read_all<int>(f, last + "/bond_pair", H5::PredType::NATIVE_INT);
  const auto intact = read_all<int>(f, last + "/bond_intact", H5::PredType::NATIVE_INT);
  ASSERT_EQ(intact.size(), w.bond_i().size());
  int n_intact = 0;
  for (size_t b = 0; b < intact.size(); ++b) {
    EXPECT_EQ(pair[2 * b], w.bond_i()[b]);
    EXPECT_EQ(pair[2 * b + 1], w.bond_j()[b]);
    n_intact += intact[b];
  }
  EXPECT_EQ(n_intact, w.bond_counts().intact);
  const auto gx = read_all<double>(f, last + "/geometry_position_m", H5::PredType::NATIVE_DOUBLE);
  ASSERT_EQ(gx.size(), 3 * w.geometries().size());
  EXPECT_EQ(gx[3 * (w.geometries().size() - 1) + 2], w.geometries().back().position.z());

  // Time series: the CSV's rows and channels, with units.
  const auto rows = csv_rows(dir / "sensors.csv");
  const auto t = read_all<double>(f, "/sensors/time_s", H5::PredType::NATIVE_DOUBLE);
  ASSERT_EQ(t.size(), rows.size());
  std::string units;
  H5::DataSet fz = f.openDataSet("/sensors/plate_Fz_N");
  H5::Attribute ua = fz.openAttribute("units");
  ua.read(ua.getStrType(), units);
  EXPECT_EQ(units, "N");
  std::vector<std::vector<double>> series;
  for (const auto& c : s.sensors) series.push_back(read_all<double>(f, "/sensors/" + c.name, H5::PredType::NATIVE_DOUBLE));
  for (size_t row = 0; row < rows.size(); ++row) {
    std::stringstream ss(rows[row]);
    std::string cell;
    std::vector<double> cells;
    while (std::getline(ss, cell, ',')) cells.push_back(std::stod(cell));
    ASSERT_EQ(cells.size(), 2 + s.sensors.size());
    EXPECT_NEAR(cells[0], t[row], 1e-9 * std::abs(t[row]) + 1e-300);
    for (size_t c = 0; c < s.sensors.size(); ++c)
      EXPECT_NEAR(cells[2 + c], series[c][row], 1e-9 * std::abs(series[c][row]) + 1e-300)
          << s.sensors[c].name << " row " << row;
  }
  // The last row is the final step: the summary's last values, exactly.
  for (size_t c = 0; c < s.sensors.size(); ++c) EXPECT_EQ(series[c].back(), s.sensors[c].last) << s.sensors[c].name;
}

TEST(Checkpoint, XdmfIsXmlNamingArraysOfRunH5) {
#ifndef PLANTDEM_HAVE_EXPAT
  GTEST_SKIP() << "expat not found at configure time";
#else
  const scenario::ScenarioSpec spec = scenario::parse_scenario_file(scenario_file("checkpoint_bed.toml"));
  const fs::path dir = fresh_dir("xdmf");
  scenario::run_scenario(spec, dir);
  const std::string xml = slurp(dir / "run.xdmf");
  struct Item {
    std::string dims, text;
  };
  struct State {
    std::vector<Item> items;
    bool in_item = false;
    int times = 0, temporal = 0;
  } st;
  XML_Parser parser = XML_ParserCreate(nullptr);
  XML_SetUserData(parser, &st);
  XML_SetElementHandler(
      parser,
      [](void* u, const XML_Char* name, const XML_Char** attrs) {
        auto& s = *static_cast<State*>(u);
        std::map<std::string, std::string> a;
        for (int k = 0; attrs[k]; k += 2) a[attrs[k]] = attrs[k + 1];
        if (std::strcmp(name, "DataItem") == 0) {
          s.items.push_back({a["Dimensions"], ""});
          s.in_item = true;
        }
        if (std::strcmp(name, "Time") == 0) ++s.times;
        if (std::strcmp(name, "Grid") == 0 && a["CollectionType"] == "Temporal") ++s.temporal;
      },
      [](void* u, const XML_Char* name) {
        if (std::strcmp(name, "DataItem") == 0) static_cast<State*>(u)->in_item = false;
      });
  XML_SetCharacterDataHandler(parser, [](void* u, const XML_Char* text, int len) {
    auto& s = *static_cast<State*>(u);
    if (s.in_item) s.items.back().text.append(text, static_cast<size_t>(len));
  });
  const bool ok = XML_Parse(parser, xml.data(), static_cast<int>(xml.size()), 1) == XML_STATUS_OK;
  const std::string why = ok ? "" : XML_ErrorString(XML_GetErrorCode(parser));
  XML_ParserFree(parser);
  ASSERT_TRUE(ok) << "run.xdmf is not well-formed XML: " << why;
  EXPECT_EQ(st.temporal, 1);
  H5::H5File f((dir / "run.h5").string(), H5F_ACC_RDONLY);
  EXPECT_EQ(st.times, static_cast<int>(snapshot_names(f).size()));
  ASSERT_GT(st.items.size(), 0u);
  for (const Item& it : st.items) {
    const auto colon = it.text.find(':');
    ASSERT_NE(colon, std::string::npos) << it.text;
    EXPECT_EQ(it.text.substr(0, colon), "run.h5");
    const std::string path = it.text.substr(colon + 1);
    H5::DataSet d;
    try {
      d = f.openDataSet(path);
    } catch (const H5::Exception&) {
      ADD_FAILURE() << "run.xdmf names " << path << ", which run.h5 does not hold";
      continue;
    }
    H5::DataSpace sp = d.getSpace();
    std::vector<hsize_t> dims(static_cast<size_t>(sp.getSimpleExtentNdims()));
    sp.getSimpleExtentDims(dims.data());
    std::string want;
    for (hsize_t x : dims) want += (want.empty() ? "" : " ") + std::to_string(x);
    EXPECT_EQ(it.dims, want) << path;
  }
#endif
}

TEST(Checkpoint, CliResumeAfterAnInterruptionMatchesTheStraightRun) {
  const fs::path dir = fresh_dir("cli");
  const fs::path straight = dir / "straight", resumed = dir / "resumed";
  const std::string bed = scenario_file("checkpoint_bed.toml").string();
  CliRun r = run_cli("run " + bed + " -o " + straight.string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;

  // An interrupted run: checkpointed at t = 0.012 s, its outputs then ran on to 0.018 s (rows and a
  // snapshot beyond the checkpoint), still under the temporary name and without a sidecar. Built from
  // a run stopped at 0.012 s (its checkpoint kept) and a run of the same set-up to 0.018 s.
  const fs::path early = bed_with_duration(dir, 0.012, "bed_early.toml");
  r = run_cli("run " + early.string() + " -o " + resumed.string() + " --checkpoint-interval 0.004", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(resumed / "checkpoint.bin"));
  fs::copy_file(resumed / "checkpoint.bin", dir / "checkpoint_0.012.bin");
  const fs::path late = bed_with_duration(dir, 0.018, "bed_late.toml");
  r = run_cli("run " + late.string() + " -o " + resumed.string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  fs::copy_file(dir / "checkpoint_0.012.bin", resumed / "checkpoint.bin", fs::copy_options::overwrite_existing);
  fs::rename(resumed / "run.h5", resumed / "run.h5.tmp");
  fs::remove(resumed / "run.xdmf");
  EXPECT_GT(csv_rows(resumed / "sensors.csv").size(), 1 + 24u);  // rows beyond the checkpoint's 1 + 24
  r = run_cli("run " + bed + " -o " + resumed.string() + " --resume --checkpoint-interval 0.004", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("resumed"), std::string::npos) << r.err;

  const auto a = nlohmann::json::parse(slurp(straight / "summary.json"));
  const auto b = nlohmann::json::parse(slurp(resumed / "summary.json"));
  EXPECT_EQ(a["state_hash"], b["state_hash"]);
  EXPECT_EQ(a["steps"], b["steps"]);
  EXPECT_EQ(a["sensors"], b["sensors"]);  // last, peak, max and min of every channel
  EXPECT_EQ(b["resumed"], true);
  EXPECT_EQ(csv_rows(straight / "sensors.csv"), csv_rows(resumed / "sensors.csv"));

  H5::H5File fa((straight / "run.h5").string(), H5F_ACC_RDONLY);
  H5::H5File fb((resumed / "run.h5").string(), H5F_ACC_RDONLY);
  EXPECT_FALSE(fs::exists(resumed / "run.h5.tmp"));
  EXPECT_TRUE(fs::exists(resumed / "run.xdmf"));
  const auto sa = snapshot_names(fa), sb = snapshot_names(fb);
  EXPECT_EQ(sa, sb);
  for (const auto& n : sa) {
    const std::string p = "/snapshots/" + n + "/position_m";
    EXPECT_TRUE(read_all<double>(fa, p, H5::PredType::NATIVE_DOUBLE) == read_all<double>(fb, p, H5::PredType::NATIVE_DOUBLE))
        << p;
  }
  EXPECT_TRUE(read_all<double>(fa, "/sensors/kinetic_energy_J", H5::PredType::NATIVE_DOUBLE) ==
              read_all<double>(fb, "/sensors/kinetic_energy_J", H5::PredType::NATIVE_DOUBLE));
}

TEST(Checkpoint, CliRefusesBadCheckpoints) {
  const fs::path dir = fresh_dir("cli_bad");
  const fs::path run = dir / "run";
  const std::string bed = scenario_file("checkpoint_bed.toml").string();
  CliRun r = run_cli("run " + bed + " -o " + run.string() + " --resume", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nothing to resume"), std::string::npos) << r.err;

  const fs::path half = bed_with_duration(dir, 0.002);
  r = run_cli("run " + half.string() + " -o " + run.string() + " --checkpoint-interval 0.001", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string good = slurp(run / "checkpoint.bin");

  std::ofstream(run / "checkpoint.bin", std::ios::binary) << good.substr(0, good.size() / 2);
  r = run_cli("run " + bed + " -o " + run.string() + " --resume", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("checkpoint.bin"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;

  std::string other = good;
  const std::uint32_t v = scenario::kRunCheckpointVersion + 1;
  std::memcpy(&other[16], &v, sizeof v);
  std::ofstream(run / "checkpoint.bin", std::ios::binary) << other;
  r = run_cli("run " + bed + " -o " + run.string() + " --resume", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("checkpoint version " + std::to_string(v)), std::string::npos) << r.err;
}
