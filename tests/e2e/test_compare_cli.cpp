// `plantdem compare` as a user meets it, on SYNTHETIC bench files and run folders
// (tests/unit/pull_fixtures.hpp): the report and JSON name the condition, phase and sign of a model
// built 23 % low at the breakout at 0.5 m/s; the HTML report renders in headless Chromium with every
// plot decoded; every bad input ends in one line naming file:line and the fix, a non-zero exit and no
// report or JSON.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "../unit/pull_fixtures.hpp"
#include "cli_runner.hpp"

namespace fs = std::filesystem;
using namespace plantdem::test;

namespace {

using plantdem::e2e::CliRun;
using plantdem::e2e::run_plantdem;
using plantdem::e2e::run_shell;
using plantdem::e2e::slurp;

fs::path fresh_dir(const std::string& name) { return plantdem::e2e::fresh_dir("compare", name); }

const std::vector<double> kSpeeds = {0.1, 0.2, 0.3, 0.4, 0.5};

std::string speed_tag(double v) {
  char b[16];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

/// Two bench repeats per speed and one run folder per speed; the run at 0.5 m/s is 23 % low at breakout.
/// Returns "RUN... --measured CSV..." for the given speeds of runs.
std::string write_bench(const fs::path& d, const std::vector<double>& run_speeds = kSpeeds) {
  std::string runs, meas;
  unsigned seed = 11;
  for (double v : kSpeeds) {
    for (int rep = 0; rep < 2; ++rep) {
      SynthPull m;
      m.speed = v;
      m.pulse *= rep == 0 ? 1.005 : 0.995;
      const fs::path f = d / ("bench_" + speed_tag(v) + "_" + std::to_string(rep) + ".csv");
      write_file(f, pull_csv(m, bench_options(seed++)));
      meas += " " + f.string();
    }
  }
  for (double v : run_speeds) {
    SynthPull s;
    s.speed = v;
    if (v == 0.5) s.breakout_scale = 0.77;
    const fs::path r = d / ("run_" + speed_tag(v));
    write_file(r / "sensors.csv", pull_csv(s, sim_options()));
    runs += " " + r.string();
  }
  return runs + " --measured" + meas;
}

std::string outputs(const fs::path& d) {
  return " --report " + (d / "report").string() + " --json " + (d / "c.json").string();
}

void expect_no_outputs(const fs::path& d) {
  EXPECT_FALSE(fs::exists(d / "report")) << "report left behind";
  EXPECT_FALSE(fs::exists(d / "c.json")) << "json left behind";
  for (const auto& e : fs::directory_iterator(d)) {
    const std::string n = e.path().filename().string();
    EXPECT_EQ(n.find(".tmp"), std::string::npos) << "temporary left: " << e.path();
  }
}

/// Non-zero exit, one error line that names `where` (file:line) and says `word` and `fix`.
void expect_error(const CliRun& r, const std::string& where, const std::string& word,
                  const std::string& fix) {
  EXPECT_NE(r.code, 0);
  const auto pos = r.err.find("plantdem: error: ");
  ASSERT_NE(pos, std::string::npos) << r.err;
  EXPECT_NE(r.err.find(where + ": "), std::string::npos) << "must name " << where << ": " << r.err;
  EXPECT_NE(r.err.find(word), std::string::npos) << "should say '" << word << "': " << r.err;
  EXPECT_NE(r.err.find(fix), std::string::npos) << "should give the fix '" << fix << "': " << r.err;
  EXPECT_EQ(r.err.find('\n', pos), r.err.size() - 1) << "one line: " << r.err;
}

std::string find_on_path(const std::string& name) {
  const char* p = std::getenv("PATH");
  std::stringstream s(p ? p : "");
  std::string dir;
  while (std::getline(s, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / name).c_str(), X_OK) == 0) return (fs::path(dir) / name).string();
  return "";
}

std::string chromium_cmd(const fs::path& d) {
  const fs::path profile = d / "chromium-profile";
  fs::create_directories(profile);
  std::string exe = find_on_path("chromium");
  if (exe.empty()) exe = find_on_path("chromium-browser");
  if (exe.empty()) return "";
  return exe + " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking "
               "--disable-component-update --disable-sync --disable-dev-shm-usage --hide-scrollbars "
               "--virtual-time-budget=10000 --user-data-dir=" + profile.string();
}

std::vector<std::string> img_sources(const std::string& html) {
  std::vector<std::string> out;
  const std::regex img("<img[^>]*src=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

}  // namespace

TEST(CompareCli, NamesTheFailingBreakoutInJsonConsoleAndReport) {
  const fs::path d = fresh_dir("ok");
  const CliRun r = run_plantdem("compare" + write_bench(d) + outputs(d));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("where it fails: breakout peak"), std::string::npos) << r.out;

  const auto j = nlohmann::json::parse(slurp(d / "c.json"));
  const std::string verdict = j["verdict"];
  EXPECT_NE(verdict.find("breakout peak"), std::string::npos) << verdict;
  EXPECT_NE(verdict.find("% low at 0.5 m/s"), std::string::npos) << verdict;
  EXPECT_EQ(j["worst"]["phase"], "breakout");
  EXPECT_EQ(j["worst"]["channel"], "F_L");
  EXPECT_EQ(j["worst"]["sign"], -1);
  EXPECT_DOUBLE_EQ(j["worst"]["pull_speed_m_s"].get<double>(), 0.5);
  EXPECT_NEAR(j["worst"]["error"].get<double>(), -0.22, 0.03);
  ASSERT_EQ(j["conditions"].size(), 5u);
  ASSERT_EQ(j["curves"].size(), 10u);
  for (const auto& c : j["conditions"]) {
    EXPECT_TRUE(c.contains("R_L"));
    EXPECT_TRUE(c.contains("R_C"));
    EXPECT_EQ(c["channels"]["F_L"]["phases"].size(), 5u) << c["label"];
    if (c["pull_speed_m_s"].get<double>() < 0.45) {
      EXPECT_GT(c["R_L"].get<double>(), 0.99);
    }
  }
  for (const auto& c : j["curves"]) EXPECT_NEAR(c["shift_s"].get<double>(), 0.07, 0.003);

  const std::string html = slurp(d / "report" / "index.html");
  EXPECT_NE(html.find("breakout peak"), std::string::npos);
  const auto imgs = img_sources(html);
  EXPECT_EQ(imgs.size(), 5u * 2u + 2u);  // overlay + residual per condition, error by phase for F_L and F_C
  for (const auto& src : imgs) {
    const fs::path png = d / "report" / src;
    ASSERT_TRUE(fs::is_regular_file(png)) << png;
    EXPECT_GT(fs::file_size(png), 1000u) << png;
    EXPECT_EQ(slurp(png).substr(1, 3), "PNG") << png;
  }
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();

  // A second run replaces the report in place.
  const CliRun again = run_plantdem("compare" + write_bench(d) + outputs(d));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_TRUE(fs::is_regular_file(d / "report" / "index.html"));
  for (const auto& e : fs::directory_iterator(d))
    EXPECT_EQ(e.path().filename().string().find(".old"), std::string::npos) << e.path();
}

TEST(CompareCli, ReportRendersInHeadlessChromium) {
  const fs::path d = fresh_dir("chromium");
  const std::string chromium = chromium_cmd(d);
  if (chromium.empty()) GTEST_SKIP() << "chromium not installed (apt-get install chromium): report not rendered";
  const CliRun r = run_plantdem("compare" + write_bench(d) + outputs(d));
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path index = fs::absolute(d / "report" / "index.html");

  const CliRun dom = run_shell(chromium + " --dump-dom file://" + index.string());
  ASSERT_EQ(dom.code, 0) << dom.err;
  const auto imgs = img_sources(dom.out);
  EXPECT_EQ(imgs.size(), 12u) << dom.out.substr(0, 400);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom.out, m, std::regex("data-plots=\"(\\d+)\" data-plots-loaded=\"(\\d+)\"")))
      << dom.out.substr(0, 400);
  EXPECT_EQ(m[1], std::to_string(imgs.size()));
  EXPECT_EQ(m[2], m[1]) << "plots that decoded in the browser";

  const fs::path shot = d / "report.png";
  const CliRun s = run_shell(chromium + " --window-size=1100,1600 --screenshot=" + shot.string() +
                             " file://" + index.string());
  ASSERT_EQ(s.code, 0) << s.err;
  ASSERT_TRUE(fs::is_regular_file(shot));
  EXPECT_GT(fs::file_size(shot), 20000u);  // a rendered page with plots, not a blank one
}

