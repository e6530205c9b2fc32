#pragma once
// Scan import and mesh export. Import goes through assimp (STL ascii/binary, OBJ, PLY, OFF) plus a
// reader for .xyz point clouds and PLY range grids (point clouds with no faces); coordinates are
// converted to metres at the door. Errors name the file and the fix (InputError).
#include <filesystem>
#include <string>

#include "builder/mesh.hpp"

namespace plantdem::builder {

enum class LengthUnit { mm, cm, m };

/// Metres per unit.
double metres_per(LengthUnit u);
/// "mm" | "cm" | "m"; throws InputError naming `option` otherwise.
LengthUnit parse_length_unit(const std::string& text, const std::string& option);

struct ImportedScan {
  TriMesh mesh;          ///< metres; faces empty for a point cloud
  Eigen::MatrixX3d normals;  ///< per-vertex normals if the file had them (point clouds), else empty
  std::string format;    ///< "stl", "obj", "ply", "off", "xyz"
  std::size_t raw_vertex_count = 0;  ///< before any merging, as read
  std::size_t raw_face_count = 0;
};

/// Reads a scan and scales it to metres. `unit_given` says whether the user chose the unit: when not,
/// a largest extent outside 5-500 mm (no corm's size) is an error naming the likely unit ("pass --units m");
/// when given, the same check only warns (returned in `warning`).
/// Throws InputError for: missing/empty file, unknown format, truncated binary STL, NaN/Inf
/// coordinates, fewer than 4 points, all points on a plane (a flat patch).
ImportedScan import_scan(const std::filesystem::path& file, LengthUnit unit, bool unit_given,
                         std::string* warning = nullptr);

/// Writes a mesh (metres in memory) to .stl (binary) or .ply (binary), in millimetres like the scan,
/// atomically. The format follows the extension; anything else is an InputError naming `file`.
void write_mesh(const std::filesystem::path& file, const TriMesh& mesh, double file_units_per_metre = 1000.0);

}  // namespace plantdem::builder
