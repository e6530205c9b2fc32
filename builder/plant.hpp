#pragma once
// The whole plant (paper 2.1.3): mother corm clump (+ optional sister corm clumps bonded to it), a
// pseudostem on top of the corm, N tillered petioles rising from it as bonded hollow-tube bundles, and
// leaves as equivalent particles at the petiole tips; bonds where contact radii overlap; every organ's
// particles corrected to carry its real mass. The result is a Model (schema 2) and a report.
//
// Frame: z up, z = 0 the soil surface; the mother corm's vertical axis is the z axis and its top sits
// `corm_exposed` above the soil (the paper's corm grows ~15 cm deep with ~1 cm showing).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "builder/recipe.hpp"
#include "solver/model.hpp"

namespace plantdem::builder {

/// The corm templates a recipe names, loaded (body frame, SI, not yet scaled or placed).
struct CormTemplates {
  ClumpTemplate mother;
  std::vector<ClumpTemplate> sisters;              ///< one per recipe.sisters, same order
  std::map<std::string, std::string> source_sha256;  ///< file path -> hex SHA-256 of every file read
  std::vector<std::string> warnings;
};

/// Loads each corm: a scan through mesh-to-model, a model file's first template, or an analytic
/// ellipsoid of the given dimensions. `progress` gets one line per corm.
CormTemplates load_corms(const PlantRecipe& recipe, const std::function<void(const std::string&)>& progress = {});

struct OrganReport {
  std::string name, kind;          ///< kind: mother_corm, sister_corm, pseudostem, petiole, leaf
  int particles = 0;
  double volume = 0.0;             ///< m^3
  double mass = 0.0;               ///< kg, volume x material density
  double particle_mass = 0.0;      ///< kg, what the particles carry
  double particle_density = 0.0;   ///< kg/m^3, eq 11
  double min_radius = 0.0, max_radius = 0.0;  ///< m
};

struct PlantReport {
  int particles = 0;
  int bonds = 0;
  std::map<std::string, int> bonds_by_kind;   ///< kind name -> count (every kind listed, zero included)
  int unbonded_overlaps = 0;
  std::vector<OrganReport> organs;
  double total_mass = 0.0;                    ///< kg, sum of organ masses
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< m, bounding box of the spheres
  std::vector<std::string> warnings;
};

struct PlantBuild {
  Model model;
  PlantReport report;
};

/// Assembles the plant. Throws StageError("plant", ...) when an organ ends up unbonded from the plant
/// (e.g. leaf particles too far apart to bond), naming the organ and the recipe key to change.
PlantBuild assemble_plant(const PlantRecipe& recipe, const CormTemplates& corms);

/// Content fingerprint of a model (materials, templates, plant arrays; provenance excluded): two builds
/// of the same recipe give the same value. 64-bit FNV-1a over the exact bytes, as 16 hex digits.
std::string model_fingerprint(const Model& model);

}  // namespace plantdem::builder
