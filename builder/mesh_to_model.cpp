// Orchestrates the geometry stage. Each stage is timed and its peak memory recorded, so the bench can
// print a per-stage table from the same report users get.
#include "builder/mesh_to_model.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <sstream>

#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::builder {

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// Runs the stages of one scan, timed; a stage that cannot reach its guarantee says which scan it was
/// working on (the stage's own message knows only the mesh).
class Stages {
 public:
  Stages(std::vector<StageTiming>& out, const std::function<void(const std::string&)>& progress,
         const std::filesystem::path& scan)
      : out_(out), progress_(progress), scan_(scan) {}
  template <class F>
  auto run(const std::string& name, F&& f) {
    if (progress_) progress_(name);
    const auto t0 = std::chrono::steady_clock::now();
    auto finish = [&] {
      out_.push_back({name, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                      peak_rss_mib()});
    };
    try {
      if constexpr (std::is_void_v<decltype(f())>) {
        f();
        finish();
      } else {
        auto r = f();
        finish();
        return r;
      }
    } catch (const StageError& e) {
      const std::string why = std::string(e.what()).substr(e.stage().size() + 2);  // what() is "stage: why"
      throw StageError(scan_.string() + ": " + e.stage(), why);
    }
  }

 private:
  std::vector<StageTiming>& out_;
  const std::function<void(const std::string&)>& progress_;
  const std::filesystem::path& scan_;
};

/// The lengths an option may take relative to the scan's largest extent E, so that a typing slip
/// (1e-6 for 1e-3) is refused before it costs hours or all the memory: a voxel from E / 400 (a box of up
/// to 400^3 voxels, about 2 GB of distance field and coverage at some 30 bytes a voxel) to E / 20
/// (coarser, the default smallest sphere of 4 voxels no longer fits a corm); a remeshing edge from
/// E / 500 (some two million faces) to E / 5 (a couple of hundred faces; coarser keeps no shape).
constexpr double kFinestVoxel = 400.0, kCoarsestVoxel = 20.0;
constexpr double kFinestEdge = 500.0, kCoarsestEdge = 5.0;

std::string mm(double metres) { return support::format_number("%.4g", metres * 1e3); }

/// `value` (m; 0: automatic) against [extent / finest, extent / coarsest]; InputError naming `option`.
void check_against_extent(double value, double extent, double finest, double coarsest, const char* option,
                          const char* what, const std::filesystem::path& scan) {
  if (value == 0.0) return;
  const double lo = extent / finest, hi = extent / coarsest;
  if (value >= lo && value <= hi) return;
  throw InputError(option,
                   mm(value) + " mm is outside the range " + mm(lo) + " to " + mm(hi) + " mm that " +
                       scan.filename().string() + " allows (its largest extent, " + mm(extent) + " mm, / " +
                       support::format_number("%g", finest) + " to / " + support::format_number("%g", coarsest) +
                       ")",
                   std::string("give a ") + what + " in that range, or 0 for the default");
}

}  // namespace

void validate(const MeshToModelOptions& opt) {
  auto positive = [](double v, const char* option, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(option, "must be a positive number of " + std::string(unit),
                       "e.g. " + std::string(option) + " 1540 for the paper's corm");
  };
  positive(opt.density, "--density", "kg/m^3");
  if (opt.density < 50.0 || opt.density > 20000.0)
    throw InputError("--density", "value " + std::to_string(opt.density) + " kg/m^3 is not a plant tissue density",
                     "give kg/m^3 (corm 1540, petiole 1130), not g/cm^3");
  positive(opt.youngs_modulus, "--youngs-modulus", "Pa");
  if (!(opt.poisson_ratio > -1.0 && opt.poisson_ratio <= 0.5))
    throw InputError("--poisson-ratio", "must lie in (-1, 0.5]", "the paper's corm uses 0.25");
  if (opt.fill.max_spheres < 1 || opt.fill.max_spheres > 100000)
    throw InputError("--spheres", "must be between 1 and 100000", "the paper's corm uses 58");
  if (opt.fill.min_radius < 0.0 || !std::isfinite(opt.fill.min_radius))
    throw InputError("--min-radius", "must be zero (automatic) or a positive length in mm", "e.g. --min-radius 2");
  if (!(opt.fill.overshoot >= 0.0 && opt.fill.overshoot <= 0.5))
    throw InputError("--overshoot",
                     "is " + support::num(opt.fill.overshoot) + "; allowed range [0, 0.5] (fraction of a sphere's radius)",
                     "e.g. --overshoot 0.1");
  // Lengths in the messages in mm, as the options take them.
  if (!(opt.fill.voxel_size >= 0.0) || !std::isfinite(opt.fill.voxel_size))
    throw InputError("--voxel", "is " + mm(opt.fill.voxel_size) + " mm; allowed range [0, inf) mm (0: automatic)",
                     "e.g. --voxel 0.5, or leave it out (largest extent / 120)");
  if (!(opt.clean.target_edge >= 0.0) || !std::isfinite(opt.clean.target_edge))
    throw InputError("--target-edge",
                     "is " + mm(opt.clean.target_edge) + " mm; allowed range [0, inf) mm (0: automatic)",
                     "e.g. --target-edge 1, or leave it out (largest extent / 60)");
  if (!(opt.clean.island_fraction >= 0.0 && opt.clean.island_fraction < 1.0))
    throw InputError("--island-fraction", "must lie in [0, 1)", "e.g. 0.05");
}

