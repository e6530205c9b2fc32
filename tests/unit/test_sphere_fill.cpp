// Sphere filling and its quality measures: the acceptance check on a corm-sized ellipsoid,
// closed-form cases (one sphere in a sphere, a box whose distance field is known exactly), the quality
// measures on hand-made sphere sets, the options, and determinism.
#include "builder/sphere_fill.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "mesh_fixtures.hpp"
#include "solver/error.hpp"

namespace pb = plantdem::builder;
namespace pt = plantdem::test;

namespace {

// Mother corm semi-axes (paper: 64.26 x 64.46 x 83.01 mm), m.
constexpr double kA = 0.0321, kB = 0.0322, kC = 0.0415;

const pb::TriMesh& corm_ellipsoid() {
  static const pb::TriMesh m = pt::uv_ellipsoid(kA, kB, kC, 120, 240);
  return m;
}

/// Default voxel size of the fill: largest extent / 120.
double default_voxel(const pb::TriMesh& m) {
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).maxCoeff() / 120.0;
}

/// Exact distance from an interior point to the surface of the box [lo, hi].
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
}

}  // namespace

TEST(SphereFill, CormEllipsoidWith58SpheresMeetsIssueAcceptance) {
  const pb::TriMesh& mesh = corm_ellipsoid();
  const pb::FillOptions opt;  // defaults: the acceptance check is on the defaults
  ASSERT_EQ(opt.max_spheres, 58);
  const pb::FillResult r = pb::fill_spheres(mesh, opt);  // speed: bench/bench_mesh_to_model
  const pb::FillQuality& q = r.quality;
  std::cout << "corm ellipsoid: " << r.spheres.size() << " spheres, coverage " << q.coverage << ", outside "
            << q.outside_fraction << ", union/volume " << q.union_volume_ratio << ", gap mean "
            << q.gap_mean * 1e3 << " mm, gap p95 " << q.gap_p95 * 1e3 << " mm\n";

  // The fill's guarantee: coverage >= 0.90 and outside_fraction <= 0.03 with 58 spheres (the paper's count).
  EXPECT_GE(q.coverage, 0.90);
  EXPECT_LE(q.outside_fraction, 0.03);
  EXPECT_NEAR(q.union_volume_ratio, q.coverage + q.outside_fraction, 1e-12);  // same voxel counts
  ASSERT_LE(r.spheres.size(), 58u);
  ASSERT_GE(r.spheres.size(), 1u);
  const double min_r = 4.0 * default_voxel(mesh);  // header: min_radius 0 chooses 4 voxels
  for (const auto& s : r.spheres) {
    EXPECT_GE(s.radius, min_r);
    // Inscribed (overshoot 0): centre inside the ellipsoid and radius below the smallest semi-axis.
    EXPECT_LT(s.center.cwiseQuotient(Eigen::Vector3d(kA, kB, kC)).squaredNorm(), 1.0);
    EXPECT_LE(s.radius, kA * (1.0 + 1e-6));
  }
  // The surface gap of a faithful fill is a fraction of a voxel on average (measured 0.04 mm at a
  // 0.69 mm voxel); a voxel is the resolution the fill works at, so more means lost detail.
  EXPECT_LT(q.gap_mean, default_voxel(mesh));
  EXPECT_LT(q.gap_p95, 2.0 * default_voxel(mesh));
}

TEST(SphereFill, RotatedCormEllipsoidIsFilledAsWell) {
  // The grid is axis-aligned; a rotated, translated body must not depend on that.
  const pb::TriMesh mesh = pt::rigidly_moved(pt::uv_ellipsoid(kA, kB, kC, 80, 160), pt::skew_rotation(),
                                             Eigen::Vector3d(0.1, 0.2, -0.3));
  const pb::FillResult r = pb::fill_spheres(mesh, pb::FillOptions{});
  // Same acceptance as the aligned case.
  EXPECT_GE(r.quality.coverage, 0.90);
  EXPECT_LE(r.quality.outside_fraction, 0.03);
  EXPECT_LE(r.spheres.size(), 58u);
}

