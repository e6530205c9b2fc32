#pragma once
// Stable time steps: the Rayleigh step of the contacts and the critical step of the parallel bonds.
//
// Rayleigh step (EDEM theory manual; Li, Xu & Thornton 2005): the time a Rayleigh surface wave needs to
// cross a sphere, T_R = pi R sqrt(rho / G) / (0.1631 v + 0.8766), G = E / (2 (1 + v)). The paper ran at
// 4.6 % of T_R of the smallest particle.
//
// Bond step. Rationale.
// - A parallel bond (solver/contact/parallel_bond.hpp) is six linear springs between two rigid bodies:
//   normal k_n = S_n A and two tangential k_t = S_t A on the relative velocity at the contact point c,
//   twist S_t J and two bending S_n J / 2 on the relative angular velocity. Its stiffness matrix is
//   K = G^T diag(k) G, G the 6 x 12 map from the two bodies' (v, w) to the six spring rates; a row of
//   a translational spring along e is (e, (c - X_a) x e, -e, -(c - X_b) x e), of a rotational one
//   (0, e, 0, -e). The bodies are what moves: a free sphere with m and 2/5 m r^2 about its centre, a
//   clump member with the clump's mass and inertia tensor about the clump's centre of mass (so a small
//   sphere of a heavy corm counts as heavy, and a lever arm from the corm's centre counts), a
//   prescribed particle as immovable.
// - Per bond and end e, mu_e = lambda_max(diag(sqrt k) G_e M_e^-1 G_e^T diag(sqrt k)): the bond's
//   stiffest mode with the other end held. With |u + v|^2 <= (1 + t)|u|^2 + (1 + 1/t)|v|^2 and
//   t = sqrt(mu_b / mu_a), a bond adds at most mu_a + sqrt(mu_a mu_b) to the Rayleigh quotient of
//   end a per unit of its mass-weighted motion, so the network's omega_max^2 is at most the largest
//   sum of these over the bonds of one body. The bound is exact for a body bonded to a fixed one and
//   for the shortest axial wave of a uniform chain (4 k / m); for two equal touching spheres it gives
//   7.93 k_t / m against the exact 7 k_t / m (shear with equal rotations), a step 6 % short. The uneven
//   split matters at a hub: a corm bonded to hundreds of light pseudostem spheres gets
//   mu_corm + sqrt(mu_corm mu_sphere) from each, not the light sphere's mu (which an even split,
//   lambda_bond on both ends, would give it hundreds of times).
// - The bound is cheap and safe but loose in a bundle (a petiole's spheres, each bonded to several
//   neighbours, rarely all push the same way), so the step is set by the network itself: a power
//   iteration on M^-1 K (K the bonds' 12 x 12 blocks assembled over the bodies, M the bodies' masses and
//   inertias) whose generalized Rayleigh quotient x^T K x / x^T M x rises to omega_max^2 from below.
//   The estimate is raised by kNetworkMargin (1 %) and capped by the bound, which it cannot exceed; on
//   one bond to a fixed body both coincide. The iteration stops when the quotient changes by less than
//   1e-6 relative or after kNetworkIterations; a start vector from a fixed seed keeps it deterministic.
// - Velocity Verlet is stable for omega dt < 2: the critical bond step is 2 / omega_max. A chosen step
//   takes kBondStepFraction = 0.8 of it (WorldSettings::bond_step_fraction), the safety coefficient
//   YADE's GlobalStiffnessTimeStepper uses: omega_max dt = 1.6, ~4 steps per period of the stiffest
//   mode. That mode is the local rattle of one bonded sphere on its neighbours, whose frequency Verlet
//   shifts by ~(omega dt)^2 / 24 ~ 11 %; the bending and pulling a run measures have frequencies far
//   lower (bench/README.md compares the quick pull's curves at 0.5 and 0.8). The margin to 2 covers
//   the estimate's 1 % and the contacts' own stiffness (the Rayleigh fraction keeps their omega dt
//   near 0.1-0.3; sqrt(1.6^2 + 0.3^2) = 1.63). A set step above the critical one is refused unless forced.
#include <cmath>
#include <vector>

#include "solver/contact/parallel_bond.hpp"
#include "solver/vec.hpp"

namespace plantdem::dem {

inline constexpr double kDefaultRayleighFraction = 0.046;
/// Default fraction of the critical bond step a chosen step takes (omega_max dt = 1.6).
inline constexpr double kBondStepFraction = 0.8;
/// Relative margin on the power-iteration estimate of the network's omega_max^2.
inline constexpr double kNetworkMargin = 0.01;
/// Most power iterations of the network estimate.
inline constexpr int kNetworkIterations = 400;

/// @param radius m, @param density kg/m^3, @param youngs Pa, @param poisson non-dimensional. @return s
inline double rayleigh_time_step(double radius, double density, double youngs, double poisson) {
  const double g = youngs / (2.0 * (1.0 + poisson));
  return M_PI * radius * std::sqrt(density / g) / (0.1631 * poisson + 0.8766);
}

/// The rigid body a bond end moves: inverse mass and inverse inertia in space (zero: immovable) about
/// its centre of mass.
struct BondEnd {
  double inv_mass = 0.0;                ///< 1/kg
  Mat3 inv_inertia = Mat3::Zero();      ///< 1/(kg m^2), space frame
  Vec3 center = Vec3::Zero();           ///< m, centre of mass (a free sphere's centre)
};

/// Largest omega^2 of one bond with its other end held, 1/s^2 (mu_e above). @param n unit normal
/// (either sign), @param contact m, the bond's contact point (where the relative velocity is taken).
double bond_end_omega_squared(const BondParams& p, const BondSection& s, const Vec3& n, const Vec3& contact,
                              const BondEnd& e);

/// One bond between two bodies of the network (node index, -1 for an immovable end): six spring rates
/// rate_r = d_r . v_a + a_r . w_a - d_r . v_b - b_r . w_b with stiffness k_r (bond_end_omega_squared).
struct BondLink {
  int a = -1, b = -1;
  Vec3 lin[6];     ///< translational direction of rate r (zero for the rotational springs)
  Vec3 ang_a[6];   ///< angular row of end a
  Vec3 ang_b[6];   ///< angular row of end b
  double k[6] = {0, 0, 0, 0, 0, 0};
};

/// The link of a bond with normal n and contact point `contact` between bodies centred at ca and cb.
BondLink bond_link(const BondParams& p, const BondSection& s, const Vec3& n, const Vec3& contact, int a,
                   const Vec3& ca, int b, const Vec3& cb);

/// Estimated largest omega^2 of a bond network, 1/s^2: power iteration on M^-1 K over the moving bodies
/// `nodes` (their inverse mass and inverse inertia), from below; see the rationale at the top.
double network_omega_squared(const std::vector<BondLink>& links, const std::vector<BondEnd>& nodes);

/// Velocity Verlet's critical step for a largest angular frequency^2 omega2, s (infinite for 0).
inline double verlet_critical_step(double omega2) { return omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : 1e300; }

}  // namespace plantdem::dem
