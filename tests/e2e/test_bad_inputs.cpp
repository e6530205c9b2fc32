// Damaged scans end in one line and an exit code, never a crash or a hang: every file of the shared
// bad-inputs folder (cut, truncated or mutated copies of the sample scans, described in its README)
// goes through `plantdem mesh-to-model FILE -o out.h5 --spheres 8 -q` under a time limit and must exit
// with 2 (bad input) or 3 (a stage could not reach its guarantee), one line on stderr that names the
// file, and no model written. The folder is not part of the repository: without it the test skips.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace fs = std::filesystem;

namespace {

/// Seconds a damaged file may take: the slowest refusal, the cleaning of a mutated sample scan, takes
/// a few; a hang shows up as `timeout`'s exit code 124.
constexpr int kTimeLimitSeconds = 60;

/// `plantdem mesh-to-model` on `scan` under `timeout` (exit 124 when it does not answer in time).
plantdem::e2e::CliRun run_mesh_to_model(const fs::path& scan, const fs::path& dir) {
  return plantdem::e2e::run_plantdem(
      "mesh-to-model '" + scan.string() + "' -o '" + (dir / "out.h5").string() + "' --spheres 8 -q",
      "timeout -k 5 " + std::to_string(kTimeLimitSeconds));
}

}  // namespace

TEST(BadInputs, EachEndsInOneLineAndExitCode) {
  const fs::path folder = fs::path(PLANTDEM_SHARED_DATA) / "bad-inputs";
  if (!fs::is_directory(folder)) GTEST_SKIP() << "shared data absent: " << folder;
  std::vector<fs::path> scans;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && e.path().filename().string().rfind("README", 0) != 0)
      scans.push_back(e.path());
  std::sort(scans.begin(), scans.end());
  ASSERT_FALSE(scans.empty()) << folder << " holds no files";
  const fs::path dir = fs::temp_directory_path() / ("plantdem_bad_inputs_" + std::to_string(::getpid()));
  for (const auto& scan : scans) {
    SCOPED_TRACE(scan.filename().string());
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto r = run_mesh_to_model(scan, dir);
    EXPECT_NE(r.code, -1) << "the shell itself ended by a signal";
    EXPECT_NE(r.code, 124) << "no answer within " << kTimeLimitSeconds << " s";
    EXPECT_LT(r.code, 128) << "ended by signal " << r.code - 128;
    EXPECT_TRUE(r.code == 2 || r.code == 3) << "exit " << r.code << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
    EXPECT_NE(r.err.find(scan.filename().string()), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.h5"));
  }
  fs::remove_all(dir);
}
