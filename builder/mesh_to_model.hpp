#pragma once
// The geometry stage end to end: scan -> clean (or reconstruct) -> principal axes -> sphere fill ->
// mass properties -> a one-template Model with provenance, plus a report of every step.
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "builder/clean.hpp"
#include "builder/mass_properties.hpp"
#include "builder/scan_io.hpp"
#include "builder/sphere_fill.hpp"
#include "solver/model.hpp"

namespace plantdem::builder {

struct MeshToModelOptions {
  LengthUnit unit = LengthUnit::mm;
  bool unit_given = false;      ///< false: an implausible size is an error, not a warning
  double density = 1540.0;      ///< kg/m^3, corm (paper Table 1)
  double youngs_modulus = 5.30e6;  ///< Pa, corm (paper Table 1)
  double poisson_ratio = 0.25;  ///< corm (paper Table 1)
  std::string template_name = "mother_corm";
  std::string material_name = "corm";
  CleanOptions clean;
  FillOptions fill;
};

struct StageTiming {
  std::string stage;
  double seconds = 0.0;
  double peak_rss_mib = 0.0;  ///< process peak resident set size after the stage
};

struct MeshToModelReport {
  std::string format;
  bool from_point_cloud = false;
  std::size_t raw_vertices = 0, raw_faces = 0, clean_vertices = 0, clean_faces = 0;
  CleanReport clean;
  double volume = 0.0;          ///< m^3, cleaned mesh
  double area = 0.0;            ///< m^2
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();  ///< m, length x width x height in the body frame
  double hausdorff = 0.0;       ///< m, raw vs cleaned surface (scan frame)
  FillQuality fill;
  std::size_t spheres = 0;
  double min_sphere_radius = 0.0, max_sphere_radius = 0.0;  ///< m
  MassProperties mass;          ///< body frame (centre at the origin)
  Eigen::Vector3d com_scan = Eigen::Vector3d::Zero();  ///< m, centre of mass in the scan's frame
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< body = rotation * (scan - com_scan)
  std::vector<std::string> warnings;
  std::vector<StageTiming> timings;
};

struct MeshToModelResult {
  Model model;
  TriMesh clean_mesh;  ///< body frame, m
  MeshToModelReport report;
};

/// `progress` receives one line per stage as it starts (may be empty).
MeshToModelResult mesh_to_model(const std::filesystem::path& scan, const MeshToModelOptions& opt,
                                const std::function<void(const std::string&)>& progress = {});

/// Validates options before any work; throws InputError naming the option.
void validate(const MeshToModelOptions& opt);

}  // namespace plantdem::builder
