#pragma once
// The model as plain structs: everything a DEM run needs, in SI units. The HDF5 layout of these
// structs is solver/io/model_file.hpp (schema documented in docs/model-format.md). Later schema
// versions add particles, bonds and interactions of a whole plant beside the clump templates.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace plantdem {

/// Intrinsic material parameters (paper Table 1).
struct Material {
  std::string name;              ///< unique key, e.g. "corm"
  double density = 0.0;          ///< bulk density of the organ, kg/m^3
  double youngs_modulus = 0.0;   ///< Pa
  double poisson_ratio = 0.0;    ///< non-dimensional, in (-1, 0.5]
};

/// One sphere of a multi-sphere template, in the template's body frame.
struct TemplateSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< m, body frame (origin at the centre of mass)
  double radius = 0.0;                               ///< m
};

/// A rigid multi-sphere particle ("clump"): sphere geometry plus the mass properties of the real body.
/// The body frame has its origin at the centre of mass and its axes along the principal axes, so
/// `inertia` is diagonal up to round-off.
struct ClumpTemplate {
  std::string name;                     ///< unique key, e.g. "mother_corm"
  std::string material;                 ///< key into Model::materials
  std::vector<TemplateSphere> spheres;  ///< body frame
  double volume = 0.0;                  ///< m^3, of the cleaned mesh
  double mass = 0.0;                    ///< kg, mesh volume times material density
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< kg m^2 about the centre of mass, body frame
  /// kg/m^3: density the spheres need to carry `mass` when the sphere volumes carry it (paper eqs 9-11,
  /// rho = V rho_bulk / (k V_s) with k V_s the summed sphere volumes).
  double sphere_density = 0.0;
  double sphere_volume_sum = 0.0;       ///< m^3, sum of the sphere volumes (overlaps counted twice)
};

/// Where a model came from: enough to rebuild it.
struct Provenance {
  std::string source_file;      ///< as given on the command line
  std::string source_sha256;    ///< hex digest of the source file's bytes
  std::string plantdem_version;
  std::string command;          ///< the verb, e.g. "mesh-to-model"
  std::string created_utc;      ///< ISO 8601
  std::map<std::string, std::string> parameters;  ///< every parameter used, with its unit in the key
};

struct Model {
  std::vector<Material> materials;
  std::vector<ClumpTemplate> templates;
  Provenance provenance;

  const Material* find_material(const std::string& name) const {
    for (const auto& m : materials)
      if (m.name == name) return &m;
    return nullptr;
  }
};

}  // namespace plantdem
