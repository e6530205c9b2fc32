#pragma once
// Hertz-Mindlin with JKR cohesion (Johnson, Kendall & Roberts 1971; EDEM theory manual), the paper's
// soil-soil law.
//   F(a)  = -4 sqrt(pi gamma E*) a^1.5 + 4 E* a^3 / (3 R*)
//   dn(a) = a^2 / R* - sqrt(4 pi gamma a / E*)
// Convention: gamma is the surface energy per surface, work of adhesion w = 2 gamma (EDEM's manual
// quotes the pull-off as -(3/2) pi gamma R*, reading gamma as w; one reading is kept throughout). The
// minimum of F over a is at a^1.5 = (3/2) sqrt(pi gamma / E*) R*, where F = -3 pi gamma R* =
// -(3/2) pi w R*: the force-controlled pull-off. Under displacement control the contact follows the
// curve past that minimum and holds until dn(a) itself is minimal, the JKR separation distance
//   a_s^1.5 = sqrt(pi gamma / E*) R* / 2,  dn_s = a_s^2/R* - sqrt(4 pi gamma a_s / E*)  (< 0).
// A new contact forms only on touching (dn >= 0). Friction and rolling resistance use the load
// F + 2 F_c with F_c = 3 pi gamma R* (Thornton & Yin 1991), which vanishes at the force minimum.
// Damping and the tangential spring follow Hertz-Mindlin with the JKR contact radius: Sn = 2 E* a,
// St = 8 G* a.
#include <algorithm>
#include <cmath>

#include "solver/contact/hertz_mindlin.hpp"

