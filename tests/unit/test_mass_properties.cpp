// Mass properties against closed forms: boxes (exact: the formulas are exact for polyhedra) and a fine
// ellipsoid mesh (within 0.5 %); invariance under rigid motion; orientation sign.
#include "builder/mass_properties.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>

#include "mesh_fixtures.hpp"

namespace pb = plantdem::builder;
namespace pt = plantdem::test;

namespace {

constexpr double kDensity = 1540.0;  // kg/m^3, corm (paper Table 1)

Eigen::Vector3d sorted_eigenvalues(const Eigen::Matrix3d& I) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();  // ascending
}

}  // namespace

TEST(MassProperties, UnitCubeIsExact) {
  const pb::TriMesh cube = pt::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const pb::MassProperties mp = pb::mass_properties(cube, 1.0);
  // The divergence-theorem sums are exact for a polyhedron: only round-off remains (1e-12).
  EXPECT_NEAR(mp.volume, 1.0, 1e-12);
  EXPECT_NEAR(mp.area, 6.0, 1e-12);
  EXPECT_NEAR(mp.mass, 1.0, 1e-12);
  EXPECT_LT((mp.center - Eigen::Vector3d::Constant(0.5)).norm(), 1e-12);
  // Cube about its centre: I = m (1 + 1) / 12 = 1/6 on the diagonal, no products of inertia.
  EXPECT_LT((mp.inertia - Eigen::Matrix3d::Identity() / 6.0).norm(), 1e-12);
}

TEST(MassProperties, OffsetBoxIsExact) {
  // A 20 x 30 x 50 mm box far from the origin, as a scan in machine coordinates would be.
  const Eigen::Vector3d lo(1.0, -2.0, 3.0), size(0.02, 0.03, 0.05);
  const pb::MassProperties mp = pb::mass_properties(pt::box(lo, lo + size), kDensity);
  const double V = size.prod();
  const double m = kDensity * V;
  // Exact up to round-off relative to the box (1e-9 of each quantity's scale).
  EXPECT_NEAR(mp.volume, V, 1e-9 * V);
  EXPECT_NEAR(mp.area, 2.0 * (0.02 * 0.03 + 0.03 * 0.05 + 0.02 * 0.05), 1e-12);
  EXPECT_LT((mp.center - (lo + 0.5 * size)).norm(), 1e-9 * size.norm());
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  const Eigen::Vector3d expected(m * (s2.y() + s2.z()) / 12.0, m * (s2.x() + s2.z()) / 12.0,
                                 m * (s2.x() + s2.y()) / 12.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), expected(k), 1e-9 * expected(k)) << k;
  EXPECT_LT(std::abs(mp.inertia(0, 1)) + std::abs(mp.inertia(0, 2)) + std::abs(mp.inertia(1, 2)),
            1e-9 * expected.maxCoeff());
}

TEST(MassProperties, TwoDisjointBoxesFollowTheParallelAxisTheorem) {
  // Two unit cubes, centres (0.5,0.5,0.5) and (3.5,0.5,0.5): the combined centre is (2,0.5,0.5) and,
  // by the parallel-axis theorem, I_yy = I_zz = 2 (1/6 + 1.5^2), I_xx = 2/6. Exact for polyhedra.
  pb::TriMesh a = pt::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const pb::TriMesh b = pt::box(Eigen::Vector3d(3, 0, 0), Eigen::Vector3d(4, 1, 1));
  pb::TriMesh both;
  both.V.resize(16, 3);
  both.V << a.V, b.V;
  both.F.resize(24, 3);
  both.F << a.F, (b.F.array() + 8).matrix();
  const pb::MassProperties mp = pb::mass_properties(both, 1.0);
  EXPECT_NEAR(mp.volume, 2.0, 1e-12);
  EXPECT_LT((mp.center - Eigen::Vector3d(2.0, 0.5, 0.5)).norm(), 1e-12);
  EXPECT_NEAR(mp.inertia(0, 0), 2.0 / 6.0, 1e-12);
  EXPECT_NEAR(mp.inertia(1, 1), 2.0 * (1.0 / 6.0 + 2.25), 1e-12);
  EXPECT_NEAR(mp.inertia(2, 2), 2.0 * (1.0 / 6.0 + 2.25), 1e-12);
}

