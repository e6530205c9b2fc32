#pragma once
// Exports of an assembled plant for other tools: particles and bonds as CSV (SI, one row each, with
// organ and material names so a spreadsheet needs no lookup), and a LIGGGHTS `read_data` file of the
// plant's spheres (atom_style sphere). LIGGGHTS has no standard bonded-sphere style, so the data file
// carries the spheres only; the bonds CSV lists the pairs for a bond-capable fork.
#include <filesystem>

#include "solver/model.hpp"

namespace plantdem::builder {

/// index,x_m,y_m,z_m,radius_m,contact_radius_m,density_kg_m3,mass_kg,material,organ,clump
void write_particles_csv(const std::filesystem::path& file, const Model& model);
/// index,i,j,radius_m,kind,normal_stiffness_n_m3,shear_stiffness_n_m3,normal_strength_pa,shear_strength_pa
void write_bonds_csv(const std::filesystem::path& file, const Model& model);
/// LIGGGHTS data file: atom type = material index + 1; "id type diameter density x y z" (SI).
void write_liggghts_data(const std::filesystem::path& file, const Model& model);

}  // namespace plantdem::builder
