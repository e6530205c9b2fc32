#pragma once
// The model as plain structs: everything a DEM run needs, in SI units. The HDF5 layout of these
// structs is solver/io/model_file.hpp (schema documented in docs/model-format.md). Later schema
// versions add particles, bonds and interactions of a whole plant beside the clump templates.
#include <Eigen/Core>
#include <Eigen/Geometry>  // Quaterniond of a placed clump (plant assembly)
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

// ---- Plant assembly (model schema version 2) --------------------------------------------------------
// A whole plant beside the clump templates: organs, every sphere of the assembled plant, the clump
// instances its rigid parts belong to, bond kinds and bonds, and the per-pair contact parameters.
// Written by `plantdem build` (builder/plant.hpp); a corm-only model leaves these vectors empty.

/// Contact parameters of one pair of materials (paper Table 2), symmetric in the two materials.
struct Interaction {
  std::string material_a;          ///< key into Model::materials
  std::string material_b;          ///< key into Model::materials (may equal material_a)
  double restitution = 0.0;        ///< coefficient of restitution, non-dimensional, in (0, 1]
  double static_friction = 0.0;    ///< coefficient of static friction, non-dimensional
  double rolling_friction = 0.0;   ///< coefficient of rolling friction, non-dimensional
};

/// One organ of the plant (mother corm, a sister corm, the pseudostem, a petiole, a leaf): its real mass
/// and the mass its particles carry after the density correction (paper eqs 9-11).
struct Organ {
  std::string name;                ///< unique key, e.g. "petiole_1"
  std::string material;            ///< key into Model::materials
  double volume = 0.0;             ///< m^3, of the real organ (mesh, tube or leaf volume)
  double mass = 0.0;               ///< kg, volume times the material density
  double particle_mass = 0.0;      ///< kg, sum over the organ's particles of density x sphere volume
  double particle_density = 0.0;   ///< kg/m^3, corrected density of its particles (eq 11)
  double moisture = 0.0;           ///< moisture content as a fraction (0.8834 = 88.34 %), sets R_B (eq 17)
};

/// One sphere of the assembled plant, in the plant frame (z up, z = 0 the soil surface).
struct PlantParticle {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, centre
  double radius = 0.0;             ///< m, physical radius
  double contact_radius = 0.0;     ///< m, bond (contact) radius from moisture, paper eq 17
  double density = 0.0;            ///< kg/m^3, corrected density (paper eqs 9-11)
  int material = -1;               ///< index into Model::materials
  int organ = -1;                  ///< index into Model::organs
  int clump = -1;                  ///< index into Model::clumps, -1 for a free (bonded) sphere
  int clump_sphere = -1;           ///< index of the sphere in the clump's template, -1 if free
};

/// A placed rigid multi-sphere body; its member spheres are the PlantParticles with clump == its index.
struct ClumpInstance {
  std::string template_name;       ///< key into Model::templates
  std::string organ;               ///< key into Model::organs
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, centre of mass in the plant frame
  /// Body (principal) frame to plant frame, unit quaternion.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Parameters of one kind of parallel bond (paper eqs 5-8): the paper's X1/X2 petiole-petiole bond,
/// pseudostem-corm, petiole-leaf, sister-mother corm.
struct BondKind {
  std::string name;                ///< unique key, e.g. "petiole_petiole"
  double normal_stiffness = 0.0;   ///< S_n, N/m^3 (stiffness per area)
  double shear_stiffness = 0.0;    ///< S_t, N/m^3 (stiffness per area)
  double normal_strength = 0.0;    ///< sigma_max, normal critical stress, Pa
  double shear_strength = 0.0;     ///< tau_max, tangential critical stress, Pa
};

/// A parallel bond between two plant particles (i < j), intact at the start of a run.
struct Bond {
  int i = -1;                      ///< index into Model::particles
  int j = -1;                      ///< index into Model::particles
  double radius = 0.0;             ///< m, bond radius R_B (A = pi R_B^2, J = pi R_B^4 / 2)
  int kind = -1;                   ///< index into Model::bond_kinds
};

/// The plant part of a Model (schema version 2); empty for a corm-only model.
struct PlantData {
  std::vector<Interaction> interactions;
  std::vector<Organ> organs;
  std::vector<PlantParticle> particles;
  std::vector<ClumpInstance> clumps;
  std::vector<BondKind> bond_kinds;
  std::vector<Bond> bonds;
};
// ---- end of plant assembly ---------------------------------------------------------------------------

/// A candidate physical effect (effects/effect_table.hpp) that the model carries, switched on in every
/// pull of it: the effect's table name and parameter values by name (SI, as in the effects table); a
/// parameter not named takes its table default. Names are checked against the table where the effect
/// is applied (pull/), so the solver and the model file do not depend on the effects library.
struct EffectSetting {
  std::string name;                       ///< e.g. "root_anchorage"
  std::map<std::string, double> params;   ///< parameter name -> value (SI)
};

struct Model {
  std::vector<Material> materials;
  std::vector<ClumpTemplate> templates;
  Provenance provenance;
  PlantData plant;  ///< plant assembly (schema version 2); empty for a corm-only model
  /// Effects switched on in this model (schema version 3; `plantdem add-effect`); none by default.
  std::vector<EffectSetting> effects;

  const Material* find_material(const std::string& name) const {
    for (const auto& m : materials)
      if (m.name == name) return &m;
    return nullptr;
  }
};

}  // namespace plantdem
