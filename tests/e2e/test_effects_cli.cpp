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

#include "cli_runner.hpp"
#include "effects/effect_table.hpp"

namespace fs = std::filesystem;

using plantdem::e2e::slurp;

TEST(EffectsCli, JsonListsEveryEffectWithItsParameters) {
  const fs::path dir = plantdem::e2e::fresh_dir("effects_cli", "json");
  const fs::path json = dir / "effects.json";
  const plantdem::e2e::CliRun r = plantdem::e2e::run_plantdem("effects --json " + json.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string& out = r.out;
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
    EXPECT_EQ(f.path().filename(), "effects.json") << "left behind: " << f.path();
  fs::remove_all(dir);
}

TEST(EffectsCli, UnwritableJsonPathFailsWithOneLine) {
  const fs::path dir = plantdem::e2e::fresh_dir("effects_cli", "bad");
  const plantdem::e2e::CliRun r =
      plantdem::e2e::run_plantdem("effects --json " + (dir / "no/such/dir/e.json").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << "the message names the missing folder";
  fs::remove_all(dir);
}