TEST(CompareCli, MissingColumn) {
  const fs::path d = fresh_dir("nocol");
  const std::string args = write_bench(d);
  SynthPull p;
  CsvOptions o = bench_options(3);
  std::string text = pull_csv(p, o);
  // Drop F_L: keep time and F_C only.
  std::stringstream in(text), out;
  for (std::string line; std::getline(in, line);) {
    if (line[0] == '#') { out << line << "\n"; continue; }
    const auto a = line.find(','), b = line.rfind(',');
    out << line.substr(0, a) << line.substr(b) << "\n";
  }
  write_file(d / "bench_0.3_0.csv", out.str());
  const CliRun r = run_plantdem("compare" + args + outputs(d));
  expect_error(r, (d / "bench_0.3_0.csv").string() + ":5", "missing column F_L_N", "add the pull force as F_L_N");
  expect_no_outputs(d);
}

TEST(CompareCli, MixedUnits) {
  const fs::path d = fresh_dir("mixed");
  const std::string args = write_bench(d);
  SynthPull p;
  p.speed = 0.5;
  CsvOptions o = bench_options(5);
  o.f_l_in_kn = true;
  write_file(d / "bench_0.5_1.csv", pull_csv(p, o));
  const CliRun r = run_plantdem("compare" + args + outputs(d));
  expect_error(r, (d / "bench_0.5_1.csv").string() + ":5", "mixed units", "convert this column to F_L_N");
  expect_no_outputs(d);
}

