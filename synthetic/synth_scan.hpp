#pragma once
// Synthetic corm scans (SYNTHETIC DATA): a smooth, lobed, corm-like closed surface of known volume and
// dimensions, then the artefacts real scanners leave: noise, holes, spikes, islands, duplicate and
// flipped faces, non-manifold edges. The truth is measured on the clean surface before any artefact.
#include <cstdint>
#include <filesystem>
#include <string>

#include "builder/mesh.hpp"

namespace plantdem::synthetic {

struct SynthScanOptions {
  /// Target length x width x height, mm: exact axis-aligned extents of the clean surface, the longer
  /// horizontal extent on x (the paper's mother corm, 64.26 x 64.46 x 83.01, lists the longer second).
  Eigen::Vector3d dims_mm{64.46, 64.26, 83.01};
  std::uint64_t seed = 1;
  int resolution = 96;           ///< edges along a half great circle of the base surface's cube-sphere
                                 ///< grid (faces = 12 ceil(res/2)^2, about 3 res^2)
  double lobe_amplitude = 0.06;  ///< relative radial bumps of the corm outline, non-dimensional
  double top_flattening = 0.35;  ///< 0 = round top; > 0 squares the upper half (superellipse exponent
                                 ///< 2 (1 + top_flattening) in the meridian plane), non-dimensional
  double taper = 0.10;           ///< relative narrowing of the horizontal section from bottom to top
                                 ///< (x, y scaled by 1 - taper z / half-height), non-dimensional
  double noise_mm = 0.1;         ///< standard deviation of vertex noise along the normal, mm
  int holes = 3;                 ///< patches of faces removed (scanner shadows)
  double hole_radius = 0.045;    ///< radius of each hole as a fraction of the mean dimension (3.2 mm on
                                 ///< the mother corm), non-dimensional
  int spikes = 2;                ///< vertices pulled out along the normal (the paper's "nail")
  int islands = 2;               ///< small disconnected debris pieces (scanner table, dirt)
  int duplicate_faces = 30;
  int flipped_faces = 30;
  int non_manifold_edges = 2;  ///< extra fins glued to an existing edge
  bool ascii_stl = false;      ///< .stl written as ascii instead of binary
};

/// What the artefact stage actually did (counts, for the truth sidecar and the tests).
struct SynthArtefacts {
  int holes = 0;  ///< patches removed
  int hole_faces_removed = 0;
  int spikes = 0;
  int island_faces = 0;  ///< faces of all debris pieces together
  int duplicate_faces = 0;
  int flipped_faces = 0;
  int non_manifold_edges = 0;  ///< edges shared by three faces after the fins were glued on
};

struct SynthScan {
  builder::TriMesh mesh;                                   ///< the scan with artefacts, mm
  double true_volume_mm3 = 0.0;                            ///< of the clean surface
  Eigen::Vector3d true_dims_mm = Eigen::Vector3d::Zero();  ///< length >= width, height along z
  builder::TriMesh clean;  ///< the clean closed surface the truth was measured on, mm
  SynthArtefacts artefacts;
};

/// The paper's corm sizes as dims_mm (length >= width on x, height on z): "mother", "sister1",
/// "sister2". Throws InputError("--preset", ...) for any other name.
Eigen::Vector3d corm_preset_dims_mm(const std::string& name);

/// Throws InputError(option, problem, fix) for options no corm can be built from (non-positive or
/// non-finite dims, length < width, height not the largest, resolution outside 8-2000, negative counts).
void validate(const SynthScanOptions& opt);

SynthScan make_synthetic_corm(const SynthScanOptions& opt);

/// Signed volume of a closed triangle mesh by the divergence theorem, in the mesh's units cubed
/// (positive when the faces are counter-clockwise seen from outside).
double closed_mesh_volume(const builder::TriMesh& mesh);

/// Writes the scan (mm) in the format of the extension (.stl binary or ascii, .ply ascii, .obj, .off,
/// or .xyz: the scan's vertices as a point cloud, no faces) and a sidecar `<file>.truth.json` with the
/// truth and every option, both atomically. Any other extension is an InputError naming `file`.
void write_synthetic_scan(const std::filesystem::path& file, const SynthScan& scan,
                          const SynthScanOptions& opt);

}  // namespace plantdem::synthetic
