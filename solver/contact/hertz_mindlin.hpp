#pragma once
// Hertz-Mindlin (no slip) contact as documented in the EDEM theory manual, the law the paper used for
// corm and petiole contacts.
//   normal:     Fn = 4/3 E* sqrt(R*) dn^1.5                     (Hertz 1882)
//               Sn = 2 E* sqrt(R* dn)
//   damping:    Fd = -2 sqrt(5/6) beta sqrt(S m*) v_rel,  beta = ln e / sqrt(ln^2 e + pi^2)
//               (Tsuji, Tanaka & Ishida 1992 form: the damping grows as dn^1/4, so the restitution
//               does not depend on the impact speed)
//   tangential: St = 8 G* sqrt(R* dn), Ft = -St xi - damping, |Ft| <= mu_s Fn  (Mindlin 1949 no-slip
//               stiffness with a Coulomb cap; xi accumulates the tangential relative displacement)
// Pure functions: a unit test calls them without building a world.
#include <cmath>

#include "solver/contact/geometry.hpp"
#include "solver/materials.hpp"

namespace plantdem::dem {

inline constexpr double kTwoSqrtFiveSixths = 1.8257418583505538;  // 2 sqrt(5/6)

struct NormalForce {
  double force = 0.0;      ///< N, along n on body i (elastic + damping; may be negative at the end of a rebound)
  double elastic = 0.0;    ///< N, elastic (conservative) part
  double stiffness = 0.0;  ///< Sn, N/m, for the damping
  double load = 0.0;       ///< N, >= 0: the normal load that caps friction and scales rolling resistance
  double energy = 0.0;     ///< J, elastic energy stored in the normal spring
  double st = 0.0;         ///< St, N/m, tangential stiffness at this overlap
  double damp_n = 0.0;     ///< N s/m, normal damping coefficient 2 sqrt(5/6) beta sqrt(Sn m*) (<= 0)
  /// Tangential damping coefficient 2 sqrt(5/6) beta sqrt(St m*), N s/m: St / Sn = 4 G* / E* for every
  /// law here (Sn = 2 E* a, St = 8 G* a), so it is the normal one times a constant of the pair.
  double damp_t(const PairParams& p) const { return damp_n * p.st_sn_sqrt; }
};

/// Hertz normal force with EDEM damping; valid for g.overlap > 0.
inline NormalForce hertz_mindlin_normal(const PairParams& p, const ContactGeometry& g) {
  NormalForce out;
  const double srd = std::sqrt(g.r_eff * g.overlap);  // sqrt(R* dn) = Hertz contact radius a
  out.stiffness = 2.0 * p.e_star * srd;
  out.elastic = (2.0 / 3.0) * out.stiffness * g.overlap;  // = 4/3 E* sqrt(R*) dn^1.5
  out.damp_n = kTwoSqrtFiveSixths * p.beta * std::sqrt(out.stiffness * g.m_eff);
  out.force = out.elastic + out.damp_n * g.vn;  // beta <= 0 and vn < 0 on approach: damping resists approach
  out.load = out.elastic;
  out.energy = 0.4 * out.elastic * g.overlap;  // integral of Fn d(dn) = 8/15 E* sqrt(R*) dn^2.5
  out.st = 8.0 * p.g_star * srd;
  return out;
}

/// Mindlin tangential spring with EDEM damping and a Coulomb cap, updating the spring displacement.
/// @param st     tangential stiffness, N/m
/// @param damp_t tangential damping coefficient 2 sqrt(5/6) beta sqrt(St m*), N s/m (<= 0)
/// @param vt     tangential relative velocity at the contact point, m/s (in the tangent plane)
/// @param load   normal load capping the friction, N (>= 0)
/// @param xi     in: spring displacement of the last step (already in the current tangent plane), m;
///               out: the updated displacement (shortened while sliding so |St xi| stays on the cap)
/// @return tangential force on body i, N
inline Vec3 mindlin_tangential_damped(const PairParams& p, double st, double damp_t, const Vec3& vt,
                                      double load, double dt, Vec3& xi) {
  xi += vt * dt;
  const Vec3 damping = damp_t * vt;
  Vec3 f = -st * xi + damping;
  const double cap = p.mu_s * load;
  const double f2 = f.squaredNorm();
  if (f2 > cap * cap) {
    // Sliding: scale the total force onto the Coulomb cap and keep the spring consistent with it, so
    // that reversing the slip direction starts from the cap (no stored spring beyond it).
    f *= cap / std::sqrt(f2);
    xi = st > 0.0 ? Vec3((damping - f) / st) : Vec3::Zero();
  }
  return f;
}

/// The same with the damping coefficient computed from St and m*, kg.
inline Vec3 mindlin_tangential(const PairParams& p, double st, double m_eff, const Vec3& vt, double load,
                               double dt, Vec3& xi) {
  return mindlin_tangential_damped(p, st, kTwoSqrtFiveSixths * p.beta * std::sqrt(st * m_eff), vt, load, dt, xi);
}

}  // namespace plantdem::dem
