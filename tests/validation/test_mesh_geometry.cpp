// Rigid triangle meshes in contact with spheres, run as scenario files through the runner:
//  - plate_squeeze_mesh.toml: a 12-triangle box plate (STL, mm) at constant speed reports the Hertz
//    force within 2 %, and the box primitive's force to round-off.
//  - plate_servo_mesh.toml: the same plate (inline triangles) under the force servo settles on its
//    target force, as the box primitive does.
//  - tessellated_floor_roll.toml: a sphere rolling across a 200-triangle flat floor feels m g to 1e-9
//    relative all the way, along a generic path, a grid line and the diagonals (edges and vertices
//    shared by up to six triangles): one contact per sphere, no jump, no double counting.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "solver/scenario/scenario.hpp"

using namespace plantdem;
using dem::Vec3;

namespace {

std::filesystem::path scenario_file(const char* name) {
  return std::filesystem::path(PLANTDEM_SOURCE_DIR) / "tests/validation/scenarios" / name;
}

// Both contacts solid-solid: E* = E / (2 (1 - nu^2)).
constexpr double kEStar = 1.0 / (2.0 * (1.0 - 0.09) / 7.5e7);
constexpr double kRadius = 0.004;  // m

/// The scenario's mesh plate replaced by the box primitive of the same size and place.
scenario::ScenarioSpec as_box_plate(scenario::ScenarioSpec spec) {
  for (auto& g : spec.geometries)
    if (g.mesh) {
      g.mesh.reset();
      g.def.kind = dem::GeometryKind::box;
      g.def.half_extents = Vec3(0.01, 0.01, 0.001);
    }
  return spec;
}

}  // namespace

TEST(MeshGeometry, PlateSqueezeReportsHertzForceAndMatchesTheBox) {
  const auto spec = scenario::parse_scenario_file(scenario_file("plate_squeeze_mesh.toml"));
  ASSERT_EQ(spec.geometries[1].def.kind, dem::GeometryKind::mesh);
  const scenario::RunSummary mesh = scenario::run_scenario(spec, "");
  const scenario::RunSummary box = scenario::run_scenario(as_box_plate(spec), "");
  const double travel = 0.001 * mesh.final_time;  // the plate touched the sphere at t = 0
  const double hertz = 4.0 / 3.0 * kEStar * std::sqrt(kRadius) * std::pow(0.5 * travel, 1.5);
  const double fz = mesh.find("plate_Fz_N")->last;
  // 2 %: the quasi-static Hertz estimate neglects the sphere's inertia and the contact damping.
  EXPECT_NEAR(fz / hertz, 1.0, 0.02) << "mesh plate force " << fz << " N, Hertz " << hertz << " N";
  EXPECT_NEAR(-mesh.find("floor_Fz_N")->last / hertz, 1.0, 0.02);
  // The same surface as the box: the closest points agree to round-off (~1e-18 m against overlaps of
  // ~1e-4 m), and the quasi-static squeeze does not amplify it. 1e-9 relative leaves a wide margin.
  EXPECT_NEAR(fz / box.find("plate_Fz_N")->last, 1.0, 1e-9);
  EXPECT_NEAR(mesh.find("plate_Fz_N")->peak() / box.find("plate_Fz_N")->peak(), 1.0, 1e-9);
  // Centred contact: no sideways force and no torque about the plate's reference point beyond
  // round-off (1e-12 of the normal force, and of the force times the 4 mm radius).
  EXPECT_LT(std::abs(mesh.find("plate_Fx_N")->last), 1e-12 * fz);
  EXPECT_LT(std::abs(mesh.find("plate_Ty_Nm")->last), 1e-12 * fz * kRadius);
}

