// Output paths checked before any work (solver/output_paths.hpp): an output that is an input by another
// spelling, a hard link or a symbolic link is refused and the input is left byte for byte; two outputs
// that are one file, a folder where a file is meant, a missing or non-folder parent are refused naming
// the option; stale temporaries of a killed write are removed, a live writer's are kept.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/output_paths.hpp"

namespace fs = std::filesystem;
using plantdem::check_outputs;
using plantdem::InputError;
using plantdem::NamedPath;

namespace {

class OutputPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("plantdem_output_paths_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "sub");
    input_ = dir_ / "scan.stl";
    std::ofstream(input_) << "solid x\nendsolid x\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string read(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }
  /// The message of the InputError that check_outputs throws (empty when it throws none).
  std::string refusal(const std::vector<NamedPath>& in, const std::vector<NamedPath>& out,
                      const std::vector<NamedPath>& dirs = {}) {
    try {
      check_outputs(in, out, dirs);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_, input_;
};

TEST_F(OutputPaths, AnOutputThatIsTheInputByAnotherSpellingIsRefusedAndTheInputKept) {
  const std::string before = read(input_);
  const fs::path other_spelling = dir_ / "sub" / ".." / "." / "scan.stl";
  const std::string msg = refusal({{"SCAN", input_}}, {{"--json", other_spelling}});
  EXPECT_NE(msg.find("--json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("same file as the input SCAN"), std::string::npos) << msg;
  EXPECT_EQ(read(input_), before);
}

TEST_F(OutputPaths, HardAndSymbolicLinksToTheInputAreTheSameFile) {
  fs::create_hard_link(input_, dir_ / "hard.stl");
  fs::create_symlink(input_, dir_ / "soft.stl");
  EXPECT_NE(refusal({{"SCAN", input_}}, {{"--clean-mesh", dir_ / "hard.stl"}}), "");
  EXPECT_NE(refusal({{"SCAN", input_}}, {{"-o", dir_ / "soft.stl"}}), "");
}

TEST_F(OutputPaths, TwoOutputsThatAreOneFileAreRefused) {
  const std::string msg = refusal({{"SCAN", input_}}, {{"-o", dir_ / "m.h5"}, {"--json", dir_ / "sub/../m.h5"}});
  EXPECT_NE(msg.find("same file as the output -o"), std::string::npos) << msg;
}

TEST_F(OutputPaths, AFolderWhereAFileIsMeantAndAMissingOrFileParentAreRefusedNamingTheOption) {
  EXPECT_NE(refusal({}, {{"--json", dir_ / "sub"}}).find("names a folder"), std::string::npos);
  EXPECT_NE(refusal({}, {{"--json", dir_ / "nowhere" / "a.json"}}).find("does not exist"), std::string::npos);
  const std::string under_file = refusal({}, {{"--json", input_ / "a.json"}});
  EXPECT_NE(under_file.find("is not a folder"), std::string::npos) << under_file;
  EXPECT_NE(under_file.find("--json"), std::string::npos) << under_file;
  EXPECT_NE(refusal({{"MODEL", input_}}, {}, {{"-o", input_}}), "");
  EXPECT_NE(refusal({}, {}, {{"-o", input_}}).find("names a file"), std::string::npos);
}

TEST_F(OutputPaths, AValidSetPassesAndLeavesNothingBehind) {
  EXPECT_EQ(refusal({{"SCAN", input_}}, {{"-o", dir_ / "m.h5"}, {"--json", dir_ / "sub/m.json"}},
                    {{"-o", dir_ / "run"}}),
            "");
  std::size_t entries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir_)) entries += e.path() != input_ ? 1 : 0;
  EXPECT_EQ(entries, 1u);  // the folder sub/ made by SetUp, nothing else
}

TEST_F(OutputPaths, ARunFolderMayBeMadeWithItsParentsButNotUnderAFile) {
  EXPECT_EQ(refusal({}, {}, {{"-o", dir_ / "a" / "b" / "run"}}), "");
  EXPECT_FALSE(fs::exists(dir_ / "a"));  // checked, not made
  const std::string under_file = refusal({}, {}, {{"-o", input_ / "b" / "run"}});
  EXPECT_NE(under_file.find("is not a folder"), std::string::npos) << under_file;
}

TEST_F(OutputPaths, TheFilesARunFolderWillHoldAreComparedWithTheInputs) {
  const auto files = plantdem::files_in({"-o", dir_}, {"run.h5", "scan.stl"});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[1].option, "-o (scan.stl in it)");
  std::string msg;
  try {
    plantdem::check_not_inputs({{"SCAN", input_}}, files);
  } catch (const InputError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("-o (scan.stl in it)"), std::string::npos) << msg;
  EXPECT_NO_THROW(plantdem::check_not_inputs({{"SCAN", input_}}, plantdem::files_in({"-o", dir_}, {"run.h5"})));
}

TEST_F(OutputPaths, AFolderWrittenAnewMustHoldNoInput) {
  auto outside = [&](const fs::path& replaced) {
    try {
      plantdem::check_inputs_outside({{"--measured", input_}}, {"--report", replaced});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(outside(dir_).find("--report"), std::string::npos);
  EXPECT_NE(outside(dir_ / "sub" / "..").find("--measured"), std::string::npos);
  EXPECT_NE(outside(fs::path(dir_.string() + "/")), "");
  EXPECT_EQ(outside(dir_ / "sub"), "");
  EXPECT_EQ(outside(fs::path(dir_.string() + "_other")), "");  // a prefix of the name is not the folder
}

TEST_F(OutputPaths, StaleTemporariesAreRemovedALiveWritersAreKept) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // reaped: its pid names no process now
  const fs::path target = dir_ / "out.h5";
  const fs::path legacy = dir_ / ".out.h5.tmp123456";
  const fs::path dead = dir_ / (".out.h5.tmp." + std::to_string(child) + ".7");
  const fs::path live = dir_ / (".out.h5.tmp." + std::to_string(::getppid()) + ".1");
  const fs::path other = dir_ / ".other.h5.tmp123";
  for (const auto& p : {legacy, dead, live, other}) std::ofstream(p) << "x";
  plantdem::write_text_atomically(target, "done");
  EXPECT_FALSE(fs::exists(legacy));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));   // the parent process (the test runner's) still runs
  EXPECT_TRUE(fs::exists(other));  // another target's temporary is not ours to remove
  EXPECT_EQ(read(target), "done");
}

}  // namespace