TEST(SphereFill, OneSphereInASphereCoversIt) {
  const double R = 0.02;
  const pb::TriMesh mesh = pt::uv_ellipsoid(R, R, R, 100, 200);
  pb::FillOptions opt;
  opt.max_spheres = 1;
  const pb::FillResult r = pb::fill_spheres(mesh, opt);
  ASSERT_EQ(r.spheres.size(), 1u);
  const double h = default_voxel(mesh);
  // The medial axis of a sphere is its centre; the grid is centred on the bounding box, so a voxel
  // centre sits on it. Centre within a voxel, radius the inscribed one within a voxel.
  EXPECT_LT(r.spheres[0].center.norm(), h);
  EXPECT_NEAR(r.spheres[0].radius, R, h);
  // The ball misses only the facets' caps, at most R (1 - cos(pi/100)) = 5e-4 R deep, about 0.15 % of
  // the volume; 0.99 leaves room for voxel rounding. Inscribed: nothing outside but rounding.
  EXPECT_GE(r.quality.coverage, 0.99);
  EXPECT_LE(r.quality.outside_fraction, 1e-3);
  // Every surface sample lies between the ball's and the circumscribed radius: gap below a voxel.
  EXPECT_LT(r.quality.gap_p95, h);
}

TEST(SphereFill, BoxSpheresAreInscribedByTheExactDistance) {
  // A 40 x 30 x 20 mm box: its distance field is known in closed form, which checks the field.
  const Eigen::Vector3d lo(0.0, 0.0, 0.0), hi(0.04, 0.03, 0.02);
  const pb::TriMesh mesh = pt::box(lo, hi);
  const pb::FillResult r = pb::fill_spheres(mesh, pb::FillOptions{});
  const double h = default_voxel(mesh);
  ASSERT_GE(r.spheres.size(), 1u);
  EXPECT_LE(r.spheres.size(), 58u);
  for (const auto& s : r.spheres) {
    // Radius = distance at the centre (overshoot 0). The field's distances are to exact closest
    // points stored in single precision: 1e-3 voxel.
    EXPECT_NEAR(s.radius, box_distance(s.center, lo, hi), 1e-3 * h);
    EXPECT_GE(s.radius, 4.0 * h);
  }
  // The largest inscribed ball has the half thickness, 10 mm; the greedy takes it first.
  EXPECT_NEAR(r.spheres[0].radius, 0.01, 1e-3 * h);
  // Inscribed balls cannot reach the box's 12 edges and 8 corners: coverage well below 1 (measured
  // 0.848). 0.80 is a regression floor; nothing may stick out (only voxel rounding, 1e-3).
  EXPECT_GE(r.quality.coverage, 0.80);
  EXPECT_LT(r.quality.coverage, 0.95);
  EXPECT_LE(r.quality.outside_fraction, 1e-3);
}

TEST(SphereFill, OvershootGrowsEveryRadiusByItsFraction) {
  const Eigen::Vector3d lo(0.0, 0.0, 0.0), hi(0.04, 0.03, 0.02);
  const pb::TriMesh mesh = pt::box(lo, hi);
  pb::FillOptions opt;
  opt.overshoot = 0.1;
  opt.max_spheres = 10;
  const pb::FillResult r = pb::fill_spheres(mesh, opt);
  const double h = default_voxel(mesh);
  ASSERT_EQ(r.spheres.size(), 10u);  // ten balls with a positive gain fit in the box
  for (const auto& s : r.spheres) EXPECT_NEAR(s.radius, 1.1 * box_distance(s.center, lo, hi), 1e-3 * h);
  // A 10 mm ball reaching 1 mm through a flat face puts a cap of pi (1 mm)^2 (11 - 1/3) mm outside:
  // the outside fraction must be clearly positive now.
  EXPECT_GT(r.quality.outside_fraction, 1e-3);
}

TEST(SphereFill, MaxSpheresAndMinRadiusAreHonoured) {
  const pb::TriMesh mesh = pt::uv_ellipsoid(kA, kB, kC, 80, 160);
  pb::FillOptions few;
  few.max_spheres = 5;
  EXPECT_EQ(pb::fill_spheres(mesh, few).spheres.size(), 5u);

  pb::FillOptions big;
  big.min_radius = 0.030;  // m: only balls near the middle of the axis are this large
  const pb::FillResult r = pb::fill_spheres(mesh, big);
  ASSERT_GE(r.spheres.size(), 1u);
  for (const auto& s : r.spheres) EXPECT_GE(s.radius, 0.030);
  // Balls of 30 mm or more have centres within z30 = sqrt((c^2 - a^2)(1 - (30/a)^2)) = 9.4 mm of the
  // middle (r(z) = a sqrt(1 - z^2/(c^2 - a^2)) on the axis) and reach at most z30 + 30 = 39.4 mm: the
  // two polar caps beyond, 0.39 % of the volume, stay uncovered.
  EXPECT_LT(r.quality.coverage, 0.995);

  pb::FillOptions none;
  none.min_radius = 0.040;  // larger than the smallest semi-axis: no ball fits
  EXPECT_THROW(pb::fill_spheres(mesh, none), plantdem::StageError);
}

