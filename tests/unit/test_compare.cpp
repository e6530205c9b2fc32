// Reading, pairing and comparing pull curves, on SYNTHETIC curves (tests/unit/pull_fixtures.hpp):
// bench-like files (noise, zero offsets, an earlier clock, 1 kHz) against simulation-like runs (200 Hz),
// one of which is built 23 % low at the breakout so the answer to "where does it fail" is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "analysis/compare.hpp"
#include "analysis/csv_table.hpp"
#include "pull_fixtures.hpp"
#include "solver/error.hpp"

using namespace plantdem::analysis;
using namespace plantdem::test;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("plantdem_compare_unit_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Expects an InputError whose `where` is `where` and whose message contains every piece.
template <class F>
void expect_input_error(F&& f, const std::string& where, const std::vector<std::string>& pieces) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const plantdem::InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_FALSE(e.fix().empty()) << e.what();
    for (const auto& p : pieces) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << p << " in " << e.what();
  }
}

const std::vector<double> kSpeeds = {0.1, 0.2, 0.3, 0.4, 0.5};

struct Bench {
  std::vector<Recording> measured, simulated;
};

/// Two bench repeats per speed (amplitudes 1 % apart, independent noise) and one run per speed;
/// the run at `bad_speed` has its breakout pulse scaled by `scale`.
Bench make_bench(const fs::path& dir, double bad_speed, double scale) {
  Bench b;
  unsigned seed = 1;
  for (double v : kSpeeds) {
    for (int rep = 0; rep < 2; ++rep) {
      SynthPull m;
      m.speed = v;
      m.pulse *= rep == 0 ? 1.005 : 0.995;
      const fs::path f = dir / ("bench_" + std::to_string(v) + "_" + std::to_string(rep) + ".csv");
      write_file(f, pull_csv(m, bench_options(seed++)));
      b.measured.push_back(load_recording(f, "measured"));
    }
    SynthPull s;
    s.speed = v;
    if (std::abs(v - bad_speed) < 1e-9) s.breakout_scale = scale;
    const fs::path f = dir / ("run_" + std::to_string(v)) / "sensors.csv";
    write_file(f, pull_csv(s, sim_options()));
    b.simulated.push_back(load_recording(f, "simulated"));
  }
  return b;
}

}  // namespace

TEST(CompareUnits, NamesSplitAtTheirUnitSuffix) {
  const auto kn = parse_unit_name("F_L_kN", "f.csv:3");
  EXPECT_EQ(kn.quantity, "F_L");
  EXPECT_EQ(kn.unit, "kN");
  EXPECT_EQ(kn.dimension, Dimension::force);
  EXPECT_DOUBLE_EQ(kn.to_si, 1e3);
  EXPECT_EQ(parse_unit_name("F_L1_N", "w").quantity, "F_L1");
  const auto v = parse_unit_name("pull_speed_m_s", "w");
  EXPECT_EQ(v.quantity, "pull_speed");
  EXPECT_EQ(v.dimension, Dimension::velocity);
  const auto ms = parse_unit_name("time_ms", "w");
  EXPECT_EQ(ms.quantity, "time");
  EXPECT_DOUBLE_EQ(ms.to_si, 1e-3);
  EXPECT_DOUBLE_EQ(parse_unit_name("v_plate_mm_s", "w").to_si, 1e-3);
  EXPECT_EQ(parse_unit_name("eta", "w").dimension, Dimension::dimensionless);
  expect_input_error([] { parse_unit_name("F_L_lbf", "f.csv:3"); }, "f.csv:3", {"unknown unit 'lbf'", "F_L_N"});
  expect_input_error([] { parse_unit_name("force", "f.csv:3"); }, "f.csv:3", {"no unit suffix"});
}

TEST(CompareRead, KilonewtonsAreConvertedAndConditionsRead) {
  const fs::path d = fresh_dir("kn");
  SynthPull p;
  p.speed = 0.4;
  CsvOptions o = sim_options();
  o.f_l_in_kn = true;
  write_file(d / "a.csv", pull_csv(p, o));
  const Recording r = load_recording(d / "a.csv", "measured");
  EXPECT_EQ(r.units.at("F_L"), "kN");
  const double t = p.t_pull + p.tau();
  const auto it = std::lower_bound(r.t.begin(), r.t.end(), t - 1e-9);
  EXPECT_NEAR(r.channels.at("F_L")[static_cast<std::size_t>(it - r.t.begin())], p.f_l(*it), 1e-6);
  EXPECT_DOUBLE_EQ(r.condition.pull_speed, 0.4);
  EXPECT_EQ(r.condition.clamp_mode, ClampMode::fixed_force);
  EXPECT_DOUBLE_EQ(r.condition.clamp_force, 300.0);
  EXPECT_EQ(r.condition_line, 2);
  EXPECT_EQ(r.header_line, 5);
}

