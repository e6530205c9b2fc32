#pragma once
// Hertz-Mindlin with JKR cohesion (Johnson, Kendall & Roberts 1971; EDEM theory manual), the paper's
// soil-soil law.
//   F(a)  = -4 sqrt(pi gamma E*) a^1.5 + 4 E* a^3 / (3 R*)
//   dn(a) = a^2 / R* - sqrt(4 pi gamma a / E*)
// Convention (DESIGN.md): gamma is the surface energy per surface, work of adhesion w = 2 gamma. The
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

/// JKR contact radius at separation: a_s, m.
inline double jkr_separation_radius(double gamma, double e_star, double r_eff) {
  return std::cbrt(std::pow(0.5 * std::sqrt(M_PI * gamma / e_star) * r_eff, 2.0));
}

/// dn(a) of the JKR law, m.
inline double jkr_overlap(double a, double gamma, double e_star, double r_eff) {
  return a * a / r_eff - std::sqrt(4.0 * M_PI * gamma * a / e_star);
}

/// JKR separation overlap dn_s (negative), m: the contact breaks when dn falls below it.
inline double jkr_separation_overlap(double gamma, double e_star, double r_eff) {
  if (gamma <= 0.0) return 0.0;
  return jkr_overlap(jkr_separation_radius(gamma, e_star, r_eff), gamma, e_star, r_eff);
}

/// Inverts dn(a) on the stable branch a >= a_s by Newton's method (dn(a) is convex there, so Newton
/// converges monotonically once past the root). @param a_guess warm start, m (the last step's a).
inline double jkr_contact_radius(double dn, double gamma, double e_star, double r_eff, double a_guess) {
  const double c = std::sqrt(4.0 * M_PI * gamma / e_star);
  const double a_s = jkr_separation_radius(gamma, e_star, r_eff);
  double a = std::max(a_guess, std::max(1.5 * a_s, std::sqrt(r_eff * std::max(dn, 0.0))));
  for (int it = 0; it < 60; ++it) {
    const double sa = std::sqrt(a);
    const double f = a * a / r_eff - c * sa - dn;
    const double df = 2.0 * a / r_eff - 0.5 * c / sa;
    const double step = f / df;
    double next = a - step;
    if (next < a_s) next = 0.5 * (a + a_s);  // never cross onto the unstable branch
    if (std::abs(next - a) <= 1e-14 * a) return next;
    a = next;
  }
  return a;
}

/// JKR normal force with EDEM-form damping. @param h contact history: holds the warm start and the
/// "contact holds" flag. Returns false (and clears h.active) when the pair is not in contact.
inline bool jkr_normal(const PairParams& p, const ContactGeometry& g, ContactHistory& h, NormalForce& out) {
  const double gamma = p.surface_energy;
  if (!h.active && g.overlap < 0.0) return false;  // forms on touching only
  const double dn_s = jkr_separation_overlap(gamma, p.e_star, g.r_eff);
  if (g.overlap < dn_s) {
    h.active = 0;
    return false;
  }
  const double a = gamma > 0.0 ? jkr_contact_radius(g.overlap, gamma, p.e_star, g.r_eff, h.jkr_a)
                               : std::sqrt(g.r_eff * std::max(g.overlap, 0.0));
  h.jkr_a = a;
  h.active = 1;
  const double hertz = 4.0 * p.e_star * a * a * a / (3.0 * g.r_eff);
  const double adhesion = 4.0 * std::sqrt(M_PI * gamma * p.e_star) * a * std::sqrt(a);
  out.elastic = hertz - adhesion;
  out.stiffness = 2.0 * p.e_star * a;
  out.damp_n = kTwoSqrtFiveSixths * p.beta * std::sqrt(out.stiffness * g.m_eff);
  out.force = out.elastic + out.damp_n * g.vn;
  out.load = std::max(out.elastic + 6.0 * M_PI * gamma * g.r_eff, 0.0);
  // Stored energy of the Hertz part at this contact radius (the surface-energy term is not elastic).
  out.energy = 0.4 * hertz * a * a / g.r_eff;
  out.st = 8.0 * p.g_star * a;
  return true;
}

}  // namespace plantdem::dem