TEST(MassProperties, FineEllipsoidMatchesClosedForm) {
  // Corm-like semi-axes (mm -> m). A 400 x 800 UV mesh is inscribed; its volume and moments fall
  // short of the smooth ellipsoid by O((pi/400)^2) ~ 1e-4, well inside the 0.5 % check.
  const double a = 0.0201, b = 0.0312, c = 0.0415;
  const pb::TriMesh mesh = pt::uv_ellipsoid(a, b, c, 400, 800);
  const pb::MassProperties mp = pb::mass_properties(mesh, kDensity);
  const double V = 4.0 / 3.0 * std::numbers::pi * a * b * c;
  const double m = kDensity * V;
  constexpr double tol = 0.005;  // volume and inertia within 0.5 % at fine resolution
  EXPECT_NEAR(mp.volume, V, tol * V);
  EXPECT_NEAR(mp.mass, m, tol * m);
  // Centre at the origin to round-off relative to the size (the mesh is symmetric).
  EXPECT_LT(mp.center.norm(), 1e-9 * c);
  const Eigen::Vector3d expected(m * (b * b + c * c) / 5.0, m * (a * a + c * c) / 5.0,
                                 m * (a * a + b * b) / 5.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mp.inertia(k, k), expected(k), tol * expected(k)) << k;
  // The mesh is mirror-symmetric in all three planes: products of inertia vanish to round-off.
  EXPECT_LT(std::abs(mp.inertia(0, 1)) + std::abs(mp.inertia(0, 2)) + std::abs(mp.inertia(1, 2)),
            1e-9 * expected.maxCoeff());
  // Discretization must be the only error: it shrinks as the mesh is refined (second order), so a
  // mesh with half the resolution has a clearly larger volume deficit (ratio ~4, asserted > 2).
  const double coarse = pb::mass_properties(pt::uv_ellipsoid(a, b, c, 200, 400), kDensity).volume;
  EXPECT_GT(V - coarse, 2.0 * (V - mp.volume));
  EXPECT_GT(V - mp.volume, 0.0);  // an inscribed polyhedron is smaller than the ellipsoid
}

TEST(MassProperties, InwardMeshHasNegativeVolume) {
  pb::TriMesh mesh = pt::uv_ellipsoid(0.03, 0.03, 0.04, 60, 120);
  const pb::MassProperties out = pb::mass_properties(mesh, kDensity);
  mesh.F.col(1).swap(mesh.F.col(2));  // flip every face
  const pb::MassProperties in = pb::mass_properties(mesh, kDensity);
  // Flipping every face negates each signed tetrahedron: exactly the negative, up to round-off.
  EXPECT_GT(out.volume, 0.0);
  EXPECT_LT(in.volume, 0.0);
  EXPECT_NEAR(in.volume, -out.volume, 1e-12 * out.volume);
  EXPECT_NEAR(in.mass, -out.mass, 1e-12 * out.mass);
  EXPECT_NEAR(in.area, out.area, 1e-12 * out.area);  // area does not depend on orientation
  // The centre is a ratio of two sign-flipped integrals: unchanged.
  EXPECT_LT((in.center - out.center).norm(), 1e-12);
}

