// `plantdem diagnose`, `add-effect` and `history` as a user meets them, without simulations: every bad
// input ends before the first pull with exit code 2 and one line naming the file (and line) and the fix,
// leaving no JSON and no model behind; `history` prints a ledger, writes its JSON and plots the fall.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../unit/pull_fixtures.hpp"
#include "cli_runner.hpp"
#include "diagnosis/ledger.hpp"
#include "pull/compact_plant.hpp"
#include "solver/io/model_file.hpp"

namespace fs = std::filesystem;
using namespace plantdem::test;

namespace {

using plantdem::e2e::slurp;

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("diagnose", name); }

plantdem::e2e::CliRun plantdem(const std::string& args) { return plantdem::e2e::run_plantdem(args); }

std::string good_csv(double speed, unsigned seed) {
  SynthPull p;
  p.speed = speed;
  return pull_csv(p, bench_options(seed));
}

TEST(DiagnoseCli, BadInputFailsBeforeAnySimulation) {
  const fs::path d = fresh_dir("bad");
  const fs::path model = d / "plant.h5";
  plantdem::io::write_model(model, plantdem::pull::compact_plant());
  write_file(d / "good.csv", good_csv(0.3, 1));
  // A missing F_L column, F_L in kN beside a file in N, time going back, a NaN row.
  {
    std::string s = good_csv(0.3, 2);
    const auto h = s.find("time_s,F_L_N,F_C_N");
    s.replace(h, 18, "time_s,F_X_N,F_C_N");
    write_file(d / "missing.csv", s);
  }
  {
    SynthPull p;
    p.speed = 0.1;
    CsvOptions o = bench_options(3);
    o.f_l_in_kn = true;
    write_file(d / "kn.csv", pull_csv(p, o));
  }
  {
    std::string s = good_csv(0.3, 4);
    const auto a = s.find("\n0.1,");
    const auto b = s.find("\n0.101,");
    ASSERT_NE(a, std::string::npos);
    ASSERT_NE(b, std::string::npos);
    std::string la = s.substr(a + 1, s.find('\n', a + 1) - a - 1), lb = s.substr(b + 1, s.find('\n', b + 1) - b - 1);
    s.replace(b + 1, lb.size(), la);  // a second row at t = 0.1 s after it: time not increasing
    write_file(d / "backwards.csv", s);
  }
  {
    std::string s = good_csv(0.3, 5);
    const auto a = s.find("\n0.2,");
    s.replace(s.find(',', a + 1) + 1, s.find(',', s.find(',', a + 1) + 1) - s.find(',', a + 1) - 1, "nan");
    write_file(d / "nan.csv", s);
  }
  {
    std::string s = good_csv(0.3, 6);
    s.replace(s.find("# pull_speed_m_s = 0.3"), 22, "# pull_speed_m_s = 0  ");
    write_file(d / "speed0.csv", s);
  }
  const std::string m = " --model " + model.string() + " --quick --json " + (d / "out.json").string();
  struct Case {
    std::string args, needle;
  };
  const std::string good = (d / "good.csv").string();
  const Case cases[] = {
      {"diagnose" + m + " --measured " + (d / "missing.csv").string(), "missing.csv"},
      {"diagnose" + m + " --measured " + good + " " + (d / "kn.csv").string(), "kN"},
      {"diagnose" + m + " --measured " + (d / "backwards.csv").string(), "backwards.csv:"},
      {"diagnose" + m + " --measured " + (d / "nan.csv").string(), "nan.csv:"},
      {"diagnose" + m + " --measured " + (d / "speed0.csv").string(), "speed0.csv:"},
      {"diagnose" + m + " --measured " + good + " --effects root_anchorage,wind", "wind"},
      {"diagnose" + m + " --measured " + good + " --effects viscous_drag --probe viscous_drag.coefficient", "EFFECT.PARAM=VALUE"},
      {"diagnose" + m + " --measured " + good + " --effects viscous_drag --probe viscous_drag.coefficient=1e9", "coefficient"},
      {"diagnose" + m + " --measured " + good + " --params X9", "X9"},
      {"add-effect wind" + m + " --measured " + good + " -o " + (d / "p2.h5").string(), "wind"},
      {"add-effect viscous_drag" + m + " --measured " + good + " -o " + model.string(), "-o"},
      {"add-effect viscous_drag" + m + " --measured " + good + " --params viscosity -o " + (d / "p2.h5").string(), "viscosity"},
      {"add-effect viscous_drag" + m + " --measured " + good + " --start coefficient -o " + (d / "p2.h5").string(), "PARAM=VALUE"},
  };
  for (const auto& c : cases) {
    const auto r = plantdem(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
    // One line, and nothing written.
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / "out.json")) << c.args;
    EXPECT_FALSE(fs::exists(d / "p2.h5")) << c.args;
    EXPECT_FALSE(fs::exists(d / "ledger.json")) << c.args;
  }
  fs::remove_all(d);
}

TEST(HistoryCli, PrintsTheLedgerAndPlotsTheFall) {
  const fs::path d = fresh_dir("history");
  using plantdem::diagnosis::LedgerEntry;
  LedgerEntry a{0, "plant.h5", "s0", "", "", {}, 6.0, 0.5, {{"0.1 m/s", 0.1, 4.0, 0.5}, {"0.3 m/s", 0.3, 7.5, 0.5}},
                {"b1.csv"}, "2026-12-17T08:00:00Z", "c"};
  LedgerEntry b{0, "plant2.h5", "s1", "plant.h5", "viscous_drag", {{"viscous_drag", {{"coefficient", 21.0}}}}, 0.6,
                0.5, {{"0.1 m/s", 0.1, 0.55, 0.5}, {"0.3 m/s", 0.3, 0.64, 0.5}}, {"b1.csv"}, "2026-12-17T08:10:00Z", "c"};
  plantdem::diagnosis::append_to_ledger(d / "ledger.json", {a, b});
  const auto r = plantdem("history " + (d / "ledger.json").string() + " --json " + (d / "h.json").string() +
                          " --plot " + (d / "h.png").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("plant2.h5"), std::string::npos);
  EXPECT_NE(r.out.find("viscous_drag"), std::string::npos);
  EXPECT_NE(r.out.find("-90.0 %"), std::string::npos) << r.out;  // 6 N -> 0.6 N
  const auto j = nlohmann::json::parse(slurp(d / "h.json"));
  ASSERT_EQ(j.at("versions").size(), 2u);
  EXPECT_DOUBLE_EQ(j["versions"][1]["rmse_N"].get<double>(), 0.6);
  EXPECT_EQ(j["versions"][1]["effects"][0]["name"], "viscous_drag");
  // A PNG: its 8-byte signature.
  const std::string png = slurp(d / "h.png");
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  // A file that is not a ledger: exit 2 naming it.
  write_file(d / "not.json", "{\"entries\": []}");
  const auto bad = plantdem("history " + (d / "not.json").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("not.json"), std::string::npos);
  fs::remove_all(d);
}

}  // namespace
