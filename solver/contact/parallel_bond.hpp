#pragma once
// Parallel bond (Potyondy & Cundall 2004, "A bonded-particle model for rock"; EDEM "Hertz-Mindlin with
// bonding"; the paper's eqs 5-8). A bond is a cylinder of radius R_B between two particle centres that
// carries force and moment built up incrementally from the relative motion after it forms:
//   dFn = -vn Sn A dt,  dFt = -vt St A dt,  dTn = -wn St J dt,  dTt = -wt Sn (J/2) dt
//   A = pi R_B^2,  J = pi R_B^4 / 2
// and breaks when
//   sigma = -Fn/A + 2 |Tt| R_B / J > sigma_max   or   tau = |Ft|/A + |Tn| R_B / J > tau_max
// (Fn < 0 in tension in our convention: normal from j to i, forces on i). The tangential vectors are
// turned with the bond each step: projected onto the current tangent plane with their length kept.
#include <cmath>

#include "solver/contact/geometry.hpp"
#include "solver/materials.hpp"

namespace plantdem::dem {

struct BondSection {
  double radius = 0.0;  ///< R_B, m
  double area = 0.0;    ///< A = pi R_B^2, m^2
  double polar = 0.0;   ///< J = pi R_B^4 / 2, m^4
  // Derived from the three above (bond_section), so that the breakage test of every bond in every step
  // needs no division: 1 / A, 1/m^2, and R_B / J, 1/m^3.
  double inv_area = 0.0;
  double arm = 0.0;
};

/// The derived members of s from its radius, area and polar moment.
inline void derive_section(BondSection& s) {
  s.inv_area = 1.0 / s.area;
  s.arm = s.radius / s.polar;
}

inline BondSection bond_section(double radius) {
  BondSection s{radius, M_PI * radius * radius, 0.5 * M_PI * radius * radius * radius * radius};
  derive_section(s);
  return s;
}

/// Load carried by one bond, on body i; moments about the bond centre.
struct BondLoad {
  double fn = 0.0;          ///< N, along n (negative in tension)
  Vec3 ft = Vec3::Zero();   ///< N, tangential force
  double mn = 0.0;          ///< N m, twisting moment along n
  Vec3 mt = Vec3::Zero();   ///< N m, bending moment
};

/// One increment of eqs 5-8. @param v_rel translational velocity of i relative to j at the bond centre,
/// m/s; @param w_rel w_i - w_j, rad/s; @param n unit normal from j to i.
inline void parallel_bond_increment(const BondParams& p, const BondSection& s, const Vec3& n,
                                    const Vec3& v_rel, const Vec3& w_rel, double dt, BondLoad& load) {
  turn_into_plane(load.ft, n);
  turn_into_plane(load.mt, n);
  const double vn = v_rel.dot(n);
  const Vec3 vt = v_rel - vn * n;
  const double wn = w_rel.dot(n);
  const Vec3 wt = w_rel - wn * n;
  load.fn -= vn * p.normal_stiffness * s.area * dt;
  load.ft -= vt * (p.shear_stiffness * s.area * dt);
  load.mn -= wn * p.shear_stiffness * s.polar * dt;
  load.mt -= wt * (p.normal_stiffness * 0.5 * s.polar * dt);
}

/// Maximum normal stress in the bond section, Pa (tension positive).
inline double bond_normal_stress(const BondSection& s, const BondLoad& l) {
  return -l.fn / s.area + 2.0 * l.mt.norm() * s.radius / s.polar;
}
/// Maximum shear stress in the bond section, Pa.
inline double bond_shear_stress(const BondSection& s, const BondLoad& l) {
  return l.ft.norm() / s.area + std::abs(l.mn) * s.radius / s.polar;
}
/// Whether either stress exceeds its strength: the same test as the two stresses above, written without
/// a division or a square root (it runs for every bond in every step). sigma > sigma_max reads
/// 2 |Tt| R_B / J > sigma_max + Fn / A =: c, true when c < 0 and otherwise compared squared; tau likewise.
/// Both sides are non-negative where they are squared, so the comparison is the same but for the
/// rounding of a load within an ulp or so of its strength.
inline bool bond_breaks(const BondParams& p, const BondSection& s, const BondLoad& l) {
  const double c_n = p.critical_normal_stress + l.fn * s.inv_area;
  const double bend = 2.0 * s.arm;
  if (c_n < 0.0 || bend * bend * l.mt.squaredNorm() > c_n * c_n) return true;
  const double c_t = p.critical_shear_stress - std::abs(l.mn) * s.arm;
  return c_t < 0.0 || s.inv_area * s.inv_area * l.ft.squaredNorm() > c_t * c_t;
}
/// Elastic energy stored in the bond, J.
inline double bond_energy(const BondParams& p, const BondSection& s, const BondLoad& l) {
  return 0.5 * l.fn * l.fn / (p.normal_stiffness * s.area) + 0.5 * l.ft.squaredNorm() / (p.shear_stiffness * s.area) +
         0.5 * l.mn * l.mn / (p.shear_stiffness * s.polar) +
         0.5 * l.mt.squaredNorm() / (p.normal_stiffness * 0.5 * s.polar);
}

}  // namespace plantdem::dem
