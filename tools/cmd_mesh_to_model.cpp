// `plantdem mesh-to-model SCAN -o MODEL.h5`: the geometry stage as a command. Everything is computed
// before anything is written, and every output is written atomically, so a failure leaves no file.
#include <chrono>
#include <ctime>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "builder/mesh_to_model.hpp"
#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/io/sha256.hpp"
#include "solver/io/sphere_export.hpp"
#include "solver/output_paths.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string scan, output, units = "mm", clean_mesh, json_path;
  bool units_given = false;
  int spheres = 58;
  double min_radius_mm = 0.0, density = 1540.0, overshoot = 0.0, voxel_mm = 0.0, island_fraction = 0.05,
         target_edge_mm = 0.0;
  bool overshoot_given = false;  ///< --overshoot given (else the fill's default)
  bool quiet = false;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json vec_mm(const Eigen::Vector3d& v) { return {v.x() * 1e3, v.y() * 1e3, v.z() * 1e3}; }

json report_json(const builder::MeshToModelReport& r, const ClumpTemplate& t, const Args& a) {
  json repairs = json::object();
  for (const auto& [k, v] : r.clean.repairs) repairs[k] = v;
  json inertia = json::array();
  for (int i = 0; i < 3; ++i) inertia.push_back({r.mass.inertia(i, 0), r.mass.inertia(i, 1), r.mass.inertia(i, 2)});
  json timings = json::array();
  for (const auto& s : r.timings) timings.push_back({{"stage", s.stage}, {"seconds", s.seconds}, {"peak_rss_mib", s.peak_rss_mib}});
  return {
      {"plantdem_version", kVersion},
      {"scan", a.scan},
      {"format", r.format},
      {"from_point_cloud", r.from_point_cloud},
      {"warnings", r.warnings},
      {"clean",
       {{"closed", r.clean.closed},
        {"manifold", r.clean.manifold},
        {"outward", r.clean.outward},
        {"self_intersections", r.clean.self_intersections},
        {"raw_vertices", r.raw_vertices},
        {"raw_faces", r.raw_faces},
        {"vertices", r.clean_vertices},
        {"faces", r.clean_faces},
        {"volume_mm3", r.volume * 1e9},
        {"area_mm2", r.area * 1e6},
        {"dims_mm", vec_mm(r.dims)},
        {"hausdorff_mm", r.hausdorff * 1e3},
        {"repairs", repairs}}},
      {"fill",
       {{"spheres", r.spheres},
        {"coverage", r.fill.coverage},
        {"outside_fraction", r.fill.outside_fraction},
        {"union_volume_ratio", r.fill.union_volume_ratio},
        {"gap_mean_mm", r.fill.gap_mean * 1e3},
        {"gap_p95_mm", r.fill.gap_p95 * 1e3},
        {"min_radius_mm", r.min_sphere_radius * 1e3},
        {"max_radius_mm", r.max_sphere_radius * 1e3}}},
      {"mass",
       {{"density_kg_m3", a.density},
        {"mass_kg", r.mass.mass},
        {"com_mm", vec_mm(r.com_scan)},
        {"com_frame", "scan (the template's body frame has its origin here)"},
        {"inertia_kg_m2", inertia},
        {"sphere_volume_sum_mm3", t.sphere_volume_sum * 1e9},
        {"corrected_sphere_density_kg_m3", t.sphere_density},
        {"sphere_mass_at_bulk_density_kg", t.sphere_volume_sum * a.density}}},
      {"timings", timings},
  };
}