TEST(MeshGeometry, ServoHoldsTheTargetForceOnAMeshPlate) {
  const auto spec = scenario::parse_scenario_file(scenario_file("plate_servo_mesh.toml"));
  ASSERT_TRUE(spec.geometries[1].mesh);
  const scenario::RunSummary mesh = scenario::run_scenario(spec, "");
  const scenario::RunSummary box = scenario::run_scenario(as_box_plate(spec), "");
  const double target = 0.5;  // N
  // 0.1 %: after ~12 servo time constants the residual error is e^-12 of the target; the rest is the
  // contact oscillation excited by the approach, damped by e = 0.5.
  EXPECT_NEAR(mesh.find("plate_Fz_N")->last / target, 1.0, 1e-3);
  EXPECT_NEAR(-mesh.find("floor_Fz_N")->last / target, 1.0, 1e-3);
  EXPECT_NEAR(mesh.find("plate_Fz_N")->last / box.find("plate_Fz_N")->last, 1.0, 1e-9);
  EXPECT_NEAR(mesh.find("plate_z_m")->last, box.find("plate_z_m")->last, 1e-12);  // m
}

TEST(MeshGeometry, RollingAcrossATessellatedFloorFeelsNoEdges) {
  const auto base = scenario::parse_scenario_file(scenario_file("tessellated_floor_roll.toml"));
  const double m = 4.0 / 3.0 * M_PI * std::pow(kRadius, 3) * 2600.0, weight = m * 9.81;
  const double delta = std::pow(3.0 * weight / (4.0 * kEStar * std::sqrt(kRadius)), 2.0 / 3.0);
  const double arm = kRadius - delta, speed = 0.2;
  struct Path {
    const char* name;
    Vec3 start, dir;
  };
  // The grid has lines every 1 cm in x and y and diagonals y - x = k cm.
  const Path paths[] = {
      {"generic (1, 0.37)", Vec3(-0.03, -0.011, 0.0), Vec3(1.0, 0.37, 0.0)},  // 5 x, 2 y, 3 diagonal crossings
      {"along the grid line y = 0", Vec3(-0.03, 0.0, 0.0), Vec3(1.0, 0.0, 0.0)},  // on edges, over 6 vertices
      {"along the diagonal y = x", Vec3(-0.02, -0.02, 0.0), Vec3(1.0, 1.0, 0.0)},  // on diagonals, over 4 vertices
  };
  for (const Path& p : paths) {
    SCOPED_TRACE(p.name);
    scenario::ScenarioSpec spec = base;
    ASSERT_EQ(spec.spheres.size(), 1u);
    // Start in equilibrium (Hertz static overlap) and rolling without slip: v = w x (arm n).
    const Vec3 v = speed * p.dir.normalized();
    spec.spheres[0].position = p.start + Vec3(0.0, 0.0, arm);
    spec.spheres[0].velocity = v;
    spec.spheres[0].angular_velocity = Vec3::UnitZ().cross(v) / arm;
    dem::World w;
    const scenario::RunSummary s = scenario::run_scenario(spec, "", &w);
    const scenario::SensorSummary* fz = s.find("floor_Fz_N");
    ASSERT_NE(fz, nullptr);
    // The sphere pushes the floor down with its weight, sampled every step: any jump at an edge, or a
    // second contact at a shared edge or vertex, would show in the extremes. 1e-9 relative: the force
    // balance holds to round-off (~1e-15); a second contact would double the force.
    EXPECT_NEAR(fz->max / -weight, 1.0, 1e-9);
    EXPECT_NEAR(fz->min / -weight, 1.0, 1e-9);
    EXPECT_LT(std::max(std::abs(s.find("floor_Fx_N")->max), std::abs(s.find("floor_Fx_N")->min)), 1e-9 * weight);
    // It rolled the whole 6 cm across the cells at constant speed: without slip or rolling resistance
    // there is no tangential force, so the position follows v t to round-off (~1e-13 m); 1 nm allows it.
    const Vec3 end = spec.spheres[0].position + v * s.final_time;
    EXPECT_LT((w.particles().x[0] - end).norm(), 1e-9) << w.particles().x[0].transpose();
  }
}
