#pragma once
// A small STL reader (ASCII and binary) for DEM geometries: plates and floors as triangle soups.
// The solver core needs no mesh library for this; scans go through builder/scan_io (assimp) instead.
//
// Format: binary when the file size is exactly 84 + 50 n bytes, n the facet count at byte 80 (also when
// the 80-byte header starts with "solid", as some exporters write it); otherwise ASCII, which must be
// text starting with "solid". The stored facet normals are ignored: orientation comes from the corner order
// (counter-clockwise seen from outside), as every consumer of STL assumes.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "solver/vec.hpp"

namespace plantdem::io {

struct StlFacets {
  std::vector<std::array<dem::Vec3, 3>> corners;  ///< in the file's unit
  /// ASCII: line of each facet's "facet" keyword (1-based); binary: 0.
  std::vector<long> line;
  bool binary = false;
};

/// Reads an STL file. Throws InputError naming the file (and the line for ASCII): missing or unreadable
/// file, an ASCII syntax error, a truncated binary file, a non-finite coordinate, no facets.
StlFacets read_stl(const std::filesystem::path& file);

/// "file:LINE" (ASCII) or "file: facet K (of N)" (binary, K 0-based), for errors about facet k.
std::string stl_facet_where(const std::filesystem::path& file, const StlFacets& stl, int k);

}  // namespace plantdem::io
