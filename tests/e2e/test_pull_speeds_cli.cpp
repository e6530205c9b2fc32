// `plantdem pull --speed` refuses a bad list before anything runs, naming the token at fault: a speed
// that is not a number, not positive, not finite, or given twice (two runs would share one folder).
// Exit code 2, one line, no run folder and no settled bed.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path& dir() {
  static const fs::path d = [] {
    const fs::path p = plantdem::e2e::fresh_dir("pull_speeds", "cli");
    plantdem::io::write_model(p / "plant.h5", plantdem::pull::compact_plant());
    return p;
  }();
  return d;
}

/// Runs pull with `speeds`; expects exit code 2 and one line holding `text`, with nothing written.
void expect_refused(const std::string& speeds, const std::string& text) {
  const fs::path out = dir() / "run", beds = dir() / "beds";
  const plantdem::e2e::CliRun r =
      plantdem::e2e::run_plantdem("pull " + (dir() / "plant.h5").string() + " --quick --speed " + speeds +
                                  " -o " + out.string() + " --bed-cache " + beds.string() + " --threads 1");
  EXPECT_EQ(r.code, 2) << speeds << "\n" << r.err;
  EXPECT_NE(r.err.find(text), std::string::npos) << speeds << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out)) << speeds;   // no run folder
  EXPECT_FALSE(fs::exists(beds)) << speeds;  // no bed settled
}

TEST(PullSpeedsCli, RepeatedSpeed) { expect_refused("0.3,0.5,0.3", "--speed: speed 0.3 m/s given twice"); }
TEST(PullSpeedsCli, Infinite) { expect_refused("0.3,inf", "--speed: pull speed inf m/s is not positive"); }
TEST(PullSpeedsCli, NotANumber) { expect_refused("0.3,fast", "--speed: 'fast' is not a number"); }
// The token at fault, not the last one of the list.
TEST(PullSpeedsCli, NegativeBeforeAGoodOne) {
  expect_refused("-0.1,0.3", "--speed: pull speed -0.1 m/s is not positive");
}
TEST(PullSpeedsCli, Empty) { expect_refused("''", "--speed: no speed given"); }

}  // namespace
