// Model -> world materials, interaction table and plant bodies; see planting.hpp for the rationale.
#include "pull/planting.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "pull/taro_defaults.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

using support::num;

const Interaction* find_interaction(const std::vector<Interaction>& list, const std::string& a,
                                    const std::string& b) {
  for (const auto& x : list)
    if ((x.material_a == a && x.material_b == b) || (x.material_a == b && x.material_b == a)) return &x;
  return nullptr;
}

}  // namespace

Material base_material(const Model& model, const std::string& name) {
  if (const Material* m = model.find_material(name)) return *m;
  if (name == "soil") return paper_soil_material();
  if (name == "steel") return paper_steel_material();
  throw InputError("material '" + name + "'", "not in the model", "rebuild the model with plantdem build");
}

void check_plant_model(const Model& model, const std::string& where) {
  const PlantData& p = model.plant;
  if (p.particles.empty())
    throw InputError(where, "the model has no plant (schema-2 particles); it holds only corm templates",
                     "build a whole plant with `plantdem build RECIPE.toml` and pull that");
  const int n = static_cast<int>(p.particles.size());
  for (int i = 0; i < n; ++i) {
    const PlantParticle& q = p.particles[i];
    const std::string at = where + ": /plant/particles[" + std::to_string(i) + "]";
    if (q.organ < 0 || q.organ >= static_cast<int>(p.organs.size()))
      throw InputError(at, "organ index " + std::to_string(q.organ) + " out of range", "rebuild the model");
    if (q.material < 0 || q.material >= static_cast<int>(model.materials.size()))
      throw InputError(at, "material index " + std::to_string(q.material) + " out of range",
                       "rebuild the model");
    if (!(q.radius > 0.0) || !(q.contact_radius >= q.radius))
      throw InputError(at,
                       "radius " + num(q.radius) + " m, contact radius " + num(q.contact_radius) +
                           " m: need 0 < radius <= contact radius",
                       "rebuild the model");
    if (q.clump >= static_cast<int>(p.clumps.size()))
      throw InputError(at, "clump index " + std::to_string(q.clump) + " out of range", "rebuild the model");
  }
  for (size_t k = 0; k < p.bonds.size(); ++k) {
    const Bond& b = p.bonds[k];
    if (b.i < 0 || b.j < 0 || b.i >= n || b.j >= n || b.i == b.j || b.kind < 0 ||
        b.kind >= static_cast<int>(p.bond_kinds.size()))
      throw InputError(where + ": /plant/bonds[" + std::to_string(k) + "]",
                       "particle or kind index out of range", "rebuild the model");
  }
}

MaterialMap setup_materials(dem::World& world, const Model& model, const SoilContact& soil,
                            const std::string& where, bool rolling_friction) {
  const PlantData& p = model.plant;
  MaterialMap out;
  const Material soil_m = base_material(model, "soil");
  const Material steel_m = base_material(model, "steel");
  if (!model.find_material("soil"))
    out.notes.push_back("soil material from paper Table 1 (not in the model)");
  if (!model.find_material("steel"))
    out.notes.push_back("steel material from paper Table 1 (not in the model)");
  out.soil = world.add_material(soil_m);
  out.steel = world.add_material(steel_m);
  std::vector<std::string> base{"soil", "steel"};  // base material name per world material

  // One world material per organ, with the organ's corrected particle density (eq 11).
  std::vector<double> density(p.organs.size(), 0.0);
  for (const PlantParticle& q : p.particles) {
    double& d = density[q.organ];
    if (d == 0.0)
      d = q.density;
    else if (std::abs(q.density - d) > 1e-9 * d)
      throw InputError(
          where + ": organ '" + p.organs[q.organ].name + "'",
          "its particles have different densities (" + num(d) + " and " + num(q.density) + " kg/m^3)",
          "the engine keeps one density per material: give an organ one corrected density");
  }
  for (size_t o = 0; o < p.organs.size(); ++o) {
    const Organ& org = p.organs[o];
    Material m = base_material(model, org.material);
    m.name = org.name;
    if (density[o] > 0.0) m.density = density[o];
    out.organ_material.push_back(world.add_material(m));
    out.organ_kind.push_back(org.material == "corm" ? OrganKind::corm : OrganKind::petiole);
    base.push_back(org.material);
  }

  // Bond kind of every organ pair that the model bonds.
  std::map<std::pair<int, int>, int> kind_of;
  for (const Bond& b : p.bonds) {
    const int oa = p.particles[b.i].organ, ob = p.particles[b.j].organ;
    const auto key = std::minmax(oa, ob);
    const auto [it, fresh] = kind_of.emplace(key, b.kind);
    if (!fresh && it->second != b.kind)
      throw InputError(where + ": /plant/bonds",
                       "organs '" + p.organs[key.first].name + "' and '" + p.organs[key.second].name +
                           "' are bonded with two kinds ('" + p.bond_kinds[it->second].name + "' and '" +
                           p.bond_kinds[b.kind].name + "')",
                       "the engine takes bond parameters per material pair: use one kind per organ pair");
  }

  const std::vector<Interaction> paper = paper_interactions();
  auto& table = world.interactions();
  const int nm = table.material_count();
  for (int a = 0; a < nm; ++a)
    for (int b = a; b < nm; ++b) {
      const Interaction* x = find_interaction(model.plant.interactions, base[a], base[b]);
      if (!x) {
        x = find_interaction(paper, base[a], base[b]);
        if (!x) {
          // Steel meets steel only where the two plates would touch each other: no pair in the tables.
          if (base[a] == "steel" && base[b] == "steel")
            x = find_interaction(paper, "soil", "steel");
          else
            throw InputError(where + ": /interactions",
                             "no contact parameters for '" + base[a] + "'-'" + base[b] + "'",
                             "add the pair to the recipe's interactions and rebuild");
        }
        const std::string note = "contact " + base[a] + "-" + base[b] + " from paper Table 2";
        if (std::find(out.notes.begin(), out.notes.end(), note) == out.notes.end()) out.notes.push_back(note);
      }
      dem::InteractionParams ip;
      ip.restitution = x->restitution;
      ip.static_friction = x->static_friction;
      ip.rolling_friction = rolling_friction ? x->rolling_friction : 0.0;
      if (a == out.soil && b == out.soil && soil.surface_energy > 0.0) {
        ip.law = dem::ContactLaw::hertz_mindlin_jkr;
        ip.surface_energy = soil.surface_energy;
      }
      const bool a_organ = a >= 2, b_organ = b >= 2;
      if ((a == out.soil && b_organ) || (b == out.soil && a_organ)) {
        ip.bond = dem::BondParams{
            soil.bond_stiffness, soil.bond_stiffness, soil.bond_strength, soil.bond_strength, {}};
      }
      if (a_organ && b_organ) {
        const auto it = kind_of.find({a - 2, b - 2});
        if (it != kind_of.end()) {
          const BondKind& k = p.bond_kinds[it->second];
          ip.bond =
              dem::BondParams{k.normal_stiffness, k.shear_stiffness, k.normal_strength, k.shear_strength, {}};
        }
      }
      dem::validate_interaction(
          ip, where + ": interaction " + table.material(a).name + "-" + table.material(b).name);
      table.set(a, b, ip);
    }
  return out;
}

