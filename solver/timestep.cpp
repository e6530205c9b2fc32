// The critical bond step's kernels (solver/timestep.hpp has the rationale). Out of line: the 6 x 6
// eigen-solver they instantiate would otherwise be compiled again in every file that includes the world.
#include "solver/timestep.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>
#include <random>

namespace plantdem::dem {

double bond_end_omega_squared(const BondParams& p, const BondSection& s, const Vec3& n, const Vec3& contact,
                              const BondEnd& e) {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  // Two unit tangents completing n.
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitY());
  const Vec3 t1 = n.cross(helper).normalized(), t2 = n.cross(t1);
  const Vec3 dir[6] = {n, t1, t2, n, t1, t2};
  const double kn = p.normal_stiffness * s.area, kt = p.shear_stiffness * s.area;
  const double ktw = p.shear_stiffness * s.polar, kb = 0.5 * p.normal_stiffness * s.polar;
  const double k[6] = {kn, kt, kt, ktw, kb, kb};
  // Rows of G for this end (the sign of the other end's rows does not enter): (e, arm x e) or (0, e).
  const Vec3 arm = contact - e.center;
  Mat6 g;
  for (int r = 0; r < 6; ++r) {
    const double sk = std::sqrt(k[r]);
    if (r < 3) {
      g.block<1, 3>(r, 0) = sk * dir[r].transpose();
      g.block<1, 3>(r, 3) = sk * arm.cross(dir[r]).transpose();
    } else {
      g.block<1, 3>(r, 0).setZero();
      g.block<1, 3>(r, 3) = sk * dir[r].transpose();
    }
  }
  Mat6 minv = Mat6::Zero();
  minv.block<3, 3>(0, 0) = e.inv_mass * Mat3::Identity();
  minv.block<3, 3>(3, 3) = e.inv_inertia;
  const Mat6 m = g * minv * g.transpose();
  Eigen::SelfAdjointEigenSolver<Mat6> eig(0.5 * (m + m.transpose()), Eigen::EigenvaluesOnly);
  return std::max(0.0, eig.eigenvalues().maxCoeff());
}

BondLink bond_link(const BondParams& p, const BondSection& s, const Vec3& n, const Vec3& contact, int a,
                   const Vec3& ca, int b, const Vec3& cb) {
  BondLink l;
  l.a = a;
  l.b = b;
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::UnitY());
  const Vec3 t1 = n.cross(helper).normalized(), t2 = n.cross(t1);
  const Vec3 dir[3] = {n, t1, t2};
  const double kn = p.normal_stiffness * s.area, kt = p.shear_stiffness * s.area;
  const double ktw = p.shear_stiffness * s.polar, kb = 0.5 * p.normal_stiffness * s.polar;
  const double k[6] = {kn, kt, kt, ktw, kb, kb};
  for (int r = 0; r < 6; ++r) {
    l.k[r] = k[r];
    const Vec3& e = dir[r % 3];
    if (r < 3) {
      l.lin[r] = e;
      l.ang_a[r] = (contact - ca).cross(e);
      l.ang_b[r] = (contact - cb).cross(e);
    } else {
      l.lin[r] = Vec3::Zero();
      l.ang_a[r] = l.ang_b[r] = e;
    }
  }
  return l;
}

double network_omega_squared(const std::vector<BondLink>& links, const std::vector<BondEnd>& nodes) {
  const size_t n = nodes.size();
  if (links.empty() || n == 0) return 0.0;
  std::vector<double> mass(n);
  std::vector<Mat3> inertia(n);
  for (size_t i = 0; i < n; ++i) {
    mass[i] = 1.0 / nodes[i].inv_mass;
    inertia[i] = nodes[i].inv_inertia.inverse();
  }
  std::vector<Vec3> v(n), w(n), fv(n), fw(n);
  std::mt19937 gen(20261217u);
  const auto draw = [&gen] { return static_cast<double>(gen()) / 4294967296.0 - 0.5; };
  for (size_t i = 0; i < n; ++i) {
    v[i] = Vec3(draw(), draw(), draw()) / std::sqrt(mass[i]);
    w[i] = Vec3(draw(), draw(), draw()) / std::sqrt(inertia[i].trace() / 3.0);
  }
  double quotient = 0.0;
  for (int it = 0; it < kNetworkIterations; ++it) {
    // f = K x and x^T K x, spring by spring.
    for (size_t i = 0; i < n; ++i) fv[i] = fw[i] = Vec3::Zero();
    double kxx = 0.0;
    for (const BondLink& l : links) {
      for (int r = 0; r < 6; ++r) {
        double rate = 0.0;
        if (l.a >= 0) rate += l.lin[r].dot(v[static_cast<size_t>(l.a)]) + l.ang_a[r].dot(w[static_cast<size_t>(l.a)]);
        if (l.b >= 0) rate -= l.lin[r].dot(v[static_cast<size_t>(l.b)]) + l.ang_b[r].dot(w[static_cast<size_t>(l.b)]);
        const double f = l.k[r] * rate;
        kxx += f * rate;
        if (l.a >= 0) {
          fv[static_cast<size_t>(l.a)] += f * l.lin[r];
          fw[static_cast<size_t>(l.a)] += f * l.ang_a[r];
        }
        if (l.b >= 0) {
          fv[static_cast<size_t>(l.b)] -= f * l.lin[r];
          fw[static_cast<size_t>(l.b)] -= f * l.ang_b[r];
        }
      }
    }
    double mxx = 0.0;
    for (size_t i = 0; i < n; ++i) mxx += mass[i] * v[i].squaredNorm() + w[i].dot(inertia[i] * w[i]);
    const double next = kxx / mxx;
    const bool converged = it > 10 && std::abs(next - quotient) <= 1e-6 * next;
    quotient = std::max(quotient, next);
    if (converged) break;
    // x <- M^-1 K x, scaled to x^T M x = 1.
    double norm = 0.0;
    for (size_t i = 0; i < n; ++i) {
      v[i] = nodes[i].inv_mass * fv[i];
      w[i] = nodes[i].inv_inertia * fw[i];
      norm += mass[i] * v[i].squaredNorm() + w[i].dot(inertia[i] * w[i]);
    }
    if (!(norm > 0.0)) break;
    const double scale = 1.0 / std::sqrt(norm);
    for (size_t i = 0; i < n; ++i) {
      v[i] *= scale;
      w[i] *= scale;
    }
  }
  return quotient;
}

}  // namespace plantdem::dem