TEST(CompareCli, NonMonotonicTime) {
  const fs::path d = fresh_dir("time");
  const std::string args = write_bench(d);
  std::string text = slurp(d / "bench_0.2_1.csv");
  // Swap data lines 105 and 106 of the file (rows at 0.099 s and 0.100 s).
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::swap(lines[104], lines[105]);
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  write_file(d / "bench_0.2_1.csv", out);
  const CliRun r = run_plantdem("compare" + args + outputs(d));
  expect_error(r, (d / "bench_0.2_1.csv").string() + ":106", "does not increase", "sort the rows by time");
  expect_no_outputs(d);
}

TEST(CompareCli, NanRow) {
  const fs::path d = fresh_dir("nan");
  const std::string args = write_bench(d);
  std::vector<std::string> lines;
  std::stringstream in(slurp(d / "bench_0.4_0.csv"));
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  lines[299] = lines[299].substr(0, lines[299].find(',')) + ",nan,nan";
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  write_file(d / "bench_0.4_0.csv", out);
  const CliRun r = run_plantdem("compare" + args + outputs(d));
  expect_error(r, (d / "bench_0.4_0.csv").string() + ":300", "not a finite number", "fix or delete the row");
  expect_no_outputs(d);
}

TEST(CompareCli, ConditionWithoutSimulatedRun) {
  const fs::path d = fresh_dir("unpaired");
  const std::string args = write_bench(d, {0.1, 0.2, 0.3, 0.4});
  const CliRun r = run_plantdem("compare" + args + outputs(d));
  expect_error(r, (d / "bench_0.5_0.csv").string() + ":2", "no simulated run has this condition",
               "run the pull simulation at 0.5 m/s");
  expect_no_outputs(d);
}

TEST(CompareCli, RunFolderWithoutSensors) {
  const fs::path d = fresh_dir("nosensors");
  const std::string args = write_bench(d);
  fs::create_directories(d / "empty_run");
  const CliRun r =
      run_plantdem("compare " + (d / "empty_run").string() + args.substr(args.find(' ', 1)) + outputs(d));
  expect_error(r, (d / "empty_run").string(), "no sensors.csv", "pass a folder written by the pull simulation");
  expect_no_outputs(d);
}

TEST(CompareCli, GnuplotMissingFailsBeforeAnyOutput) {
  const fs::path d = fresh_dir("nognuplot");
  const std::string args = write_bench(d);
  fs::create_directories(d / "emptybin");
  const CliRun r = run_plantdem("compare" + args + outputs(d), "PATH=" + (d / "emptybin").string());
  expect_error(r, "--report", "gnuplot not found", "install gnuplot");
  expect_no_outputs(d);
}
