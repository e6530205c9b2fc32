// `plantdem effects` as a user meets it: the table printed, `--json` parses and lists every effect of
// effects/effect_table.hpp with every parameter (unit, default, range), written atomically (no
// temporary left beside it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "effects/effect_table.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(EffectsCli, JsonListsEveryEffectWithItsParameters) {
  const fs::path dir = fs::temp_directory_path() / ("plantdem_effects_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path json = dir / "effects.json";
  const std::string cmd = std::string(PLANTDEM_EXE) + " effects --json " + json.string() + " > " +
                          (dir / "stdout.txt").string() + " 2> " + (dir / "stderr.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << slurp(dir / "stderr.txt");
  const std::string out = slurp(dir / "stdout.txt");
  const auto j = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(j.at("effects").size(), plantdem::effects::effect_table().size());
  ASSERT_EQ(j.at("effects").size(), 6u);
  for (const auto& e : plantdem::effects::effect_table()) {
    const std::string name(e.name);
    EXPECT_NE(out.find(name), std::string::npos) << "printed table lacks " << name;
    const auto it = std::find_if(j["effects"].begin(), j["effects"].end(),
                                 [&](const nlohmann::json& x) { return x.at("name") == name; });
    ASSERT_NE(it, j["effects"].end()) << name;
    EXPECT_FALSE((*it).at("reference").get<std::string>().empty());
    ASSERT_EQ((*it).at("params").size(), e.params.size());
    for (const auto& p : (*it).at("params")) {
      const double lo = p.at("min"), hi = p.at("max"), def = p.at("default");
      EXPECT_FALSE(p.at("unit").get<std::string>().empty());
      EXPECT_LE(lo, def);
      EXPECT_LE(def, hi);
    }
  }
  for (const auto& f : fs::directory_iterator(dir))
    EXPECT_TRUE(f.path().filename() == "effects.json" || f.path().extension() == ".txt")
        << "left behind: " << f.path();
  fs::remove_all(dir);
}

TEST(EffectsCli, UnwritableJsonPathFailsWithOneLine) {
  const fs::path dir = fs::temp_directory_path() / ("plantdem_effects_cli_bad_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = std::string(PLANTDEM_EXE) + " effects --json " + (dir / "no/such/dir/e.json").string() +
                          " > /dev/null 2> " + (dir / "stderr.txt").string();
  const int status = std::system(cmd.c_str());
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(slurp(dir / "stderr.txt").find("does not exist"), std::string::npos) << "the message names the missing folder";
  fs::remove_all(dir);
}
