// `plantdem synth-bench` refuses bad input before anything runs: a clear one-line error naming the
// option, a non-zero exit, no bench file written and no soil bed settled.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path& dir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("plantdem_synth_bench_errors_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    plantdem::io::write_model(p / "plant.h5", plantdem::pull::compact_plant());
    return p;
  }();
  return d;
}

/// Runs synth-bench with `extra` options on the compact plant; expects failure with `text` in stderr.
void expect_refused(const std::string& extra, const std::string& text) {
  const fs::path out = dir() / "out", beds = dir() / "beds";
  const plantdem::e2e::CliRun r = plantdem::e2e::run_plantdem(
      "synth-bench --model " + (dir() / "plant.h5").string() + " --quick -o " + out.string() + " " + extra,
      "PLANTDEM_CACHE=" + beds.string());
  const std::string& err = r.err;
  EXPECT_NE(r.code, 0) << extra;
  EXPECT_NE(err.find(text), std::string::npos) << extra << "\n" << err;
  // One line: the message names the option and the fix, nothing else.
  EXPECT_LE(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out)) << extra;   // nothing written
  EXPECT_FALSE(fs::exists(beds)) << extra;  // nothing settled
}

TEST(SynthBenchErrors, UnknownEffect) { expect_refused("--speed 0.3 --effect no_such_effect", "unknown effect 'no_such_effect'"); }
TEST(SynthBenchErrors, ModelParameterOutOfRange) { expect_refused("--speed 0.3 --set X1=5e12", "X1 = 5e+12 N/m^3 is outside its range"); }
TEST(SynthBenchErrors, UnknownModelParameter) { expect_refused("--speed 0.3 --set X9=1", "unknown model parameter 'X9'"); }
TEST(SynthBenchErrors, EffectParameterWithoutTheEffect) {
  expect_refused("--speed 0.3 --set viscous_drag.coefficient=10", "effect 'viscous_drag' is not switched on");
}
TEST(SynthBenchErrors, EffectParameterOutOfRange) {
  expect_refused("--speed 0.3 --effect viscous_drag --set viscous_drag.coefficient=1e9", "outside its range");
}
TEST(SynthBenchErrors, RateNotPositive) { expect_refused("--speed 0.3 --rate 0", "--rate: sample rate 0 Hz is not positive"); }
TEST(SynthBenchErrors, NegativeNoise) { expect_refused("--speed 0.3 --noise -1", "--noise"); }
TEST(SynthBenchErrors, NegativeShift) { expect_refused("--speed 0.3 --shift -0.1", "--shift"); }
TEST(SynthBenchErrors, SpeedNotANumber) { expect_refused("--speed 0.3,fast", "--speed: 'fast' is not a number"); }
TEST(SynthBenchErrors, SpeedNotPositive) { expect_refused("--speed 0.3,-0.1", "is not positive"); }

}  // namespace
