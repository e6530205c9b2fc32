#pragma once
// The virtual three-point bending test of a petiole segment (paper 2.1.2, eqs 2-3), and the calibration
// of the petiole bond stiffness against it.
//
// The paper cut main petioles 5-10 cm above the soil, laid them on two supports and loaded the midpoint
// at 60 mm/min, then took E = F L^3 / (48 S I) from the elastic part of the load-deflection curve. Here
// the same test runs in the bundled solver on a straight segment built by the plant's own bundle
// generator (petiole_bundle.hpp) and bond formation (bonds.hpp), with the plant's petiole material,
// moisture contact radius (eq 17), bond stiffness per area and critical stresses.
//
// Rationale.
// - Rig. Two supports and a loading nose are steel boxes (solver/geometry.hpp), 1 mm wide along the
//   segment and wider than the petiole across it; supports are static, the nose moves down at a constant
//   speed. Each support is placed so that it just touches the sphere that reaches lowest over it, the
//   nose so that it just touches the highest sphere at midspan: no seating gap, no impact. The supports
//   are frictionless rollers by default, as eq 3's simply supported beam assumes: with friction they
//   hold back the bottom fibres, which stretch and slide outwards as the segment bends, and add a
//   moment ~ mu (F/2) r_out that stiffens a short span by ~3 mu r_out / L (tens of % at 40 mm).
// - Span. The paper prints no support span. Its specimens were the 5-10 cm piece of the petiole, 50 mm
//   long, so the default segment is 50 mm and the default span 40 mm (5 mm overhang at each support):
//   an assumption, stated in the report and docs/bend.md.
// - Deflection S is the bending deflection of the midpoint as eq 3 means it: the mean height of the
//   particles of the mid ring relative to the mean of the rings over the supports (interpolated along
//   the axis), both measured from the start. Rigid motion of the specimen and the Hertz indentation
//   under the nose and the supports are not deflection and cancel out.
// - Rate. 60 mm/min would need ~10^8 steps. The bonds (eqs 5-8) are rate-independent springs and the
//   only rate-dependent forces are contact damping and inertia, so any loading slow enough for inertia
//   to be negligible gives the 60 mm/min curve. The nose speed is chosen so that the loading lasts
//   `loading_periods` (default 40) first bending periods of the span, T1 = 2 pi / omega1,
//   omega1 = (pi / L)^2 sqrt(EI / mu) (simply supported beam, EI from the bonds, mu the real mass per
//   length): the dynamic overshoot of a ramp-loaded oscillator is ~ 1 / (omega1 t_load) = 0.4 %. A
//   mass-proportional damping (10 % of critical in the first mode) removes the ringing left by the start,
//   and the first `settle_periods` (8) periods are left out of the fit (the transient has decayed to
//   exp(-2 pi 0.1 8) = 0.7 %). The damping's drag on the segment sinking into the supports is a nearly
//   constant force (a few % of the load, the difference between nose and support forces) that shifts
//   the curve and leaves its slope. Checked: 4 times slower loading changes E by < 1 %, and the kinetic
//   energy is reported against the elastic energy over the fitted window and at the end.
// - Gravity is off: the segment's weight (~0.2 N) is below 1 % of the test load and would need a
//   settling phase first.
// - Modulus. The curve goes through analysis/modulus (the same fit as `plantdem modulus`), with I of the
//   real hollow section (eq 2), so the virtual E is the paper's apparent modulus: bending and shear of the
//   short span together, as on the bench.
// - Calibration. The segment's stiffness is to first order linear in the bond stiffness when S_t / S_n
//   is held (all bonds scale together; unbonded touching pairs do not occur in a bundle whose contact
//   radius exceeds the ring pitch; only the Hertz contacts under nose and supports do not scale), so
//   E(S_n) ~ c S_n: a first step S_n <- S_n E_target / E, then secant steps on the measured E, converges
//   in 2-3 tests.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "builder/recipe.hpp"
#include "solver/model.hpp"

