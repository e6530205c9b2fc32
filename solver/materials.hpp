#pragma once
// Materials and the pairwise interaction table (paper Tables 1 and 2).
//
// Rationale: contact parameters belong to a *pair* of materials (restitution, friction and rolling
// friction of corm-on-soil differ from soil-on-soil), so the table is square and symmetric. The per-pair
// derived constants the force loop needs (E*, G*, the damping ratio beta, friction limits) are computed
// once here, so the inner loop never evaluates a logarithm. Validation of every field happens in
// `validate_*`, once where the input is read, with an InputError naming the field and the allowed range.
#include <optional>
#include <string>
#include <vector>

#include "solver/contact/law_table.hpp"
#include "solver/model.hpp"

namespace plantdem::dem {

/// Parallel-bond parameters of a material pair (Hertz-Mindlin with bonding; paper eqs 5-8).
struct BondParams {
  double normal_stiffness = 0.0;        ///< S_n, N/m^3 (stress per unit normal displacement)
  double shear_stiffness = 0.0;         ///< S_t, N/m^3
  double critical_normal_stress = 0.0;  ///< sigma_max, Pa
  double critical_shear_stress = 0.0;   ///< tau_max, Pa
  /// R_B, m; when unset the bond radius is the smaller contact radius of the two particles.
  std::optional<double> radius;
};

/// Contact parameters of a material pair (paper Table 2) plus the contact law that acts between them.
struct InteractionParams {
  ContactLaw law = ContactLaw::hertz_mindlin;
  double restitution = 0.5;       ///< e, non-dimensional, in (0, 1]
  double static_friction = 0.5;   ///< mu_s, non-dimensional, >= 0
  double rolling_friction = 0.0;  ///< mu_r, non-dimensional, >= 0 (constant directional torque)
  /// gamma, J/m^2, for ContactLaw::hertz_mindlin_jkr: the surface energy *per surface* of the JKR law
  /// F = -4 sqrt(pi gamma E*) a^1.5 + 4 E* a^3 / (3 R*); the work of adhesion is w = 2 gamma and the
  /// force-controlled pull-off is 3 pi gamma R* = (3/2) pi w R*. (EDEM's manual writes the pull-off as
  /// (3/2) pi gamma R*, i.e. it calls w what we call 2 gamma: halve EDEM's number to keep its pull-off.)
  double surface_energy = 0.0;
  std::optional<BondParams> bond;  ///< parallel bonds may form between this pair when set
};

/// Constants of one material pair as the force loop uses them.
struct PairParams {
  ContactLaw law = ContactLaw::hertz_mindlin;
  double e_star = 0.0;         ///< E*, Pa: 1/E* = (1-v1^2)/E1 + (1-v2^2)/E2
  double g_star = 0.0;         ///< G*, Pa: 1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2
  double beta = 0.0;           ///< ln e / sqrt(ln^2 e + pi^2), non-dimensional, <= 0
  double st_sn_sqrt = 0.0;     ///< sqrt(St / Sn) = sqrt(4 G* / E*), non-dimensional: tangential damping
                               ///< from the normal one without a second square root
  double mu_s = 0.0;           ///< static friction, non-dimensional
  double mu_r = 0.0;           ///< rolling friction, non-dimensional
  double surface_energy = 0.0; ///< gamma, J/m^2 (JKR only)
  // JKR constants from gamma and E* (set_jkr_constants in solver/contact/jkr.hpp; 0 without cohesion).
  double jkr_c = 0.0;          ///< sqrt(4 pi gamma / E*), m^0.5: dn(a) = a^2 / R* - jkr_c sqrt(a)
  double jkr_adhesion = 0.0;   ///< 4 sqrt(pi gamma E*), N/m^1.5: the adhesive force is jkr_adhesion a^1.5
  double jkr_a_sep = 0.0;      ///< (jkr_c / 4)^(2/3), m^(1/3): separation radius a_s = jkr_a_sep R*^(2/3)
  double jkr_dn_sep = 0.0;     ///< 3 (jkr_c / 4)^(4/3), m^(2/3): separation overlap dn_s = -jkr_dn_sep R*^(1/3)
  bool bondable = false;
  BondParams bond;
};

/// beta = ln e / sqrt(ln^2 e + pi^2) (EDEM theory manual, Hertz-Mindlin damping); 0 for e = 1.
double damping_beta(double restitution);

/// E* of two materials, Pa. Walls use their own Material (e.g. steel).
double effective_modulus(const Material& a, const Material& b);
/// G* of two materials, Pa: 1/G* = 2(2-v1)(1+v1)/E1 + 2(2-v2)(1+v2)/E2.
double effective_shear_modulus(const Material& a, const Material& b);

/// Throws InputError("<where>.<field>", ...) for a modulus <= 0, Poisson's ratio outside (-1, 0.5] or a
/// density <= 0.
void validate_material(const Material& m, const std::string& where);
/// Throws InputError for restitution outside (0, 1], negative friction, negative surface energy or bond
/// parameters <= 0.
void validate_interaction(const InteractionParams& p, const std::string& where);

/// The square table of PairParams over materials; unset pairs fall back to `default_interaction`.
class InteractionTable {
 public:
  int add_material(const Material& m);  ///< returns the material id
  int material_id(const std::string& name) const;  ///< -1 when unknown
  const Material& material(int id) const { return materials_[id]; }
  int material_count() const { return static_cast<int>(materials_.size()); }
  void set(int a, int b, const InteractionParams& p);
  void set_default(const InteractionParams& p) { default_ = p; }
  /// Builds the derived pair constants; call after the last set().
  void finalize();
  const PairParams& pair(int a, int b) const { return pairs_[a * n_ + b]; }
  const InteractionParams& interaction(int a, int b) const;
  /// Largest JKR separation distance over all pairs for spheres of radius up to r_max, m (>= 0):
  /// the neighbour search must look this far beyond touching.
  double max_jkr_reach(double r_max) const;

 private:
  std::vector<Material> materials_;
  std::vector<std::optional<InteractionParams>> set_;
  InteractionParams default_;
  std::vector<PairParams> pairs_;
  int n_ = 0;
};

}  // namespace plantdem::dem
