// Mass properties of a closed triangle mesh, exact for the polyhedron.
//
// Rationale. By the divergence theorem every volume integral of a polynomial over the solid becomes a
// sum over its faces; for a triangle mesh the sum is most simply written as one signed tetrahedron per
// face, spanned by the face and a common reference point o (Mirtich, "Fast and accurate computation
// of polyhedral mass properties", J. Graphics Tools 1(2), 1996; Eberly, "Polyhedral Mass Properties
// (Revisited)", Geometric Tools, 2002). Tetrahedra of faces seen from o from behind count negatively,
// so the sum is exact for any closed, consistently oriented mesh, convex or not, and its sign tells the
// orientation (outward: positive volume).
//
// For a tetrahedron (o, o + a, o + b, o + c), with signed volume v = a . (b x c) / 6 and s = a + b + c,
// the moments relative to o are (Tonon, "Explicit exact formulas for the 3-D tetrahedron inertia
// tensor in terms of its vertex coordinates", J. Math. Stat. 1(1), 2004, written in covariance form):
//   int 1     dV = v
//   int x     dV = v s / 4
//   int x x^T dV = v / 20 (a a^T + b b^T + c c^T + s s^T)
// The second-moment ("covariance") matrix C = int x x^T dV gives the inertia tensor of unit density
// as I = tr(C) 1 - C; moving it to the centre of mass is the parallel-axis theorem C_G = C - V g g^T.
// The reference point o is the vertex centroid: moments about a point near the body keep the
// cancellation error small for a scan far from the origin.
#include "builder/mass_properties.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>

namespace plantdem::builder {

MassProperties mass_properties(const TriMesh& mesh, double density) {
  MassProperties out;
  if (mesh.F.rows() == 0 || mesh.V.rows() == 0) return out;

  const Eigen::Vector3d o = mesh.V.colwise().mean().transpose();
  double volume = 0.0;
  double area = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // int (x - o) dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // int (x - o)(x - o)^T dV
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose() - o;
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose() - o;
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose() - o;
    const Eigen::Vector3d bxc = b.cross(c);
    const double v = a.dot(bxc) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    volume += v;
    first += v * s / 4.0;
    second += (v / 20.0) * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    area += 0.5 * (b - a).cross(c - a).norm();
  }

  out.volume = volume;
  out.area = area;
  if (volume == 0.0) {
    // A flat or empty surface has no interior: no centre of mass to speak of, report the centroid.
    out.center = o;
    return out;
  }
  // The first and second moments carry the orientation's sign as the volume does, so g is the centre
  // of mass for inward and outward meshes alike; the inertia and mass keep the sign (negative for an
  // inward mesh), which is what makes an orientation error visible downstream.
  const Eigen::Vector3d g = first / volume;  // relative to o
  const Eigen::Matrix3d c_g = second - volume * g * g.transpose();
  Eigen::Matrix3d inertia = c_g.trace() * Eigen::Matrix3d::Identity() - c_g;
  inertia = 0.5 * (inertia + inertia.transpose());  // exact symmetry: round-off only
  out.center = o + g;
  out.inertia = density * inertia;
  out.mass = density * volume;
  return out;
}

PrincipalFrame principal_frame(const TriMesh& mesh) {
  PrincipalFrame frame;
  if (mesh.V.rows() == 0) return frame;
  const MassProperties mp = mass_properties(mesh, 1.0);
  frame.center = mp.center;
  if (mp.volume == 0.0) return frame;

  // The principal axes are the eigenvectors of the inertia tensor (sign of the volume does not change
  // them). Which eigenvector becomes x, y or z is decided by the extent of the vertices along it, the
  // quantity users read as length x width x height, not by the moments: for a near-spherical corm the
  // moments are close and their order says little about the outline.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);
  const Eigen::Matrix3d axes = eig.eigenvectors();  // columns, unit length
  std::array<double, 3> ext{};
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd proj = (mesh.V.rowwise() - mp.center.transpose()) * axes.col(k);
    ext[k] = proj.maxCoeff() - proj.minCoeff();
  }
  std::array<int, 3> order{0, 1, 2};
  // Ascending extent, ties kept in eigen-solver order so the result is deterministic: y, x, z.
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return ext[i] < ext[j]; });

  // Eigenvectors are defined up to sign: fix it so the component of largest magnitude is positive,
  // which keeps a mesh that is already aligned with its axes (nearly) unrotated.
  const auto canonical = [](Eigen::Vector3d v) {
    Eigen::Index imax = 0;
    v.cwiseAbs().maxCoeff(&imax);
    return v(imax) < 0.0 ? Eigen::Vector3d(-v) : v;
  };
  const Eigen::Vector3d ex = canonical(axes.col(order[1]));
  const Eigen::Vector3d ez = canonical(axes.col(order[2]));
  const Eigen::Vector3d ey = ez.cross(ex);  // right-handed by construction (ex, ez orthonormal)
  frame.R.row(0) = ex.transpose();
  frame.R.row(1) = ey.transpose();
  frame.R.row(2) = ez.transpose();
  return frame;
}

TriMesh transformed(const TriMesh& mesh, const PrincipalFrame& frame) {
  TriMesh out;
  // x_body = R (x - center); a proper rotation (det R = +1) keeps the faces' orientation, so F is kept.
  out.V = (mesh.V.rowwise() - frame.center.transpose()) * frame.R.transpose();
  out.F = mesh.F;
  return out;
}

Eigen::Vector3d extents(const TriMesh& mesh) {
  if (mesh.V.rows() == 0) return Eigen::Vector3d::Zero();
  return (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).transpose();
}

}  // namespace plantdem::builder
