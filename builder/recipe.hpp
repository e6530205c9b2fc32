#pragma once
// The plant recipe and the model-library plan as typed structs, SI units inside. The TOML format
// (docs/recipe-format.md) is known only to recipe.cpp: everything else sees these structs.
//
// Defaults are the paper's: Table 1 (materials), Table 2 (contact parameters), the calibrated bond set
// (X1 = 8.15e9 N/m^3, X2 = 1.22e9 Pa, paper 3.1.2), moisture contents corm 75.42 %, petiole 88.34 %,
// soil 21.05 %, mother and sister corm sizes and 58 filling spheres. What the paper shows only in figures
// (petiole diameters and heights, leaf mass, pseudostem size) is an assumption and marked as one where
// the default is set (recipe.cpp) and in models/taro-paper.toml.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "solver/model.hpp"

namespace plantdem::builder {

/// Where a corm comes from: exactly one of a scan (through mesh-to-model), an existing model file
/// (its first template) or three measured dimensions (an analytic ellipsoid template).
struct CormSource {
  std::filesystem::path scan;       ///< mesh or point cloud, resolved against the recipe's folder
  std::filesystem::path model;      ///< model file with a corm template
  Eigen::Vector3d dims = Eigen::Vector3d::Zero();  ///< m, length x width x height (ellipsoid axes)
  std::string units = "mm";         ///< length unit of the scan
  int spheres = 58;                 ///< filling spheres (paper: 58 for the mother corm)
  double min_radius = 0.0;          ///< m, smallest filling sphere (0: mesh-to-model's default)
  std::string where;                ///< "recipe.toml:LINE" of the source key, for errors
};

struct SisterCorm {
  std::string name;                 ///< organ name, e.g. "sister_corm_1"
  CormSource source;
  double azimuth = 0.0;             ///< rad, direction from the mother's axis, about z from +x
  double tilt = 0.0;                ///< rad, outward lean of the sister's long axis from vertical
  double height_offset = 0.0;       ///< m, sister centre above (+) or below (-) the mother's centre
};

struct Moisture {
  double corm = 0.7542;             ///< fraction, paper 2.2.2
  double petiole = 0.8834;          ///< fraction, paper 2.2.2 (also the leaves: petiole material)
  double soil = 0.2105;             ///< fraction, paper 2.2.2 (carried for the soil bin)
  double water_density = 1000.0;    ///< kg/m^3, rho_w of eq 17
};

/// The pseudostem: the clasped petiole bases on top of the corm, a solid bonded cylinder.
struct Pseudostem {
  double diameter = 0.050;          ///< m (assumption: the paper gives no size; it holds three bases)
  double top_height = 0.030;        ///< m above the soil surface (assumption)
  double particle_radius = 0.0025;  ///< m, filling sphere radius
};

struct Leaf {
  double mass = 0.040;              ///< kg (assumption: the paper gives the leaf only as a weight)
  double height = 0.0;              ///< m above the soil surface of the top leaf particle's centre
  int particles = 4;                ///< equivalent particles in a chain from the petiole tip
  double particle_radius = 0.010;   ///< m
};

/// One side petiole: a tapered hollow tube from the pseudostem top along a straight path.
struct Petiole {
  std::string name;                 ///< organ name, e.g. "petiole_1"
  double height = 0.0;              ///< m, height of the tip above the soil surface
  double tilt = 0.0;                ///< rad from vertical
  double azimuth = 0.0;             ///< rad about z from +x
  /// m, outer diameters at 0-5, 5-10, 10-15, 15-20 cm above the soil (paper Figure 1D); piecewise
  /// linear between the band centres, constant beyond the first and last.
  std::array<double, 4> diameters{};
  double wall = 0.005;              ///< m, wall thickness h (paper eq 2)
  double particle_radius = 0.0025;  ///< m, filling sphere radius
  Leaf leaf;
  std::string where;                ///< "recipe.toml:LINE" of the petiole's entry, for errors
};

struct PlantRecipe {
  std::string name = "taro";
  std::filesystem::path file;       ///< the recipe as given (empty for a recipe built in code)
  std::uint64_t seed = 1;           ///< ring phases of the petiole bundles (deterministic)
  double scale = 1.0;               ///< geometric scale of the whole plant; masses go with scale^3
  double corm_exposed = 0.010;      ///< m, corm top above the soil surface (paper 2.3.1: about 1 cm)
  std::vector<Material> materials;  ///< corm, petiole, soil, steel (paper Table 1)
  std::vector<Interaction> interactions;  ///< paper Table 2
  BondKind petiole_petiole, pseudostem_corm, petiole_leaf, sister_mother;
  Moisture moisture;
  CormSource mother;
  std::vector<SisterCorm> sisters;
  Pseudostem pseudostem;
  std::vector<Petiole> petioles;

  const Material& material(const std::string& name) const;
};

/// The paper's plant with an analytic mother corm of the measured size (64.26 x 64.46 x 83.01 mm) and
/// three side petioles; the scan-free baseline that tests and recipes start from.
PlantRecipe paper_recipe();

/// Reads and validates a recipe; every error is an InputError whose `where` is "FILE:LINE".
PlantRecipe parse_recipe(const std::filesystem::path& file);

/// Canonical text of every parameter of a recipe (SI, %.17g): equal texts build equal plants. Paths are
/// written as given; a library adds the scans' checksums to its input hash.
std::string canonical_text(const PlantRecipe& r);

/// One model of a library: its id, the varied parameters as written, and the full recipe.
struct LibraryEntry {
  std::string id;                                   ///< "m0001", ... in combination order
  std::map<std::string, std::string> parameters;    ///< varied key -> value as written in the file
  PlantRecipe recipe;
};

struct LibraryPlan {
  std::filesystem::path file;
  std::string name;
  std::uint64_t seed = 1;           ///< base seed; model k gets a seed derived from it and k
  int threads = 0;                  ///< 0: hardware concurrency
  std::vector<LibraryEntry> entries;
};

/// Reads a library file: a base recipe, scans, and [vary] lists of values; expands every combination.
LibraryPlan parse_library(const std::filesystem::path& file);

}  // namespace plantdem::builder
