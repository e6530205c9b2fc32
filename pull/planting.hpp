#pragma once
// A plant model (schema 2, solver/model.hpp) planted in a DEM world: the world's materials and
// interaction table, and the plant's particles, clumps and bonds.
//
// Rationale.
// - The engine keeps one density per material and one bond law per material pair, while a plant model
//   has a corrected density per organ (paper eqs 9-11) and a bond kind per bond. Each organ therefore
//   becomes its own world material (the model's material with the organ's particle density), so every
//   organ pair can carry the bond kind its bonds use. A model whose bonds give one organ pair two kinds
//   cannot be represented and is refused with the reason (an engine API for per-bond parameters would
//   lift this).
// - Contact parameters come from the model's interactions (paper Table 2) by base material; pairs the
//   model lacks (soil-steel, say) come from the paper's tables (pull/taro_defaults.hpp) and are listed
//   in `notes`, which the run's provenance carries.
// - Soil-soil contacts use Hertz-Mindlin with JKR (paper 2.3.1, surface energy X5); soil-plant pairs
//   may bond (X3 stiffness, X4 strength, both normal and tangential: the paper sets S_n = S_t and
//   sigma_max = tau_max).
// - The plant frame is the builder's: z = 0 the soil surface. `offset` moves it into the trough frame.
#include <string>
#include <vector>

#include "solver/model.hpp"
#include "solver/world.hpp"

namespace plantdem::pull {

using dem::Vec3;

/// The soil-side numbers of the interaction table.
struct SoilContact {
  double surface_energy = 0.0;  ///< gamma, J/m^2, soil-soil JKR (engine convention, pull-off 3 pi gamma R*)
  double bond_stiffness = 0.0;  ///< X3, N/m^3, soil-plant bond S_n = S_t
  double bond_strength = 0.0;   ///< X4, Pa, soil-plant bond sigma_max = tau_max
};

enum class OrganKind : unsigned char { corm, petiole };

/// World materials of a pull: soil, steel and one per organ.
struct MaterialMap {
  int soil = -1;
  int steel = -1;
  std::vector<int> organ_material;    ///< world material id per Model::plant.organs entry
  std::vector<OrganKind> organ_kind;  ///< corm-like (corm material) or petiole-like (everything else)
  std::vector<std::string> notes;     ///< fallbacks taken from the paper's tables
};

/// Adds the materials to `world` and fills its interaction table. `where` names the model in errors.
/// `rolling_friction` false sets every pair's rolling friction to zero (the settle only).
MaterialMap setup_materials(dem::World& world, const Model& model, const SoilContact& soil, const std::string& where,
                            bool rolling_friction = true);

/// Base material of the model by name, or the paper's soil/steel when the model lacks it.
Material base_material(const Model& model, const std::string& name);

/// Adds the plant at `offset` (plant frame origin in the world frame). `prescribed`: every particle a
/// fixed sphere (for settling the soil around it); otherwise clumps for the rigid organs, free spheres
/// for the rest, and every model bond. Returns the world particle index of every model particle.
std::vector<int> add_plant(dem::World& world, const Model& model, const MaterialMap& mats, const Vec3& offset,
                           bool prescribed, const std::string& where);

/// Checks that a model has a plant (schema 2 with particles) and that its indices are consistent.
void check_plant_model(const Model& model, const std::string& where);

}  // namespace plantdem::pull