void run(const Args& a) {
  builder::MeshToModelOptions opt;
  opt.unit = builder::parse_length_unit(a.units, "--units");
  opt.unit_given = a.units_given;
  opt.density = a.density;
  opt.fill.max_spheres = a.spheres;
  opt.fill.min_radius = a.min_radius_mm * 1e-3;
  if (a.overshoot_given) opt.fill.overshoot = a.overshoot;
  opt.fill.voxel_size = a.voxel_mm * 1e-3;
  opt.clean.island_fraction = a.island_fraction;
  opt.clean.target_edge = a.target_edge_mm * 1e-3;
  builder::validate(opt);

  const fs::path out(a.output);
  if (out.extension() != ".h5")
    throw InputError("-o", "model file '" + a.output + "' must end in .h5", "e.g. -o corm.h5");
  if (!a.clean_mesh.empty()) {
    const auto ext = fs::path(a.clean_mesh).extension();
    if (ext != ".stl" && ext != ".ply")
      throw InputError("--clean-mesh", "'" + a.clean_mesh + "' must end in .stl or .ply", "e.g. --clean-mesh corm.stl");
  }
  // No output may be the scan or another output, and each must be writable, before the scan is read.
  const fs::path stem = out.parent_path() / out.stem();
  const fs::path multisphere(stem.string() + ".multisphere.txt"), spheres_csv(stem.string() + ".spheres.csv");
  check_outputs({{"SCAN", a.scan}},
                {{"-o", out},
                 {"-o (export beside it)", multisphere},
                 {"-o (export beside it)", spheres_csv},
                 {"--clean-mesh", a.clean_mesh},
                 {"--json", a.json_path}});

  auto progress = [&](const std::string& stage) {
    if (!a.quiet) std::cerr << "mesh-to-model: " << stage << "...\n";
  };
  builder::MeshToModelResult res = builder::mesh_to_model(a.scan, opt, progress);
  for (const auto& w : res.report.warnings) std::cerr << "plantdem: warning: " << w << "\n";

  Provenance& p = res.model.provenance;
  p.source_file = a.scan;
  p.source_sha256 = io::sha256_file(a.scan);
  p.plantdem_version = kVersion;
  p.command = "mesh-to-model";
  p.created_utc = utc_now();
  p.parameters = {{"units", a.units},
                  {"units_given", a.units_given ? "true" : "false"},
                  {"spheres", std::to_string(opt.fill.max_spheres)},
                  {"min_radius_m", std::to_string(opt.fill.min_radius)},
                  {"overshoot", std::to_string(opt.fill.overshoot)},
                  {"voxel_size_m", std::to_string(opt.fill.voxel_size)},
                  {"density_kg_m3", std::to_string(opt.density)},
                  {"youngs_modulus_pa", std::to_string(opt.youngs_modulus)},
                  {"poisson_ratio", std::to_string(opt.poisson_ratio)},
                  {"island_fraction", std::to_string(opt.clean.island_fraction)},
                  {"spike_factor", std::to_string(opt.clean.spike_factor)},
                  {"target_edge_m", std::to_string(opt.clean.target_edge)},
                  {"smooth_iterations", std::to_string(opt.clean.smooth_iterations)}};

  const ClumpTemplate& t = res.model.templates.front();
  const json report = report_json(res.report, t, a);
  // Exports sit beside the model: <stem>.multisphere.txt (LIGGGHTS) and <stem>.spheres.csv (EDEM).
  io::write_model(out, res.model);
  io::write_liggghts_multisphere(multisphere, t);
  io::write_sphere_csv(spheres_csv, t);
  if (!a.clean_mesh.empty()) builder::write_mesh(a.clean_mesh, res.clean_mesh);
  if (!a.json_path.empty()) write_text_atomically(a.json_path, report.dump(2) + "\n");

  if (!a.quiet) {
    const auto& r = res.report;
    std::cerr << "mesh-to-model: " << r.clean_faces << " faces, " << r.dims.x() * 1e3 << " x " << r.dims.y() * 1e3
              << " x " << r.dims.z() * 1e3 << " mm, volume " << r.volume * 1e9 << " mm^3, " << r.spheres
              << " spheres, coverage " << r.fill.coverage << ", mass " << r.mass.mass << " kg -> " << a.output
              << "\n";
  }
}

}  // namespace

void register_mesh_to_model(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("mesh-to-model", "Clean a scanned mesh or point cloud and fill it with spheres");
  c->add_option("scan", args->scan, "Mesh (STL, OBJ, PLY, OFF) or point cloud (PLY without faces, XYZ)")->required();
  c->add_option("-o,--output", args->output, "Model file to write (.h5); exports go beside it")->required();
  c->add_option("--units", args->units, "Length unit of the scan: mm, cm or m (default mm)")
      ->each([args](const std::string&) { args->units_given = true; });
  c->add_option("--spheres", args->spheres, "Maximum number of filling spheres (paper: 58)");
  c->add_option("--min-radius", args->min_radius_mm, "Smallest filling sphere radius, mm (0: 4 voxels)");
  c->add_option("--overshoot", args->overshoot,
                "How far a sphere may reach outside the surface, fraction of its radius, 0 to 0.5 (default 0)")
      ->each([args](const std::string&) { args->overshoot_given = true; });
  c->add_option("--voxel", args->voxel_mm, "Voxel size of the distance field, mm (0: largest extent / 120)");
  c->add_option("--density", args->density, "Bulk density of the corm, kg/m^3 (paper Table 1: 1540)");
  c->add_option("--island-fraction", args->island_fraction,
                "Drop connected pieces smaller than this fraction of the largest (default 0.05)");
  c->add_option("--target-edge", args->target_edge_mm, "Remeshing edge length, mm (0: largest extent / 60)");
  c->add_option("--clean-mesh", args->clean_mesh, "Also write the cleaned mesh (.stl or .ply, mm, body frame)");
  c->add_option("--json", args->json_path, "Write the report as JSON");
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