MeshToModelResult mesh_to_model(const std::filesystem::path& scan, const MeshToModelOptions& opt,
                                const std::function<void(const std::string&)>& progress) {
  validate(opt);
  MeshToModelResult res;
  auto& rep = res.report;
  Stages stages(rep.timings, progress, scan);

  std::string warning;
  ImportedScan in = stages.run("import", [&] { return import_scan(scan, opt.unit, opt.unit_given, &warning); });
  if (!warning.empty()) rep.warnings.push_back(warning);
  // Lengths that only make sense against the scan's size, checked before the costly stages.
  if (in.mesh.V.rows() > 0 && in.mesh.V.allFinite()) {
    const double extent = (in.mesh.V.colwise().maxCoeff() - in.mesh.V.colwise().minCoeff()).maxCoeff();
    check_against_extent(opt.fill.voxel_size, extent, kFinestVoxel, kCoarsestVoxel, "--voxel", "voxel size", scan);
    check_against_extent(opt.clean.target_edge, extent, kFinestEdge, kCoarsestEdge, "--target-edge",
                         "remeshing edge length", scan);
  }
  rep.format = in.format;
  rep.raw_vertices = in.raw_vertex_count;
  rep.raw_faces = in.raw_face_count;
  rep.from_point_cloud = in.mesh.is_point_cloud();

  TriMesh cleaned;
  if (rep.from_point_cloud) {
    TriMesh surface = stages.run("reconstruct", [&] { return reconstruct_surface(in.mesh.V, in.normals, rep.clean); });
    cleaned = stages.run("clean", [&] { return clean_mesh(surface, opt.clean, rep.clean); });
  } else {
    cleaned = stages.run("clean", [&] { return clean_mesh(in.mesh, opt.clean, rep.clean); });
  }
  rep.hausdorff = stages.run("hausdorff", [&] { return hausdorff_distance(in.mesh, cleaned); });

  const PrincipalFrame frame = stages.run("align", [&] { return principal_frame(cleaned); });
  res.clean_mesh = transformed(cleaned, frame);
  rep.com_scan = frame.center;
  rep.rotation = frame.R;
  rep.dims = extents(res.clean_mesh);
  rep.clean_vertices = static_cast<std::size_t>(res.clean_mesh.V.rows());
  rep.clean_faces = static_cast<std::size_t>(res.clean_mesh.F.rows());

  rep.mass = stages.run("mass", [&] { return mass_properties(res.clean_mesh, opt.density); });
  rep.volume = rep.mass.volume;
  rep.area = rep.mass.area;
  if (!(rep.volume > 0.0))
    throw StageError("mass properties", "cleaned mesh encloses no positive volume (inward faces?)");

  FillResult fill = stages.run("fill", [&] { return fill_spheres(res.clean_mesh, opt.fill); });
  rep.fill = fill.quality;
  rep.spheres = fill.spheres.size();

  ClumpTemplate t;
  t.name = opt.template_name;
  t.material = opt.material_name;
  t.volume = rep.volume;
  t.mass = rep.mass.mass;
  t.inertia = rep.mass.inertia;
  t.spheres = std::move(fill.spheres);
  rep.min_sphere_radius = std::numeric_limits<double>::infinity();
  for (const auto& s : t.spheres) {
    t.sphere_volume_sum += 4.0 / 3.0 * std::numbers::pi * s.radius * s.radius * s.radius;
    rep.min_sphere_radius = std::min(rep.min_sphere_radius, s.radius);
    rep.max_sphere_radius = std::max(rep.max_sphere_radius, s.radius);
  }
  // Paper eqs 9-11: rho = V rho_bulk / (k V_s). With spheres of unequal radii k V_s is the summed
  // sphere volume, so the spheres together carry the organ's real mass V rho_bulk.
  t.sphere_density = t.volume * opt.density / t.sphere_volume_sum;

  res.model.materials.push_back({opt.material_name, opt.density, opt.youngs_modulus, opt.poisson_ratio});
  res.model.templates.push_back(std::move(t));
  return res;
}

}  // namespace plantdem::builder