namespace plantdem::dem {

/// Sets the JKR constants of a pair from its surface energy and E* (InteractionTable::finalize does;
/// a PairParams built by hand calls it after setting both). The cube roots and square roots of gamma
/// and E* are taken once here, so a contact pays one cube root only near separation.
inline void set_jkr_constants(PairParams& p) {
  const double gamma = p.surface_energy;
  if (!(gamma > 0.0) || !(p.e_star > 0.0)) {
    p.jkr_c = p.jkr_adhesion = p.jkr_a_sep = p.jkr_dn_sep = 0.0;
    return;
  }
  p.jkr_c = std::sqrt(4.0 * M_PI * gamma / p.e_star);
  p.jkr_adhesion = 4.0 * std::sqrt(M_PI * gamma * p.e_star);
  const double q = std::cbrt(0.25 * p.jkr_c);  // (c/4)^(1/3)
  p.jkr_a_sep = q * q;                         // a_s^1.5 = (c/4) R*
  p.jkr_dn_sep = 3.0 * q * q * q * q;          // dn_s = a_s^2/R* - c sqrt(a_s) = -3 (c/4)^(4/3) R*^(1/3)
}

/// A pair with only gamma, E* and the JKR constants set (for the closed forms below, tests, benchmarks).
inline PairParams jkr_pair(double gamma, double e_star) {
  PairParams p;
  p.e_star = e_star;
  p.surface_energy = gamma;
  set_jkr_constants(p);
  return p;
}

/// JKR contact radius at separation: a_s, m (a_s^1.5 = sqrt(pi gamma / E*) R* / 2).
inline double jkr_separation_radius(double gamma, double e_star, double r_eff) {
  const PairParams p = jkr_pair(gamma, e_star);
  const double cr = std::cbrt(r_eff);
  return p.jkr_a_sep * cr * cr;
}

/// dn(a) of the JKR law, m.
inline double jkr_overlap(double a, double gamma, double e_star, double r_eff) {
  return a * a / r_eff - std::sqrt(4.0 * M_PI * gamma * a / e_star);
}

/// JKR separation overlap dn_s = dn(a_s) (negative), m: the contact breaks when dn falls below it. The
/// same number, to the bit, as the force loop's test (jkr_normal).
inline double jkr_separation_overlap(double gamma, double e_star, double r_eff) {
  if (gamma <= 0.0) return 0.0;
  const PairParams p = jkr_pair(gamma, e_star);
  return -p.jkr_dn_sep * std::cbrt(r_eff);
}

/// Newton's method on dn(a) = a^2/R* - c sqrt(a) from a start on the stable branch a > a_s, where dn(a)
/// is increasing and convex: a step from left of the root lands right of it, and from the right the
/// steps fall monotonically onto it. Returns -1 when the start is not on the branch (dn'(a) <= 0).
/// Stopping rule: the error left after a step s is about K s^2, K = a dn''/(2 dn') (under 6 for
/// a > 1.1 a_s), so a step under 1e-9 a leaves an error near the rounding of a.
inline double jkr_newton(double dn, double c, double inv_r, double a) {
  for (int it = 0; it < 60; ++it) {
    const double sa = std::sqrt(a);
    // dn'(a) sqrt(a) = 2 a^1.5 / R* - c/2: one division per step.
    const double slope = 2.0 * a * sa * inv_r - 0.5 * c;
    if (!(slope > 0.0)) return -1.0;
    const double step = (a * a * inv_r - c * sa - dn) * sa / slope;
    a -= step;
    if (std::abs(step) <= 1e-9 * a) return a;
  }
  return a;
}

/// Inverts dn(a) on the stable branch a >= a_s. @param a_guess warm start, m (the last step's a; 0 for
/// none). @param cbrt_r the cube root of R*.
inline double jkr_radius(const PairParams& p, double dn, double r_eff, double inv_r, double cbrt_r,
                         double a_guess) {
  const double a_s = p.jkr_a_sep * cbrt_r * cbrt_r;
  return jkr_newton(dn, p.jkr_c, inv_r, std::max(a_guess, std::max(1.5 * a_s, std::sqrt(r_eff * std::max(dn, 0.0)))));
}

/// The same from gamma and E* (for tests and benchmarks).
inline double jkr_contact_radius(double dn, double gamma, double e_star, double r_eff, double a_guess) {
  const PairParams p = jkr_pair(gamma, e_star);
  return jkr_radius(p, dn, r_eff, 1.0 / r_eff, std::cbrt(r_eff), a_guess);
}

/// JKR normal force with EDEM-form damping. @param h contact history: holds the warm start and the
/// "contact holds" flag. Returns false (and clears h.active) when the pair is not in contact.
/// The separation point needs the cube root of R*; it is taken only where it matters: below touching
/// (dn < 0, the breakage test), for a new contact, or when the warm start is off the stable branch.
inline bool jkr_normal(const PairParams& p, const ContactGeometry& g, ContactHistory& h, NormalForce& out) {
  if (!h.active && g.overlap < 0.0) return false;  // forms on touching only
  double a;
  const double inv_r = 1.0 / g.r_eff;
  if (p.jkr_c <= 0.0) {
    if (g.overlap < 0.0) {
      h.active = 0;
      return false;
    }
    a = std::sqrt(g.r_eff * g.overlap);
  } else {
    a = g.overlap >= 0.0 && h.jkr_a > 0.0
            ? jkr_newton(g.overlap, p.jkr_c, inv_r, std::max(h.jkr_a, std::sqrt(g.r_eff * g.overlap)))
            : -1.0;
    if (a < 0.0) {
      const double cr = std::cbrt(g.r_eff);
      if (g.overlap < -p.jkr_dn_sep * cr) {
        h.active = 0;
        return false;
      }
      a = jkr_radius(p, g.overlap, g.r_eff, inv_r, cr, h.jkr_a);
    }
  }
  const double gamma = p.surface_energy;
  h.jkr_a = a;
  h.active = 1;
  const double hertz = (4.0 / 3.0) * p.e_star * a * a * a * inv_r;
  const double adhesion = p.jkr_adhesion * a * std::sqrt(a);
  out.elastic = hertz - adhesion;
  out.stiffness = 2.0 * p.e_star * a;
  out.damp_n = kTwoSqrtFiveSixths * p.beta * std::sqrt(out.stiffness * g.m_eff);
  out.force = out.elastic + out.damp_n * g.vn;
  out.load = std::max(out.elastic + 6.0 * M_PI * gamma * g.r_eff, 0.0);
  // Stored energy of the Hertz part at this contact radius (the surface-energy term is not elastic).
  out.energy = 0.4 * hertz * a * a * inv_r;
  out.st = 8.0 * p.g_star * a;
  return true;
}

}  // namespace plantdem::dem
