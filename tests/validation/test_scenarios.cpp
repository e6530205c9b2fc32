// Validation cases run as scenario files through the runner (the code path of `plantdem run`).
//  - plate_squeeze.toml: a plate moving at constant speed reports the Hertz force it applies, 2 %.
//  - hertz_drop.toml: peak impact force against Hertz theory, 2 %; elastic rebound, 2 %.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "solver/scenario/scenario.hpp"

using namespace plantdem;

namespace {
std::filesystem::path scenario_file(const char* name) {
  return std::filesystem::path(PLANTDEM_SOURCE_DIR) / "tests/validation/scenarios" / name;
}
}  // namespace

TEST(Scenario, PlateSqueezeReportsHertzForce) {
  const auto spec = scenario::parse_scenario_file(scenario_file("plate_squeeze.toml"));
  const auto dir = std::filesystem::temp_directory_path() / "plantdem_plate_squeeze";
  std::filesystem::remove_all(dir);
  const scenario::RunSummary s = scenario::run_scenario(spec, dir);
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / 7.5e7), r = 0.004;
  const double travel = 0.001 * s.final_time;  // the plate touched the sphere at t = 0
  const double hertz = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(0.5 * travel, 1.5);
  const scenario::SensorSummary* fz = s.find("plate_Fz_N");
  ASSERT_NE(fz, nullptr);
  // The particles push the plate up (+z).
  EXPECT_NEAR(fz->last / hertz, 1.0, 0.02) << "plate force " << fz->last << " N, Hertz " << hertz << " N";
  const scenario::SensorSummary* floor = s.find("floor_Fz_N");
  ASSERT_NE(floor, nullptr);
  EXPECT_NEAR(-floor->last / hertz, 1.0, 0.02);
  // The CSV has a header and one row per save interval (plus t = 0).
  std::ifstream csv(dir / "sensors.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) rows += (!line.empty() && line[0] != '#') ? 1 : 0;
  EXPECT_EQ(rows, 1 + 1 + 25);
}

TEST(Scenario, HertzDropPeakForce) {
  const auto spec = scenario::parse_scenario_file(scenario_file("hertz_drop.toml"));
  dem::World w;
  const scenario::RunSummary s = scenario::run_scenario(spec, "", &w);
  const double e_star = 1.0 / (2.0 * (1.0 - 0.09) / 7.5e7), r = 0.004, v = 1.0;
  const double m = 4.0 / 3.0 * M_PI * r * r * r * 2600.0;
  const double dmax = std::pow(15.0 * m * v * v / (16.0 * e_star * std::sqrt(r)), 0.4);
  const double fmax = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(dmax, 1.5);
  EXPECT_NEAR(s.find("floor_Fz_N")->peak() / -fmax, 1.0, 0.02);
  EXPECT_NEAR(w.particles().v[0].z() / v, 1.0, 0.02);
  EXPECT_EQ(s.particles, 1);
  const std::string json = scenario::summary_json(s);
  EXPECT_NE(json.find("\"floor_Fz_N\""), std::string::npos);
  EXPECT_NE(json.find("\"final_time_s\""), std::string::npos);
}
