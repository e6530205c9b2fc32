#include "solver/model_check.hpp"

#include <cmath>

#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem {

namespace {

class Checker {
 public:
  explicit Checker(const std::string& where) : where_(where) {}

  void fail(const std::string& field, const std::string& problem) const {
    throw InputError(where_, field + ": " + problem, "rebuild the model with plantdem (mesh-to-model or build)");
  }
  void finite(const std::string& field, double v) const {
    if (!std::isfinite(v)) fail(field, "is " + support::num(v) + ", not a finite number");
  }
  void positive(const std::string& field, double v) const {
    finite(field, v);
    if (!(v > 0.0)) fail(field, "is " + support::num(v) + ", must be positive");
  }
  void non_negative(const std::string& field, double v) const {
    finite(field, v);
    if (v < 0.0) fail(field, "is " + support::num(v) + ", must not be negative");
  }
  /// Finite and inside the interval from `lo` (open: excluded) to `hi` (closed: included), as the
  /// message writes it: "(lo, hi]".
  void within(const std::string& field, double v, double lo, double hi) const {
    finite(field, v);
    if (!(v > lo && v <= hi))
      fail(field, "is " + support::num(v) + ", outside (" + support::num(lo) + ", " + support::num(hi) + "]");
  }
  void vector(const std::string& field, const Eigen::Vector3d& v) const {
    if (!v.allFinite()) fail(field, "holds a number that is not finite");
  }
  void index(const std::string& field, int i, std::size_t n, bool may_be_none) const {
    if (may_be_none && i == -1) return;
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      fail(field, "is " + std::to_string(i) + ", outside 0.." + std::to_string(static_cast<long>(n) - 1));
  }

 private:
  const std::string& where_;
};

std::string row(const char* table, std::size_t i, const char* field) {
  return std::string(table) + " row " + std::to_string(i) + ": " + field;
}

void check_materials_and_templates(const Model& m, const Checker& c) {
  for (const auto& mat : m.materials) {
    const std::string f = "/materials/" + mat.name + "/";
    c.positive(f + "density_kg_m3", mat.density);
    c.positive(f + "youngs_modulus_pa", mat.youngs_modulus);
    c.within(f + "poisson_ratio", mat.poisson_ratio, -1.0, 0.5);
  }
  for (const auto& t : m.templates) {
    const std::string f = "/templates/" + t.name + "/";
    c.positive(f + "volume_m3", t.volume);
    c.positive(f + "mass_kg", t.mass);
    c.positive(f + "sphere_density_kg_m3", t.sphere_density);
    c.positive(f + "sphere_volume_sum_m3", t.sphere_volume_sum);
    if (!t.inertia.allFinite()) c.fail(f + "inertia_kg_m2", "holds a number that is not finite");
    for (std::size_t i = 0; i < t.spheres.size(); ++i) {
      c.vector(f + row("spheres_xyzr_m", i, "centre"), t.spheres[i].center);
      c.positive(f + row("spheres_xyzr_m", i, "radius"), t.spheres[i].radius);
    }
  }
}

void check_plant(const Model& m, const Checker& c) {
  const PlantData& p = m.plant;
  for (std::size_t i = 0; i < p.interactions.size(); ++i) {
    const auto& q = p.interactions[i];
    c.within(row("/plant/interactions", i, "restitution"), q.restitution, 0.0, 1.0);
    c.non_negative(row("/plant/interactions", i, "static_friction"), q.static_friction);
    c.non_negative(row("/plant/interactions", i, "rolling_friction"), q.rolling_friction);
  }
  for (std::size_t i = 0; i < p.organs.size(); ++i) {
    c.non_negative(row("/plant/organs", i, "volume"), p.organs[i].volume);
    c.non_negative(row("/plant/organs", i, "mass"), p.organs[i].mass);
    c.non_negative(row("/plant/organs", i, "moisture"), p.organs[i].moisture);
  }
  for (std::size_t i = 0; i < p.clumps.size(); ++i) {
    const auto& k = p.clumps[i];
    c.vector(row("/plant/clumps", i, "position"), k.position);
    if (!k.orientation.coeffs().allFinite() || std::abs(k.orientation.norm() - 1.0) > 1e-6)
      c.fail(row("/plant/clumps", i, "orientation"), "is not a unit quaternion");
  }
  for (std::size_t i = 0; i < p.particles.size(); ++i) {
    const auto& q = p.particles[i];
    c.vector(row("/plant/particles", i, "position"), q.position);
    c.positive(row("/plant/particles", i, "radius"), q.radius);
    c.positive(row("/plant/particles", i, "contact_radius"), q.contact_radius);
    c.positive(row("/plant/particles", i, "density"), q.density);
    c.index(row("/plant/particles", i, "material"), q.material, m.materials.size(), false);
    c.index(row("/plant/particles", i, "organ"), q.organ, p.organs.size(), false);
    c.index(row("/plant/particles", i, "clump"), q.clump, p.clumps.size(), true);
  }
  for (const auto& k : p.bond_kinds) {
    const std::string f = "/plant/bond_kinds/" + k.name + "/";
    c.non_negative(f + "normal_stiffness", k.normal_stiffness);
    c.non_negative(f + "shear_stiffness", k.shear_stiffness);
    c.non_negative(f + "normal_strength", k.normal_strength);
    c.non_negative(f + "shear_strength", k.shear_strength);
  }
  for (std::size_t i = 0; i < p.bonds.size(); ++i) {
    const auto& b = p.bonds[i];
    c.index(row("/plant/bonds", i, "i"), b.i, p.particles.size(), false);
    c.index(row("/plant/bonds", i, "j"), b.j, p.particles.size(), false);
    if (b.i == b.j) c.fail(row("/plant/bonds", i, "pair"), "bonds particle " + std::to_string(b.i) + " to itself");
    c.positive(row("/plant/bonds", i, "radius"), b.radius);
    c.index(row("/plant/bonds", i, "kind"), b.kind, p.bond_kinds.size(), false);
  }
}

}  // namespace

void check_model_values(const Model& model, const std::string& where) {
  const Checker c(where);
  check_materials_and_templates(model, c);
  check_plant(model, c);
}

}  // namespace plantdem
