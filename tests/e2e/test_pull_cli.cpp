// `plantdem pull` from the command line: bad input ends with exit code 2, a message naming the option,
// and no run folder; a quick pull writes sensors.csv, summary.json and the plot, with a --set parameter
// as used.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <iterator>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace {

namespace fs = std::filesystem;

using plantdem::e2e::CliRun;

CliRun plantdem(const std::string& args) { return plantdem::e2e::run_plantdem(args); }

fs::path plant_file() {
  static const fs::path f = [] {
    const fs::path p = fs::path(testing::TempDir()) / "compact_plant.h5";
    plantdem::io::write_model(p, plantdem::pull::compact_plant());
    return p;
  }();
  return f;
}

const std::string kCache = std::string(" --bed-cache ") + PLANTDEM_TEST_BED_CACHE + " --threads 1";

TEST(PullCli, BadInputFailsBeforeAnythingRuns) {
  const fs::path out = fs::path(testing::TempDir()) / "pull_cli_bad";
  fs::remove_all(out);
  struct Case {
    std::string args, needle;
  };
  const Case cases[] = {
      {"--speed 0", "--speed"},
      {"--speed -0.3", "--speed"},
      {"--speed 0.3 --plate-height 0.5", "above the petioles"},
      {"--speed 0.3 --clamp-force 100000", "cannot reach"},
  };
  for (const Case& c : cases) {
    const CliRun r = plantdem("pull " + plant_file().string() + " --quick " + c.args + " -o " + out.string() + kCache);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(PullCli, QuickPullWritesTheRunFolder) {
  const fs::path out = fs::path(testing::TempDir()) / "pull_cli_run";
  const fs::path json = fs::path(testing::TempDir()) / "pull_cli_run.json";
  fs::remove_all(out);
  // --set changes a model parameter for this pull only: X4 (the soil bonds' strength) halved, read
  // back from the header of sensors.csv and the summary's command.
  const CliRun r = plantdem("pull " + plant_file().string() + " --quick --speed 0.5 --set X4=5.9e4 -o " + out.string() +
                         " --json " + json.string() + kCache);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("left"), std::string::npos) << "no progress with time left: " << r.err;
  EXPECT_TRUE(fs::exists(out / "sensors.csv"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key : {"F_C_N", "F_L_peak_N", "t_peak_s", "t_detach_s", "hanging_weight_N", "bonds", "wall_s",
                          "particles", "steps"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["detached"].get<bool>());
  EXPECT_NE(j["command"].get<std::string>().find("--set X4=5.9e4"), std::string::npos) << j["command"];
  std::ifstream csv(out / "sensors.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# soil_bond_strength_Pa = 59000\n"), std::string::npos) << text.substr(0, 2000);
  EXPECT_EQ(j["config"], "quick");
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(out / "pull.png"));
  }
}

}  // namespace
