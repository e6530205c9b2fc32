#pragma once
// The loop on SYNTHETIC bench data with a hidden truth, as a user runs it: synth-bench makes bench curves
// from a truth the model lacks, diagnose names what is missing, add-effect adds it. Shared by the
// hidden-effect suites; every pull goes through one pull cache and one bed cache in the build folder, so
// the base, its spread and the candidates' probes are simulated once for all cases.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace plantdem::e2e::hidden {

namespace fs = std::filesystem;
using nlohmann::json;

// N, bench noise sigma given to synth-bench on each load cell (under 1 % of the breakout peak).
constexpr double kNoise = 0.8;
inline const std::string kCaches = std::string(" --cache ") + PLANTDEM_TEST_PULL_CACHE + " --bed-cache " +
                                   PLANTDEM_TEST_BED_CACHE;
// Model parameters as candidates: ones that act from the pull on (no new bed to settle per probe).
inline const std::string kParams = " --params X3,X4,petiole_steel.static_friction";

/// The suite's folder (one per process) with the compact plant in it.
inline fs::path work(const std::string& suite) {
  static const fs::path d = [&] {
    const fs::path p = fs::temp_directory_path() / ("plantdem_" + suite + "_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    plantdem::io::write_model(p / "plant.h5", plantdem::pull::compact_plant());
    return p;
  }();
  return d;
}

struct Suite {
  fs::path dir;
  fs::path plant() const { return dir / "plant.h5"; }

  int plantdem(const std::string& args, const std::string& log) const {
    return plantdem::e2e::run_plantdem_logged(args, dir / log);
  }
  std::string log(const std::string& name) const { return slurp(dir / name); }

  /// synth-bench at 0.3 and 0.5 m/s with `truth` (e.g. "--effect E --set E.P=V --bed-seed 11") and the
  /// bench artefacts `artefacts` (noise, offset, shift by default); returns the measured-file arguments.
  std::string bench(const std::string& tag, const std::string& truth, int seed,
                    const std::string& artefacts = "") const {
    const fs::path out = dir / ("bench_" + tag);
    const std::string art = artefacts.empty()
                                ? " --noise " + std::to_string(kNoise) + " --offset 0.3 --rate 1000 --shift 0.05"
                                : artefacts;
    const int rc = plantdem("synth-bench --model " + plant().string() + " --quick --speed 0.3,0.5 " + truth + art +
                                " --seed " + std::to_string(seed) + " -o " + out.string() + kCaches,
                            tag + "_synth.log");
    EXPECT_EQ(rc, 0) << log(tag + "_synth.log");
    std::string files;
    for (const auto& e : fs::directory_iterator(out))
      if (e.path().extension() == ".csv") files += " " + e.path().string();
    return files;
  }

  json diagnose(const std::string& tag, const std::string& measured, const std::string& extra = "") const {
    const fs::path out = dir / (tag + "_diagnose.json");
    const int rc = plantdem("diagnose --model " + plant().string() + " --quick --measured" + measured + kParams +
                                extra + kCaches + " --json " + out.string(),
                            tag + "_diagnose.log");
    EXPECT_EQ(rc, 0) << log(tag + "_diagnose.log");
    return json::parse(slurp(out));
  }

  json add_effect(const std::string& tag, const std::string& effect, const std::string& measured,
                  const std::string& extra = "") const {
    const fs::path out = dir / (tag + "_add.json");
    const int rc = plantdem("add-effect " + effect + " --model " + plant().string() + " --quick --measured" +
                                measured + " --max-evaluations 16 -o " + (dir / (tag + "_plant2.h5")).string() +
                                " --ledger " + (dir / (tag + "_ledger.json")).string() + extra + kCaches +
                                " --json " + out.string(),
                            tag + "_add.log");
    EXPECT_EQ(rc, 0) << log(tag + "_add.log");
    return json::parse(slurp(out));
  }
};

/// The confirmed entry of `name` in a diagnosis JSON (null when it was not confirmed).
inline json confirmed(const json& d, const std::string& name) {
  for (const auto& c : d.at("confirmed").at("candidates"))
    if (c.at("effect") == name) return c;
  return nullptr;
}

}  // namespace plantdem::e2e::hidden
