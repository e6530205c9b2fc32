// `plantdem synth-bench` end to end on the quick configuration: one truth pull at 0.5 m/s (simulated
// once, then served from the pull cache), written as bench CSVs with and without sensor artefacts.
// Checked: compare's reader takes the file (condition, load cells summed to F_L, synthetic header with
// the truth), the noise sd and the zero offset are the ones asked for, the time shift moves the curve
// by exactly the shift and compare finds it, and the same seed gives the same bytes while another seed
// does not. Label slow: the truth pull takes about a minute of one core on a loaded machine.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "analysis/compare.hpp"
#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using namespace plantdem;

namespace {

const fs::path kBeds = fs::path(PLANTDEM_TEST_BED_CACHE);
// Shared by the test processes (one per TEST): the first simulates the truth pull, the rest read it.
// The pull cache key holds the executable's hash, so a rebuilt plantdem simulates again.
const fs::path kPulls = fs::path(PLANTDEM_TEST_BED_CACHE).parent_path() / "test-pulls";

const fs::path& dir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("plantdem_synth_bench_cli_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    io::write_model(p / "plant.h5", pull::compact_plant());
    return p;
  }();
  return d;
}

using plantdem::e2e::slurp;

constexpr double kRate = 500.0, kShift = 0.05, kNoise = 0.8, kOffset = 1.5;

/// Runs synth-bench at 0.5 m/s into dir()/name and returns the bench CSV it wrote.
fs::path synth(const std::string& name, double noise, double offset, double shift, int seed) {
  const fs::path out = dir() / name;
  std::ostringstream args;
  args << "synth-bench --model " << (dir() / "plant.h5").string()
       << " --quick --speed 0.5 --effect viscous_drag"
       << " --set viscous_drag.coefficient=20 --set X4=1.0e5 --noise " << noise << " --offset " << offset
       << " --rate " << kRate << " --shift " << shift << " --seed " << seed << " --cache " << kPulls.string()
       << " -o " << out.string() << " --json " << (out.string() + ".json");
  const fs::path log = dir() / (name + ".log");
  const int code = plantdem::e2e::run_plantdem_logged(args.str(), log, "PLANTDEM_CACHE=" + kBeds.string());
  EXPECT_EQ(code, 0) << slurp(log);
  return out / "bench_0.5_m_s.csv";
}

struct Files {
  fs::path clean, shifted, noisy, noisy_again, other_seed;
};

const Files& files() {
  static const Files f = [] {
    Files x;
    x.shifted = synth("shifted", 0.0, 0.0, kShift, 3);  // the one that simulates; the rest read the cache
    x.clean = synth("clean", 0.0, 0.0, 0.0, 3);
    x.noisy = synth("noisy", kNoise, kOffset, kShift, 3);
    x.noisy_again = synth("noisy_again", kNoise, kOffset, kShift, 3);
    x.other_seed = synth("other_seed", kNoise, kOffset, kShift, 4);
    return x;
  }();
  return f;
}

TEST(SynthBenchCli, CompareReadsTheBenchFileWithItsConditionAndTruth) {
  const analysis::Recording r = analysis::load_recording(files().noisy, "measured");
  EXPECT_EQ(r.condition.pull_speed, 0.5);
  EXPECT_EQ(r.condition.clamp_mode, analysis::ClampMode::until_no_slip);
  ASSERT_TRUE(r.has("F_L"));  // summed from the two load cells
  ASSERT_TRUE(r.has("F_C"));
  EXPECT_EQ(r.header.at("synthetic"), "true");
  EXPECT_EQ(r.header.at("truth_effects"), "viscous_drag");
  EXPECT_EQ(std::stod(r.header.at("truth.viscous_drag.coefficient")), 20.0);
  EXPECT_EQ(std::stod(r.header.at("truth.X4").substr(0, r.header.at("truth.X4").find(' '))), 1.0e5);
  EXPECT_EQ(r.header.at("seed"), "3");
  // Rows at the bench rate from file time 0.
  ASSERT_GT(r.t.size(), 100u);
  for (std::size_t i = 0; i < r.t.size(); ++i) ASSERT_NEAR(r.t[i], static_cast<double>(i) / kRate, 1e-9);
  // The truth pull broke out: F_L peaks well above the noise (sanity of what the other checks measure).
  double peak = 0.0;
  for (double v : r.channels.at("F_L")) peak = std::max(peak, v);
  EXPECT_GT(peak, 20.0 * kNoise);
}