namespace plantdem::builder {

/// What the test needs from a plant: the specimen's geometry and the petiole's parameters.
struct BendSetup {
  std::string source;              ///< recipe or model file the setup came from (for messages)
  std::string petiole_name;        ///< organ name of the petiole the segment is cut from
  double diameter = 0.0;           ///< m, outer diameter d at 5-10 cm above the soil (the paper's cut)
  double wall = 0.0;               ///< m, wall thickness h
  double particle_radius = 0.0;    ///< m
  double contact_radius_factor = 1.0;  ///< R_B / R from the petiole moisture (eq 17)
  Material petiole;                ///< petiole material (density is the bulk density of the organ)
  Material steel;                  ///< supports and nose
  Interaction petiole_petiole;     ///< Table 2
  Interaction petiole_steel;       ///< Table 2
  BondKind bond;                   ///< the petiole_petiole bond (X1, X2)
  double target_modulus = 0.0;     ///< Pa, what the test should give (default: the petiole material's E)
  std::string target_source;       ///< where target_modulus came from
  std::uint64_t seed = 1;          ///< ring phases of the segment
};

/// The petiole `petiole` (empty: the first) of a recipe. Diameter: its 5-10 cm band; every length
/// times the recipe's scale. Throws InputError for an unknown petiole name.
BendSetup bend_setup_from_recipe(const PlantRecipe& recipe, const std::string& petiole = "");

/// The same from a built plant model: bond kind, material and interactions from the model's arrays,
/// particle and contact radius from the petiole's particles, diameter and wall from the recipe recorded
/// in the provenance, the target from a calibrated build's `target_modulus_pa` parameter if present.
BendSetup bend_setup_from_model(const Model& model, const std::string& source, const std::string& petiole = "");

/// The specimen: a straight segment along x, centred at the origin, with an odd number of rings so one
/// ring sits at midspan.
struct PetioleSegment {
  std::vector<PlantParticle> particles;  ///< material 0, organ 0, density corrected (eqs 9-11)
  std::vector<Bond> bonds;               ///< kind 0 (the setup's bond)
  std::vector<int> ring;                 ///< ring index per particle, 0 at x = -length / 2
  int rings = 0;
  double pitch = 0.0;                    ///< m, ring spacing along x
  double length = 0.0;                   ///< m, from the first to the last ring centre
  double volume = 0.0;                   ///< m^3, of the real tube over `length`
  double particle_density = 0.0;         ///< kg/m^3
};

/// Builds a segment of (at most) `length` m with the plant's bundle generator and bond formation.
/// Throws StageError when the bundle does not hang together by its bonds.
PetioleSegment make_petiole_segment(const BendSetup& setup, double length);

/// Bending stiffness EI (N m^2) of a bundle along x for a load along z, from its bonds: for each plane
/// x = const between two rings, the bonds crossing it act as springs in parallel; a bond of direction n,
/// x-extent dx, area A and bond second moment I_b = pi R_B^4 / 4 adds k_xx dx (z_b - z_0)^2 + S_n I_b dx
/// with k_xx = A (S_n n_x^2 + S_t (1 - n_x^2)) and z_0 the neutral axis of the plane. Planes in series:
/// the harmonic mean over the planes between the rings `first_ring` and `last_ring`.
double bundle_bending_stiffness(const PetioleSegment& seg, const BondKind& bond, int first_ring, int last_ring);

struct BendOptions {
  double span = 0.040;             ///< m, support distance L (assumption: the paper prints none)
  double segment_length = 0.050;   ///< m, the paper's 5-10 cm specimen
  double rig_speed = 0.001;        ///< m/s, the paper's 60 mm/min
  double max_deflection = 0.0;     ///< m, test ends at this midspan deflection (0: span / 500)
  double loading_periods = 40.0;   ///< loading time in first bending periods (quasi-static rate)
  double damping_ratio = 0.1;      ///< of critical, first mode (mass-proportional)
  double settle_periods = 8.0;     ///< first periods of the loading left out of the fit (start-up)
  int samples = 400;               ///< samples over the planned loading time
  /// Friction coefficient between the petiole and the supports (0: rollers, the simply supported beam of
  /// eq 3). With the Table 2 value (0.61) the supports hold the stretching bottom fibres back and the
  /// segment appears up to ~3 mu r_out / L stiffer.
  double support_friction = 0.0;
};

struct BendSample {
  double time = 0.0;               ///< s
  double nose_travel = 0.0;        ///< m, nose displacement
  double deflection = 0.0;         ///< m, midspan bending deflection S
  double force = 0.0;              ///< N, load on the nose
  double support_force = 0.0;      ///< N, sum of the support reactions
  double kinetic = 0.0;            ///< J
  double elastic = 0.0;            ///< J, bonds and contacts
  int broken_bonds = 0;
};

struct BendResult {
  double modulus = 0.0;            ///< Pa, E = F L^3 / (48 S I) from the elastic part
  double slope = 0.0;              ///< N/m, F/S of the fitted window
  double r_squared = 0.0;
  std::size_t fit_first = 0, fit_last = 0;  ///< indices into `curve` of the fitted window
  double second_moment = 0.0;      ///< m^4, I of the real hollow section (eq 2)
  double span = 0.0, segment_length = 0.0;  ///< m
  int particles = 0, bonds = 0, broken_bonds = 0;
  double bond_bending_stiffness = 0.0;  ///< N m^2, EI from the bonds (bundle_bending_stiffness)
  double first_period = 0.0;       ///< s, T1 of the span
  double rig_speed = 0.0;          ///< m/s, the bench's speed
  double simulated_speed = 0.0;    ///< m/s, the nose speed simulated
  double loading_time = 0.0;       ///< s, simulated
  double time_step = 0.0;          ///< s
  long steps = 0;
  double kinetic_to_elastic_max = 0.0;  ///< max of E_kin / E_elastic over the fitted window
  double kinetic_to_elastic_end = 0.0;  ///< E_kin / E_elastic at the end of the loading
  double peak_force = 0.0;         ///< N
  double max_deflection = 0.0;     ///< m
  double damping = 0.0;            ///< 1/s, global damping used
  std::vector<BendSample> curve;
  std::vector<std::size_t> fit_samples;  ///< indices into `curve` the fit saw (settled, deflection rising)
};

/// Runs the test on `seg` (built from `setup`). Throws InputError for a span longer than the segment or
/// a non-positive speed, StageError when the run blows up or does not reach the deflection.
BendResult run_bend_test(const BendSetup& setup, const PetioleSegment& seg, const BendOptions& options);

struct CalibrationStep {
  double normal_stiffness = 0.0;   ///< N/m^3
  double shear_stiffness = 0.0;    ///< N/m^3
  double modulus = 0.0;            ///< Pa, measured by the test
};

struct BondCalibration {
  BondKind bond;                   ///< the chosen petiole_petiole bond
  double target_modulus = 0.0;     ///< Pa
  double tolerance = 0.0;          ///< relative
  std::vector<CalibrationStep> steps;
  BendResult final_test;           ///< the test with the chosen bond
};

/// Chooses S_n (and S_t = S_n times the setup's S_t / S_n) so the test gives `target` within
/// `tolerance` (relative). Throws InputError for a non-positive target, StageError when 8 tests do not
/// get there.
BondCalibration calibrate_bond_stiffness(const BendSetup& setup, double target, const BendOptions& options,
                                         double tolerance = 0.01);

}  // namespace plantdem::builder
