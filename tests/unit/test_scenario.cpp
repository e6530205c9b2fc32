// The scenario parser and build_world(): a good file builds; each bad input is refused with an
// InputError naming the field and the allowed range, and nothing is written.
#include <gtest/gtest.h>

#include <filesystem>

#include "solver/error.hpp"
#include "solver/scenario/scenario.hpp"

using namespace plantdem;

namespace {

const char* kBase = R"(
[simulation]
duration = 0.001
[[materials]]
name = "soil"
density = 2600.0
youngs_modulus = 7.5e7
poisson_ratio = 0.3
[[interactions]]
materials = ["soil", "soil"]
restitution = 0.5
static_friction = 0.3
[[particles]]
material = "soil"
radius = 0.004
position = [0.0, 0.0, 0.01]
[[particles]]
material = "soil"
radius = 0.004
position = [0.0, 0.0, 0.02]
[[geometries]]
type = "plane"
name = "floor"
material = "soil"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
)";

std::string with(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  s.replace(at, from.size(), to);
  return s;
}

// The InputError's text for a scenario, or "" when it builds.
std::string error_of(const std::string& text) {
  try {
    scenario::build_world(scenario::parse_scenario_text(text, "case.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Scenario, GoodFileBuilds) {
  EXPECT_EQ(error_of(kBase), "");
  const dem::World w = scenario::build_world(scenario::parse_scenario_text(kBase, "case.toml"));
  EXPECT_EQ(w.particles().size(), 2);
  EXPECT_NEAR(w.dt() / w.rayleigh_step(), 0.046, 1e-12);
}

TEST(Scenario, RefusesBadModulus) {
  const std::string e = error_of(with("youngs_modulus = 7.5e7", "youngs_modulus = -1.0"));
  EXPECT_NE(e.find("materials[0].youngs_modulus"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, inf)"), std::string::npos) << e;
  EXPECT_NE(error_of(with("youngs_modulus = 7.5e7", "youngs_modulus = 0.0")).find("youngs_modulus"), std::string::npos);
}

TEST(Scenario, RefusesPoissonOutsideRange) {
  const std::string e = error_of(with("poisson_ratio = 0.3", "poisson_ratio = 0.6"));
  EXPECT_NE(e.find("poisson_ratio"), std::string::npos) << e;
  EXPECT_NE(e.find("(-1, 0.5]"), std::string::npos) << e;
  EXPECT_EQ(error_of(with("poisson_ratio = 0.3", "poisson_ratio = 0.5")), "");
}

TEST(Scenario, RefusesRestitutionOutsideRange) {
  for (const char* bad : {"restitution = 0.0", "restitution = 1.2"}) {
    const std::string e = error_of(with("restitution = 0.5", bad));
    EXPECT_NE(e.find("interactions[0].restitution"), std::string::npos) << e;
    EXPECT_NE(e.find("(0, 1]"), std::string::npos) << e;
  }
}

TEST(Scenario, RefusesParticleOutsideWalls) {
  const std::string e = error_of(with("position = [0.0, 0.0, 0.01]", "position = [0.0, 0.0, -0.01]"));
  EXPECT_NE(e.find("particles[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("floor"), std::string::npos) << e;
}

TEST(Scenario, RefusesBondToMissingParticle) {
  std::string text = with("static_friction = 0.3", "static_friction = 0.3\n[interactions.bond]\nnormal_stiffness = 1e9\n"
                                                    "critical_normal_stress = 1e5\n");
  text += "[[bonds]]\ni = 0\nj = 7\n";
  const std::string e = error_of(text);
  EXPECT_NE(e.find("bonds[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("particle 7 does not exist"), std::string::npos) << e;
}

TEST(Scenario, RefusesStepAboveRayleighUnlessForced) {
  const std::string text = with("duration = 0.001", "duration = 0.001\ntime_step = 1e-3");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("simulation.time_step"), std::string::npos) << e;
  EXPECT_EQ(error_of(with("duration = 0.001", "duration = 0.001\ntime_step = 1e-3\nforce_time_step = true")), "");
}

// The reader names the true cause: a duration that is infinite (it would run forever) or NaN is the
// duration's fault, not that of the snapshot interval derived from it; a NaN gravity is the gravity's,
// not a time step too large.
TEST(Scenario, RefusesANonFiniteDurationNamingTheDuration) {
  for (const char* bad : {"duration = inf", "duration = nan", "duration = -inf"}) {
    const std::string e = error_of(with("duration = 0.001", bad));
    EXPECT_NE(e.find("simulation.duration"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("not a finite number"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("(0, inf)"), std::string::npos) << bad << ": " << e;
    EXPECT_EQ(e.find("snapshot_interval"), std::string::npos) << bad << ": " << e;
    EXPECT_EQ(e.find("save_interval"), std::string::npos) << bad << ": " << e;
  }
  const std::string e = error_of(with("duration = 0.001", "duration = 0.001\nsnapshot_interval = nan"));
  EXPECT_NE(e.find("simulation.snapshot_interval"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, inf)"), std::string::npos) << e;
}

TEST(Scenario, RefusesANonFiniteGravityNamingTheGravity) {
  for (const char* bad : {"gravity = [0.0, 0.0, nan]", "gravity = [inf, 0.0, -9.81]"}) {
    const std::string e = error_of(with("duration = 0.001", std::string("duration = 0.001\n") + bad));
    EXPECT_NE(e.find("simulation.gravity"), std::string::npos) << bad << ": " << e;
    EXPECT_NE(e.find("not finite"), std::string::npos) << bad << ": " << e;
    EXPECT_EQ(e.find("time step"), std::string::npos) << bad << ": " << e;
  }
}

// A random fill whose spheres, even all at radius_min, would take more of the box than random placement
// can reach is refused at once, naming its count and the limit, before a single placement is tried.
TEST(Scenario, RefusesAnImpossibleRandomFillUpFront) {
  const std::string fill = "[[random_fill]]\nmaterial = \"soil\"\ncount = 100000\nradius_min = 0.004\n"
                           "min = [-0.05, -0.05, 0.03]\nmax = [0.05, 0.05, 0.13]\n";
  const std::string e = error_of(std::string(kBase) + fill);
  EXPECT_NE(e.find("random_fill[0].count"), std::string::npos) << e;
  EXPECT_NE(e.find("about 36 %"), std::string::npos) << e;
  EXPECT_NE(e.find("lower the count"), std::string::npos) << e;
  // A box narrower than a sphere, and a possible fill, which builds.
  std::string narrow = fill;
  narrow.replace(narrow.find("count = 100000"), 14, "count = 10");
  narrow.replace(narrow.find("max = [0.05, 0.05, 0.13]"), 24, "max = [0.05, -0.049, 0.13]");
  EXPECT_NE(error_of(std::string(kBase) + narrow).find("narrower than a sphere"), std::string::npos);
  std::string fine = fill;
  fine.replace(fine.find("count = 100000"), 14, "count = 20");
  EXPECT_EQ(error_of(std::string(kBase) + fine), "");
}

TEST(Scenario, RefusesUnknownKeysAndLaws) {
  EXPECT_NE(error_of(with("static_friction = 0.3", "static_friction = 0.3\nstatic_fricton = 0.3")).find("static_fricton"), std::string::npos);
  const std::string e = error_of(with("restitution = 0.5", "restitution = 0.5\nlaw = \"linear\""));
  EXPECT_NE(e.find("hertz_mindlin_jkr"), std::string::npos) << e;  // lists the known laws
}

TEST(Scenario, BadInputWritesNothing) {
  const auto dir = std::filesystem::temp_directory_path() / "plantdem_bad_scenario_run";
  std::filesystem::remove_all(dir);
  const auto spec = scenario::parse_scenario_text(with("poisson_ratio = 0.3", "poisson_ratio = 0.7"), "case.toml");
  EXPECT_THROW(scenario::run_scenario(spec, dir), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(Scenario, TroughBlockAndClumpsBuild) {
  const std::string text = std::string(R"(
[simulation]
duration = 0.001
[[materials]]
name = "soil"
density = 2600.0
youngs_modulus = 7.5e7
poisson_ratio = 0.3
[default_interaction]
restitution = 0.5
static_friction = 0.3
[[clump_templates]]
name = "pair"
material = "soil"
spheres = [ { center = [0.0, 0.0, 0.0], radius = 0.002 }, { center = [0.003, 0.0, 0.0], radius = 0.002 } ]
[[clumps]]
template = "pair"
position = [0.05, 0.05, 0.05]
orientation = [1.0, 0.0, 0.0, 0.0]
[[block_fill]]
material = "soil"
radius = 0.002
min = [0.0, 0.0, 0.0]
max = [0.02, 0.02, 0.02]
[[geometries]]
type = "trough"
material = "soil"
min = [0.0, 0.0, 0.0]
max = [0.1, 0.1, 0.1]
)");
  const dem::World w = scenario::build_world(scenario::parse_scenario_text(text, "case.toml"));
  EXPECT_EQ(w.geometries().size(), 5u);
  EXPECT_EQ(w.bodies().size(), 1);
  EXPECT_EQ(w.particles().size(), 2 + 4 * 4 * 4);  // 20 mm box, spacing 4.04 mm: 4 per side
}
