#pragma once
// Multi-sphere template exports for other DEM engines:
//  - LIGGGHTS `particletemplate/multisphere ... file F`: one sphere per line, "x y z r" (m, body frame);
//  - CSV "x_m,y_m,z_m,r_m" that EDEM's multi-sphere template import reads (one row per sphere).
#include <filesystem>

#include "solver/model.hpp"

namespace plantdem::io {

void write_liggghts_multisphere(const std::filesystem::path& file, const ClumpTemplate& t);
void write_sphere_csv(const std::filesystem::path& file, const ClumpTemplate& t);

}  // namespace plantdem::io