TEST(MassProperties, RigidMotionKeepsPrincipalMomentsAndFrameRecoversAxes) {
  // Three distinct semi-axes so the principal axes are well defined; extents 40 x 60 x 90 mm.
  const double a = 0.020, b = 0.030, c = 0.045;
  const pb::TriMesh body = pt::uv_ellipsoid(a, b, c, 120, 240);
  const Eigen::Matrix3d Q = pt::skew_rotation();
  const Eigen::Vector3d t(0.31, -0.12, 0.57);
  const pb::TriMesh moved = pt::rigidly_moved(body, Q, t);

  const pb::MassProperties mp0 = pb::mass_properties(body, kDensity);
  const pb::MassProperties mp1 = pb::mass_properties(moved, kDensity);
  // Volume and principal moments are invariant under rigid motion; only round-off differs (1e-9).
  EXPECT_NEAR(mp1.volume, mp0.volume, 1e-9 * mp0.volume);
  const Eigen::Vector3d e0 = sorted_eigenvalues(mp0.inertia), e1 = sorted_eigenvalues(mp1.inertia);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(e1(k), e0(k), 1e-9 * e0(k)) << k;
  EXPECT_LT((mp1.center - t).norm(), 1e-9);

  const pb::PrincipalFrame fr = pb::principal_frame(moved);
  EXPECT_NEAR(fr.R.determinant(), 1.0, 1e-12);  // a proper rotation, right-handed
  EXPECT_LT((fr.R * fr.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((fr.center - t).norm(), 1e-9);
  // Body z is the longest axis (c, along Q e_z), body x the middle one (b, Q e_y), body y the
  // shortest (a, Q e_x); each up to sign. Distinct moments make the axes exact to round-off (1e-9).
  EXPECT_NEAR(std::abs(fr.R.row(2).dot(Q.col(2))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(fr.R.row(0).dot(Q.col(1))), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(fr.R.row(1).dot(Q.col(0))), 1.0, 1e-9);

  const pb::TriMesh aligned = pb::transformed(moved, fr);
  const Eigen::Vector3d ext = pb::extents(aligned);
  // Extents of the aligned mesh are the ellipsoid's diameters (vertices lie on the surface; the UV
  // rings reach the equator and the poles exactly at these resolutions: 1e-9 of the size).
  EXPECT_NEAR(ext.x(), 2 * b, 1e-9);
  EXPECT_NEAR(ext.y(), 2 * a, 1e-9);
  EXPECT_NEAR(ext.z(), 2 * c, 1e-9);
  // In the body frame the centre is the origin and the inertia is diagonal (the ClumpTemplate promise).
  const pb::MassProperties mpa = pb::mass_properties(aligned, kDensity);
  EXPECT_LT(mpa.center.norm(), 1e-9);
  EXPECT_NEAR(mpa.volume, mp0.volume, 1e-9 * mp0.volume);  // orientation kept by det R = +1
  const double off = std::abs(mpa.inertia(0, 1)) + std::abs(mpa.inertia(0, 2)) + std::abs(mpa.inertia(1, 2));
  EXPECT_LT(off, 1e-9 * mpa.inertia.diagonal().maxCoeff());
  EXPECT_GE(ext.x(), ext.y());
  EXPECT_GE(ext.z(), ext.x());
}

TEST(MassProperties, CormSizedEllipsoidFrameOrdersByExtent) {
  // The mother corm's nearly round cross-section (32.1 vs 32.2 mm): the longer of the two short axes
  // must become x. The mesh is axis-aligned, so the frame is a signed permutation.
  const pb::TriMesh mesh = pt::uv_ellipsoid(0.0321, 0.0322, 0.0415, 100, 200);
  const pb::PrincipalFrame fr = pb::principal_frame(mesh);
  const Eigen::Vector3d ext = pb::extents(pb::transformed(mesh, fr));
  EXPECT_NEAR(fr.R.determinant(), 1.0, 1e-12);
  // 1e-6 m: far below the 0.1 mm difference being resolved, far above round-off.
  EXPECT_NEAR(ext.x(), 0.0644, 1e-6);
  EXPECT_NEAR(ext.y(), 0.0642, 1e-6);
  EXPECT_NEAR(ext.z(), 0.0830, 1e-6);
}

TEST(MassProperties, ExtentsOfABox) {
  const pb::TriMesh m = pt::box(Eigen::Vector3d(-1, 2, 3), Eigen::Vector3d(0.5, 2.25, 7));
  EXPECT_LT((pb::extents(m) - Eigen::Vector3d(1.5, 0.25, 4.0)).norm(), 1e-15);  // max - min, exact
}