TEST(SphereFill, BadInputThrowsStageError) {
  EXPECT_THROW(pb::fill_spheres(pb::TriMesh{}, pb::FillOptions{}), plantdem::StageError);
  pb::FillOptions neg;
  neg.overshoot = -0.1;
  EXPECT_THROW(pb::fill_spheres(pt::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), neg),
               plantdem::StageError);
}

TEST(SphereFill, SameInputGivesIdenticalSpheres) {
  const pb::TriMesh mesh = pt::uv_ellipsoid(0.020, 0.030, 0.045, 80, 160);
  const pb::FillResult a = pb::fill_spheres(mesh, pb::FillOptions{});
  const pb::FillResult b = pb::fill_spheres(mesh, pb::FillOptions{});
  // Bitwise: gains are integer counts and ties are broken by grid order (sphere_fill.cpp).
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres[i].center, b.spheres[i].center) << i;
    EXPECT_EQ(a.spheres[i].radius, b.spheres[i].radius) << i;
  }
  EXPECT_EQ(a.quality.coverage, b.quality.coverage);
  EXPECT_EQ(a.quality.gap_p95, b.quality.gap_p95);
}

TEST(FillQuality, ConcentricSpheresGiveClosedFormMeasures) {
  const double R = 0.02;
  const pb::TriMesh mesh = pt::uv_ellipsoid(R, R, R, 100, 200);
  const double h = R / 60.0;  // 60 voxels per radius

  // A ball 10 % larger than the body: everything covered, 1.1^3 - 1 = 0.331 outside, and every
  // surface point inside its reach, so the gap is exactly 0. Voxel counting of two spherical shells
  // errs by O(h / R) = 1.7 %, hence 0.01 absolute on volume ratios.
  const pb::FillQuality big = pb::fill_quality(mesh, {{Eigen::Vector3d::Zero(), 1.1 * R}}, h);
  EXPECT_GE(big.coverage, 0.999);
  EXPECT_NEAR(big.outside_fraction, 1.331 - 1.0, 0.01);
  EXPECT_NEAR(big.union_volume_ratio, 1.331, 0.01);
  EXPECT_EQ(big.gap_mean, 0.0);
  EXPECT_EQ(big.gap_p95, 0.0);

  // A ball of 0.8 R: coverage 0.8^3 = 0.512, nothing outside, gap 0.2 R everywhere (surface samples
  // lie between R cos(pi/100) and R from the centre: 5e-4 R; 0.002 R leaves room for it).
  const pb::FillQuality small = pb::fill_quality(mesh, {{Eigen::Vector3d::Zero(), 0.8 * R}}, h);
  EXPECT_NEAR(small.coverage, 0.512, 0.01);
  EXPECT_EQ(small.outside_fraction, 0.0);
  EXPECT_NEAR(small.gap_mean, 0.2 * R, 0.002 * R);
  EXPECT_NEAR(small.gap_p95, 0.2 * R, 0.002 * R);

  // A ball of radius R off-centre by d = 0.5 R: two unit balls at distance d overlap in a lens of
  // pi (4 + d)(2 - d)^2 / 12, i.e. (4 + d)(2 - d)^2 / 16 = 0.6328 of either ball: coverage 0.6328 and
  // 0.3672 outside. Surface point at polar angle t from +x: gap = R max(0, sqrt(1.25 - cos t) - 1);
  // cos t is uniform over the area (Archimedes), so the mean is R/6 and the 95th percentile is at
  // cos t = -0.9: R (sqrt(2.15) - 1) = 0.4663 R. Facet depth (5e-4 R) and sampling: 0.005 R.
  const pb::FillQuality off = pb::fill_quality(mesh, {{Eigen::Vector3d(0.5 * R, 0, 0), R}}, h);
  const double lens = (4.0 + 0.5) * 1.5 * 1.5 / 16.0;
  EXPECT_NEAR(off.coverage, lens, 0.01);
  EXPECT_NEAR(off.outside_fraction, 1.0 - lens, 0.01);
  EXPECT_NEAR(off.gap_mean, R / 6.0, 0.005 * R);
  EXPECT_NEAR(off.gap_p95, (std::sqrt(2.15) - 1.0) * R, 0.005 * R);

  // No spheres: nothing covered.
  const pb::FillQuality none = pb::fill_quality(mesh, {}, h);
  EXPECT_EQ(none.coverage, 0.0);
  EXPECT_EQ(none.union_volume_ratio, 0.0);
}