TEST(CompareRead, TwoLoadCellsSumToThePullForce) {
  const fs::path d = fresh_dir("cells");
  write_file(d / "c.csv", "# pull_speed_m_s = 0.2\ntime_s,F_L1_N,F_L2_N\n0,1,2\n0.1,3,4\n0.2,5,6\n");
  const Recording r = load_recording(d / "c.csv", "measured");
  EXPECT_EQ(r.channels.at("F_L"), (std::vector<double>{3, 7, 11}));
  EXPECT_EQ(r.condition.clamp_mode, ClampMode::until_no_slip);
}

// Spreadsheets save CSVs with a UTF-8 byte order mark: it is not part of the first line, whether that
// line is a condition or the column names.
TEST(CompareRead, AUtf8ByteOrderMarkIsReadPast) {
  const fs::path d = fresh_dir("bom");
  const std::string bom = "\xEF\xBB\xBF";
  const std::string body = "# pull_speed_m_s = 0.2\ntime_s,F_L_N\n0,1\n0.1,3\n0.2,5\n";
  write_file(d / "plain.csv", body);
  write_file(d / "bom.csv", bom + body);
  const Recording plain = load_recording(d / "plain.csv", "measured");
  const Recording with_bom = load_recording(d / "bom.csv", "measured");
  EXPECT_DOUBLE_EQ(with_bom.condition.pull_speed, 0.2);
  EXPECT_EQ(with_bom.t, plain.t);
  EXPECT_EQ(with_bom.channels.at("F_L"), plain.channels.at("F_L"));
  EXPECT_EQ(with_bom.header_line, plain.header_line);
  // The mark before the column names: the first column is still time_s.
  write_file(d / "bom_header.csv", bom + "time_s,F_L_N\n0,1\n0.1,3\n");
  const CsvTable t = read_csv_table(d / "bom_header.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0], "time_s");
  EXPECT_EQ(t.values("F_L_N"), (std::vector<double>{1, 3}));
}

TEST(CompareRead, BadFilesNameFileLineAndFix) {
  const fs::path d = fresh_dir("bad");
  const std::string head = "# pull_speed_m_s = 0.3\n# clamp_force_N = 300\n";
  write_file(d / "nofl.csv", head + "time_s,F_C_N\n0,1\n0.1,2\n");
  expect_input_error([&] { load_recording(d / "nofl.csv", "measured"); }, (d / "nofl.csv").string() + ":3",
                     {"missing column F_L_N"});
  write_file(d / "back.csv", head + "time_s,F_L_N\n0,1\n0.1,2\n0.05,3\n");
  expect_input_error([&] { load_recording(d / "back.csv", "measured"); }, (d / "back.csv").string() + ":6",
                     {"does not increase", "line 5", "sort the rows"});
  write_file(d / "nan.csv", head + "time_s,F_L_N\n0,1\n0.1,nan\n0.2,3\n");
  expect_input_error([&] { load_recording(d / "nan.csv", "measured"); }, (d / "nan.csv").string() + ":5",
                     {"not a finite number", "F_L_N"});
  write_file(d / "nospeed.csv", "# clamp_force_N = 300\ntime_s,F_L_N\n0,1\n0.1,2\n");
  expect_input_error([&] { load_recording(d / "nospeed.csv", "measured"); }, (d / "nospeed.csv").string() + ":2",
                     {"no pull speed", "# pull_speed_m_s = 0.3"});
  write_file(d / "twice.csv", head + "time_s,F_L_N,F_L_kN\n0,1,0.001\n0.1,2,0.002\n");
  expect_input_error([&] { load_recording(d / "twice.csv", "measured"); }, (d / "twice.csv").string() + ":3",
                     {"F_L appears twice"});
  write_file(d / "lbf.csv", head + "time_s,F_L_lbf\n0,1\n0.1,2\n");
  expect_input_error([&] { load_recording(d / "lbf.csv", "measured"); }, (d / "lbf.csv").string() + ":3",
                     {"unknown unit 'lbf'"});
  write_file(d / "forcelen.csv", head + "time_s,F_L_mm\n0,1\n0.1,2\n");
  expect_input_error([&] { load_recording(d / "forcelen.csv", "measured"); }, (d / "forcelen.csv").string() + ":3",
                     {"is a force", "length"});
}

TEST(CompareRead, MixedUnitsAcrossFilesAreRefused) {
  const fs::path d = fresh_dir("mixed");
  SynthPull p;
  CsvOptions o = sim_options();
  write_file(d / "n.csv", pull_csv(p, o));
  o.f_l_in_kn = true;
  write_file(d / "kn.csv", pull_csv(p, o));
  const Recording a = load_recording(d / "n.csv", "measured"), b = load_recording(d / "kn.csv", "measured");
  EXPECT_NO_THROW(check_consistent_units({&a, &a}));
  expect_input_error([&] { check_consistent_units({&a, &b}); }, (d / "kn.csv").string() + ":5",
                     {"mixed units", "F_L is in kN here but in N", "F_L_N"});
}

TEST(Compare, FindsTheBreakoutThatIs23PercentLowAtOneSpeed) {
  const fs::path d = fresh_dir("verdict");
  const Bench b = make_bench(d, 0.5, 0.77);
  const CompareResult r = compare_recordings(b.measured, b.simulated, CompareOptions{});
  ASSERT_EQ(r.conditions.size(), 5u);
  ASSERT_EQ(r.curves.size(), 10u);
  EXPECT_TRUE(r.unused_runs.empty());

  // Expected relative peak error, from the noise-free definitions of the two curves.
  SynthPull m, s;
  m.speed = s.speed = 0.5;
  s.breakout_scale = 0.77;
  double pm = 0, ps = 0;
  for (double t = 0; t < 2.5; t += 1e-4) pm = std::max(pm, m.f_l(t)), ps = std::max(ps, s.f_l(t));
  const double expected = (ps - pm) / pm;  // about -0.22: the weight curve is not scaled

  const Failure& worst = r.failures.front();
  EXPECT_TRUE(worst.beyond_noise);
  EXPECT_EQ(worst.phase, Phase::breakout);
  EXPECT_EQ(worst.quantity, "F_L");
  EXPECT_EQ(worst.measure, "peak");
  EXPECT_NEAR(r.conditions[worst.condition].condition.pull_speed, 0.5, 1e-12);
  EXPECT_LT(worst.error, 0.0);
  EXPECT_NEAR(worst.error, expected, 0.02);
  EXPECT_LT(worst.t_begin, m.t_pull + m.tau());
  EXPECT_GT(worst.t_end, m.t_pull + m.tau());
  EXPECT_NE(r.verdict.find("breakout peak"), std::string::npos) << r.verdict;
  EXPECT_NE(r.verdict.find("% low at 0.5 m/s"), std::string::npos) << r.verdict;

  for (const auto& c : r.curves) {
    EXPECT_NEAR(c.shift, 0.07, 0.003) << c.measured_source;  // bench clock started 0.07 s early
    const auto* fl = c.channel("F_L");
    ASSERT_NE(fl, nullptr);
    EXPECT_NEAR(fl->metrics.offset, 3.0, 0.5);
    const auto* fc = c.channel("F_C");
    ASSERT_NE(fc, nullptr);
    EXPECT_NEAR(fc->metrics.offset, 2.0, 0.5);
    if (std::abs(c.condition.pull_speed - 0.5) > 1e-9) {
      EXPECT_GT(fl->metrics.pearson_r, 0.99);
      EXPECT_LT(std::abs(fl->metrics.peak_error), 0.02);
    }
  }
  // Per-condition summaries: R_L at 0.5 m/s still high (the shape is right), its peak error is not.
  const auto* bad = r.conditions.back().channel("F_L");
  ASSERT_NE(bad, nullptr);
  EXPECT_GT(bad->pearson_r, 0.95);
  EXPECT_NEAR(bad->peak_error, expected, 0.03);
}

TEST(Compare, ModelWithinNoiseIsSaidToMatch) {
  const fs::path d = fresh_dir("null");
  const Bench b = make_bench(d, -1.0, 1.0);
  const CompareResult r = compare_recordings(b.measured, b.simulated, CompareOptions{});
  EXPECT_FALSE(r.failures.front().beyond_noise) << r.failures.front().text;
  EXPECT_EQ(r.verdict.rfind("matches within the measurement noise", 0), 0u) << r.verdict;
}

TEST(Compare, MeasuredConditionWithoutARunNamesFileLineAndFix) {
  const fs::path d = fresh_dir("unpaired");
  Bench b = make_bench(d, -1.0, 1.0);
  b.simulated.pop_back();  // no run at 0.5 m/s
  const std::string f = b.measured[8].source;
  expect_input_error([&] { compare_recordings(b.measured, b.simulated, CompareOptions{}); }, f + ":2",
                     {"measured at 0.5 m/s", "no simulated run", "run the pull simulation at 0.5 m/s"});
}

TEST(Compare, TwoRunsOfOneConditionAreAmbiguous) {
  const fs::path d = fresh_dir("dup");
  Bench b = make_bench(d, -1.0, 1.0);
  b.simulated.push_back(b.simulated.front());
  b.simulated.back().source = "copy/sensors.csv";
  expect_input_error([&] { compare_recordings(b.measured, b.simulated, CompareOptions{}); }, "copy/sensors.csv:2",
                     {"same condition"});
}

TEST(Compare, ClampModeIsPartOfTheCondition) {
  const fs::path d = fresh_dir("mode");
  SynthPull fixed, slip;
  slip.until_no_slip = true;
  write_file(d / "m.csv", pull_csv(slip, bench_options(3)));
  write_file(d / "r" / "sensors.csv", pull_csv(fixed, sim_options()));
  const std::vector<Recording> m = {load_recording(d / "m.csv", "measured")};
  const std::vector<Recording> s = {load_recording(d / "r" / "sensors.csv", "simulated")};
  expect_input_error([&] { compare_recordings(m, s, CompareOptions{}); }, (d / "m.csv").string() + ":2",
                     {"0.3 m/s, clamp until no slip", "0.3 m/s, 300 N clamp"});
}