TEST(SynthBenchCli, NoiseAndOffsetAreTheOnesAskedFor) {
  const analysis::Recording a = analysis::load_recording(files().shifted, "measured");
  const analysis::Recording b = analysis::load_recording(files().noisy, "measured");
  ASSERT_EQ(a.t.size(), b.t.size());
  for (const char* q : {"F_L1", "F_L2", "F_C"}) {
    const auto &x = a.channels.at(q), &y = b.channels.at(q);
    const double n = static_cast<double>(x.size());
    double mean = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) mean += (y[i] - x[i]) / n;
    double var = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) var += (y[i] - x[i] - mean) * (y[i] - x[i] - mean) / (n - 1);
    // Gaussian residual: the mean has standard error sd / sqrt(n), the sample sd a relative standard
    // error 1 / sqrt(2 (n - 1)); 5 standard errors of each (the files print 9 digits, far below that).
    EXPECT_NEAR(mean, kOffset, 5.0 * kNoise / std::sqrt(n)) << q;
    EXPECT_NEAR(std::sqrt(var), kNoise, 5.0 * kNoise / std::sqrt(2.0 * (n - 1))) << q;
  }
  // eta is not a load cell: written without noise or offset.
  EXPECT_EQ(a.channels.at("eta"), b.channels.at("eta"));
}

TEST(SynthBenchCli, ShiftMovesTheCurveByExactlyTheShiftAndCompareFindsIt) {
  const analysis::Recording c = analysis::load_recording(files().clean, "simulated");
  const analysis::Recording s = analysis::load_recording(files().shifted, "measured");
  const std::size_t k = static_cast<std::size_t>(std::lround(kShift * kRate));  // 25 rows
  ASSERT_EQ(s.t.size(), c.t.size() + k);
  for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(s.channels.at("F_L")[i], 0.0) << "bench idle before the pull";
  for (std::size_t i = 0; i < c.t.size(); ++i)
    for (const char* q : {"F_L", "F_C"}) {
      const double want = c.channels.at(q)[i];
      ASSERT_NEAR(s.channels.at(q)[i + k], want, 1e-7 * std::max(1.0, std::abs(want))) << q << " row " << i;
    }
  // compare aligns the noisy, offset file with the clean truth: the shift within one sample, the
  // offset of F_L (two cells, 2 x 1.5 N) within 1 N (its noise sd is 1.13 N; the median over the 25
  // samples of the offset window has a standard error of about 0.3 N).
  const analysis::Recording noisy = analysis::load_recording(files().noisy, "measured");
  // The search is kept to +-0.1 s: compare's Pearson r is taken over the overlap only, and on a 0.4 s
  // pull a shift near the curve's length leaves a short overlap of the tail that can correlate better.
  analysis::CompareOptions opt;
  opt.align.max_shift = 0.1;
  const analysis::CurveComparison cmp = analysis::compare_curve(noisy, c, opt);
  EXPECT_NEAR(cmp.shift, kShift, 1.0 / kRate);
  const analysis::ChannelComparison* fl = cmp.channel("F_L");
  ASSERT_NE(fl, nullptr);
  EXPECT_NEAR(fl->metrics.offset, 2.0 * kOffset, 1.0);
}

TEST(SynthBenchCli, SameSeedSameBytesOtherSeedOtherNoise) {
  const std::string a = slurp(files().noisy), b = slurp(files().noisy_again), c = slurp(files().other_seed);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // Only the seed line and the noise differ: same length of header, same row count.
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), std::count(c.begin(), c.end(), '\n'));
  // The second and later runs read the truth pull from the cache.
  EXPECT_NE(slurp(dir() / "noisy_again.log").find("1 from the cache, 0 to run"), std::string::npos)
      << slurp(dir() / "noisy_again.log");
}

}  // namespace
