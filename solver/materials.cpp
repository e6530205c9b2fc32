// Material validation and the derived pair constants.
#include "solver/materials.hpp"

#include <cmath>
#include <limits>

#include "solver/contact/jkr.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::dem {

using support::num;

double damping_beta(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double l = std::log(restitution);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

double effective_modulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

double effective_shear_modulus(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

void validate_material(const Material& m, const std::string& where) {
  if (m.name.empty()) throw InputError(where + ".name", "empty material name", "give every material a unique name");
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
    throw InputError(where + ".youngs_modulus", "is " + num(m.youngs_modulus) + " Pa; allowed range (0, inf)",
                     "give a positive Young's modulus in Pa");
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio <= 0.5))
    throw InputError(where + ".poisson_ratio", "is " + num(m.poisson_ratio) + "; allowed range (-1, 0.5]",
                     "give a Poisson's ratio of a stable isotropic solid");
  if (!(m.density > 0.0) || !std::isfinite(m.density))
    throw InputError(where + ".density", "is " + num(m.density) + " kg/m^3; allowed range (0, inf)",
                     "give a positive density in kg/m^3");
}

void validate_interaction(const InteractionParams& p, const std::string& where) {
  if (!(p.restitution > 0.0 && p.restitution <= 1.0))
    throw InputError(where + ".restitution", "is " + num(p.restitution) + "; allowed range (0, 1]",
                     "give a coefficient of restitution in (0, 1]");
  if (!(p.static_friction >= 0.0) || !std::isfinite(p.static_friction))
    throw InputError(where + ".static_friction", "is " + num(p.static_friction) + "; allowed range [0, inf)", "");
  if (!(p.rolling_friction >= 0.0) || !std::isfinite(p.rolling_friction))
    throw InputError(where + ".rolling_friction", "is " + num(p.rolling_friction) + "; allowed range [0, inf)", "");
  if (!(p.surface_energy >= 0.0) || !std::isfinite(p.surface_energy))
    throw InputError(where + ".surface_energy", "is " + num(p.surface_energy) + " J/m^2; allowed range [0, inf)", "");
  if (p.law == ContactLaw::hertz_mindlin_jkr && p.surface_energy <= 0.0)
    throw InputError(where + ".surface_energy", "is 0 with law hertz_mindlin_jkr; allowed range (0, inf) J/m^2",
                     "give the surface energy or use law = \"hertz_mindlin\"");
  if (p.bond) {
    const BondParams& b = *p.bond;
    auto positive = [&](double v, const char* field, const char* unit) {
      if (!(v > 0.0) || !std::isfinite(v))
        throw InputError(where + ".bond." + field, "is " + num(v) + " " + unit + "; allowed range (0, inf)", "");
    };
    positive(b.normal_stiffness, "normal_stiffness", "N/m^3");
    positive(b.shear_stiffness, "shear_stiffness", "N/m^3");
    positive(b.critical_normal_stress, "critical_normal_stress", "Pa");
    positive(b.critical_shear_stress, "critical_shear_stress", "Pa");
    if (b.radius) positive(*b.radius, "radius", "m");
  }
}

int InteractionTable::add_material(const Material& m) {
  materials_.push_back(m);
  n_ = static_cast<int>(materials_.size());
  set_.assign(static_cast<size_t>(n_ * n_), std::nullopt);
  return n_ - 1;
}

int InteractionTable::material_id(const std::string& name) const {
  for (int i = 0; i < n_; ++i)
    if (materials_[i].name == name) return i;
  return -1;
}

void InteractionTable::set(int a, int b, const InteractionParams& p) {
  set_[a * n_ + b] = p;
  set_[b * n_ + a] = p;
}

const InteractionParams& InteractionTable::interaction(int a, int b) const {
  const auto& s = set_[a * n_ + b];
  return s ? *s : default_;
}

void InteractionTable::finalize() {
  pairs_.assign(static_cast<size_t>(n_ * n_), PairParams{});
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      const InteractionParams& ip = interaction(a, b);
      PairParams& pp = pairs_[a * n_ + b];
      pp.law = ip.law;
      pp.e_star = effective_modulus(materials_[a], materials_[b]);
      pp.g_star = effective_shear_modulus(materials_[a], materials_[b]);
      pp.beta = damping_beta(ip.restitution);
      pp.st_sn_sqrt = std::sqrt(4.0 * pp.g_star / pp.e_star);
      pp.mu_s = ip.static_friction;
      pp.mu_r = ip.rolling_friction;
      pp.surface_energy = ip.law == ContactLaw::hertz_mindlin_jkr ? ip.surface_energy : 0.0;
      set_jkr_constants(pp);
      pp.bondable = ip.bond.has_value();
      if (ip.bond) pp.bond = *ip.bond;
    }
}

double InteractionTable::max_jkr_reach(double r_max) const {
  double reach = 0.0;
  for (const PairParams& p : pairs_)
    if (p.law == ContactLaw::hertz_mindlin_jkr && p.surface_energy > 0.0)
      // dn_s grows in magnitude with R*; R* <= r_max for a wall contact, r_max/2 for two spheres.
      reach = std::max(reach, p.jkr_dn_sep * std::cbrt(r_max));  // -dn_s (the table set the constants)
  return reach;
}

}  // namespace plantdem::dem
