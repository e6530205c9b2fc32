#pragma once
// Mesh cleaning (CGAL): from raw scanner output to a closed, 2-manifold, outward-oriented mesh free of
// self-intersections, each repair counted. Also point-cloud surface reconstruction and the Hausdorff
// distance used to report how far cleaning moved the surface.
#include <map>
#include <string>

#include "builder/mesh.hpp"

namespace plantdem::builder {

struct CleanOptions {
  /// Connected components with fewer than this fraction of the largest component's faces are dropped
  /// (scanner table, debris). Non-dimensional.
  double island_fraction = 0.05;
  /// A vertex whose distance from the centroid of its one-ring exceeds this multiple of the local mean
  /// edge length is a spike (the paper's "nail") and is removed. Non-dimensional.
  double spike_factor = 2.5;
  /// Target edge length of the isotropic remesh, m; 0 chooses 1/60 of the largest extent.
  double target_edge = 0.0;
  /// Tangential relaxation / smoothing iterations after remeshing.
  int smooth_iterations = 3;
};

/// What each cleaning step did (counts of vertices/faces/components touched) plus the final checks.
struct CleanReport {
  std::map<std::string, long> repairs;  ///< e.g. "duplicate_vertices_merged", "degenerate_faces_removed",
                                        ///< "islands_removed", "spikes_removed", "non_manifold_repaired",
                                        ///< "holes_filled", "self_intersections_removed",
                                        ///< "faces_reoriented", "remesh_iterations"
  std::map<std::string, double> seconds;  ///< wall time per step, s (e.g. "fill_holes", "remesh")
  bool closed = false;
  bool manifold = false;
  bool outward = false;
  long self_intersections = 0;  ///< pairs remaining in the final mesh (0 on success)
};

/// Runs the whole cleaning pipeline. Throws StageError(step, why) when a step cannot reach the
/// guarantee (e.g. "fill holes: 2 holes remain").
TriMesh clean_mesh(const TriMesh& raw, const CleanOptions& opt, CleanReport& report);

/// Reconstructs a closed surface from a point cloud (metres) by alpha wrapping (CGAL::alpha_wrap_3):
/// watertight, 2-manifold and intersection-free by construction, lying a small offset (1/30 of alpha,
/// alpha = 4 mean point spacings) outside the points. Wrapping needs no normals, so `normals` may be
/// empty; a single-view scan becomes a thin closed shell around its sheet of points. Shells with fewer
/// than `island_fraction` of the largest shell's faces (stray points) are dropped; separate pieces of
/// the scan above that size are kept. Throws StageError("reconstruct", ...) on failure.
TriMesh reconstruct_surface(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                            CleanReport& report, double island_fraction = 0.005);

/// Symmetric Hausdorff distance between two surfaces (or a point cloud and a surface), m.
double hausdorff_distance(const TriMesh& a, const TriMesh& b);

/// Distance from each point (#P by 3, m) to the surface, m: #P values. For gap statistics (e.g. the
/// share of scan points within a tolerance of a reconstruction) where one maximum says too little.
Eigen::VectorXd point_distances(const Eigen::MatrixX3d& points, const TriMesh& surface);

/// Checks on a cleaned mesh, exposed for tests.
bool is_closed(const TriMesh& m);
bool is_manifold(const TriMesh& m);
long count_self_intersections(const TriMesh& m);

}  // namespace plantdem::builder
