// Every failure of the command is one line on stderr and exit 2 (input the user can correct) or 3 (a
// stage could not reach its guarantee): a command line CLI11 refuses (which exits 104-109 on its own) and
// an unknown verb, named with the list of verbs; --help and --version still exit 0.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_runner.hpp"

namespace fs = std::filesystem;
using plantdem::e2e::run_plantdem;

namespace {

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(CliErrors, ACommandLineCli11RefusesIsOneLineAndExit2) {
  for (const char* args : {"pull --speed", "mesh-to-model scan.stl -o m.h5 --spheres abc", "effects --no-such-flag",
                           "pull"}) {
    const auto r = run_plantdem(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("plantdem: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--help"), std::string::npos) << "names the help: " << r.err;
  }
}

TEST(CliErrors, AnUnknownVerbListsTheVerbs) {
  const auto r = run_plantdem("mesh2model scan.stl");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("unknown verb 'mesh2model'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mesh-to-model"), std::string::npos) << r.err;
}

TEST(CliErrors, HelpAndVersionStillExit0) {
  EXPECT_EQ(run_plantdem("--version").code, 0);
  EXPECT_EQ(run_plantdem("pull --help").code, 0);
}