std::vector<int> add_plant(dem::World& world, const Model& model, const MaterialMap& mats, const Vec3& offset,
                           bool prescribed, const std::string& where) {
  const PlantData& p = model.plant;
  const int n = static_cast<int>(p.particles.size());
  std::vector<int> index(n, -1);
  if (prescribed) {
    for (int i = 0; i < n; ++i) {
      const PlantParticle& q = p.particles[i];
      dem::SphereDef s;
      s.material = mats.organ_material[q.organ];
      s.radius = q.radius;
      s.contact_radius = q.contact_radius;
      s.position = q.position + offset;
      s.motion = dem::Motion::prescribed;
      index[i] = world.add_sphere(s);
    }
    return index;
  }
  // Rigid organs: one clump per instance, members in template order.
  for (size_t c = 0; c < p.clumps.size(); ++c) {
    const ClumpInstance& inst = p.clumps[c];
    const ClumpTemplate* t = nullptr;
    for (const auto& tt : model.templates)
      if (tt.name == inst.template_name) t = &tt;
    if (!t)
      throw InputError(where + ": /plant/clumps[" + std::to_string(c) + "]",
                       "template '" + inst.template_name + "' is not in the model", "rebuild the model");
    std::vector<int> members(t->spheres.size(), -1);
    int organ = -1;
    double scale = 0.0;
    for (int i = 0; i < n; ++i)
      if (p.particles[i].clump == static_cast<int>(c)) {
        const PlantParticle& q = p.particles[i];
        if (q.clump_sphere < 0 || q.clump_sphere >= static_cast<int>(members.size()))
          throw InputError(where + ": /plant/particles[" + std::to_string(i) + "]",
                           "clump_sphere out of range", "rebuild the model");
        members[q.clump_sphere] = i;
        organ = q.organ;
        const double s = q.contact_radius / q.radius;
        if (scale == 0.0)
          scale = s;
        else if (std::abs(s - scale) > 1e-6 * scale)
          throw InputError(where + ": clump '" + inst.organ + "'",
                           "members have different contact radius ratios",
                           "the engine takes one contact radius scale per clump");
      }
    for (int m : members)
      if (m < 0)
        throw InputError(where + ": clump '" + inst.organ + "'", "a template sphere has no particle",
                         "rebuild the model");
    dem::ClumpDef d;
    d.shape = *t;
    d.material = mats.organ_material[organ];
    d.position = inst.position + offset;
    d.orientation = inst.orientation;
    d.contact_radius_scale = scale;
    const int before = world.particles().size();
    world.add_clump(d);
    for (size_t k = 0; k < members.size(); ++k) index[members[k]] = before + static_cast<int>(k);
  }
  for (int i = 0; i < n; ++i) {
    if (index[i] >= 0) continue;
    const PlantParticle& q = p.particles[i];
    dem::SphereDef s;
    s.material = mats.organ_material[q.organ];
    s.radius = q.radius;
    s.contact_radius = q.contact_radius;
    s.position = q.position + offset;
    index[i] = world.add_sphere(s);
  }
  for (const Bond& b : p.bonds) world.add_bond(index[b.i], index[b.j]);
  return index;
}

}  // namespace plantdem::pull
