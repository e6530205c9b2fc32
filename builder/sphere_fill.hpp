#pragma once
// Multi-sphere filling like EDEM's "fast filling": a signed distance field of the mesh (OpenVDB), then
// greedy placement of maximal inscribed spheres, each chosen to cover the most volume not yet covered,
// under controls for count, minimum radius and overlap. Quality is measured on the same grid.
#include <vector>

#include "builder/mesh.hpp"
#include "solver/model.hpp"

namespace plantdem::builder {

struct FillOptions {
  int max_spheres = 58;     ///< paper: 58 filling spheres for the mother corm
  double min_radius = 0.0;  ///< m; 0 chooses 4 voxels. Smaller spheres are never placed.
  /// How far a sphere may reach outside the surface, as a fraction of its radius (0 = strictly
  /// inscribed; larger = smoother, fuller outline at the price of volume outside). Non-dimensional.
  /// Default 0: on the corm-sized ellipsoid (58 spheres) inscribed balls already cover 0.998 of the
  /// volume with nothing outside, while 0.02 puts 4 % of the volume outside (a filling may leave
  /// at most 3 %).
  double overshoot = 0.0;
  double voxel_size = 0.0;  ///< m; 0 chooses largest extent / 120
};

/// Volumes are counted in voxels of one grid (a voxel belongs to the mesh or to a sphere when its
/// centre does), so coverage and outside fraction share their discretization. The gap of a surface
/// point p is max(0, min_i(|p - c_i| - r_i)): 0 where a sphere reaches p, else the distance to the
/// nearest sphere surface; its statistics are weighted by the surface area each sample stands for.
struct FillQuality {
  double coverage = 0.0;            ///< fraction of the mesh volume inside the union of spheres
  double outside_fraction = 0.0;    ///< union volume outside the mesh / mesh volume
  double union_volume_ratio = 0.0;  ///< sphere-union volume / mesh volume
  double gap_mean = 0.0;            ///< m: mean distance from surface samples to the union of spheres
  double gap_p95 = 0.0;             ///< m: 95th percentile of that distance
};

struct FillResult {
  std::vector<TemplateSphere> spheres;  ///< in the mesh's frame, m
  FillQuality quality;
};

/// The mesh must be closed and outward. Throws StageError("fill", ...) if no sphere fits.
FillResult fill_spheres(const TriMesh& mesh, const FillOptions& opt);

/// Quality of any sphere set against a mesh, on a grid of `voxel_size` (m; 0 = extent / 120).
FillQuality fill_quality(const TriMesh& mesh, const std::vector<TemplateSphere>& spheres,
                         double voxel_size = 0.0);

}  // namespace plantdem::builder
