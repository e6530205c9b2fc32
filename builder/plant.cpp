// Plant assembly (see plant.hpp).
//
// Rationale.
// - Order of particles: mother corm members, sister corm members, pseudostem, then petiole k and its
//   leaf for k = 1..N. Fixed order + seeded ring phases + the sorted bond list = identical models from
//   identical recipes (tested by fingerprint).
// - Rigid parts (corms) are clumps; their member spheres are also listed as particles (clump >= 0) so
//   bonds to them and the ParaView view need nothing special. Members carry the template's corrected
//   density; flexible organs get theirs from eq 11 with their own real volume.
// - Which organs may bond (paper 2.1.3): petiole and pseudostem among themselves
//   (petiole_petiole, the paper's X1/X2), pseudostem or petiole base with the mother corm
//   (pseudostem_corm), a leaf with its own petiole and within itself (petiole_leaf), a sister corm with
//   the mother (sister_mother). Nothing bonds inside a clump, between two sisters, or a leaf to anything
//   else.
// - Sister corms are moved out from the mother along their azimuth until their spheres just touch the
//   mother's; their (larger) contact radii then overlap and form the sister-mother bonds.
// - After bonding, every particle must be connected to the mother corm through bonds and clumps; a
//   detached organ is an error naming the recipe keys that fix it, never a silent loose part.
#include "builder/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "builder/bonds.hpp"
#include "builder/corm_template.hpp"
#include "builder/petiole_bundle.hpp"
#include "builder/plant_physics.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::builder {

namespace {

enum class OrganClass { mother, sister, pseudostem, petiole, leaf };
enum KindIndex { kPetiolePetiole = 0, kPseudostemCorm = 1, kPetioleLeaf = 2, kSisterMother = 3 };

const char* class_name(OrganClass c) {
  switch (c) {
    case OrganClass::mother: return "mother_corm";
    case OrganClass::sister: return "sister_corm";
    case OrganClass::pseudostem: return "pseudostem";
    case OrganClass::petiole: return "petiole";
    case OrganClass::leaf: return "leaf";
  }
  return "";
}

/// Smallest surface gap between two sphere sets (negative: they overlap).
double min_gap(const std::vector<PlantParticle>& a, const std::vector<PlantParticle>& b) {
  double g = 1e300;
  for (const auto& p : a)
    for (const auto& q : b) g = std::min(g, (p.position - q.position).norm() - p.radius - q.radius);
  return g;
}

std::vector<PlantParticle> place(const ClumpTemplate& t, const Eigen::Vector3d& x, const Eigen::Quaterniond& q,
                                 double rc_factor, int material, int organ, int clump) {
  std::vector<PlantParticle> out;
  for (std::size_t k = 0; k < t.spheres.size(); ++k) {
    const auto& s = t.spheres[k];
    out.push_back({x + q * s.center, s.radius, s.radius * rc_factor, t.sphere_density, material, organ, clump,
                   static_cast<int>(k)});
  }
  return out;
}

int find_root(std::vector<int>& up, int i) {
  while (up[i] != i) i = up[i] = up[up[i]];
  return i;
}

/// The placed mother corm: what the sisters and the pseudostem are placed against.
struct PlacedMother {
  ClumpTemplate t;
  Eigen::Vector3d x;  ///< m, clump position
  double top = 0.0;   ///< m, height of its top above the soil
  std::vector<PlantParticle> particles;
};

/// The plant being assembled, one method per phase in the order assemble_plant calls them.
class Assembly {
 public:
  Assembly(Model& m, const PlantRecipe& r)
      : m_(m), P_(m.plant), r_(r), s_(r.scale), corm_(r.material("corm")), pet_(r.material("petiole")) {
    m_.materials = r.materials;
    P_.interactions = r.interactions;
    P_.bond_kinds = {r.petiole_petiole, r.pseudostem_corm, r.petiole_leaf, r.sister_mother};
    corm_id_ = material("corm");
    pet_id_ = material("petiole");
    // Contact radius over physical radius, paper eq 17 (one factor per material and moisture).
    rc_corm_ = contact_radius(1.0, r.moisture.corm, corm_.density, r.moisture.water_density);
    rc_pet_ = contact_radius(1.0, r.moisture.petiole, pet_.density, r.moisture.water_density);
  }

  PlacedMother place_mother(const ClumpTemplate& source);
  void place_sisters(const std::vector<ClumpTemplate>& sources, const PlacedMother& mother);
  double add_pseudostem(double corm_top, SeededUniform& phase);
  void add_petioles(double stem_last_z, SeededUniform& phase);
  void correct_densities();
  int form_plant_bonds();
  void check_connected() const;
  void report(PlantReport& rep, int unbonded_overlaps) const;

 private:
  int material(const std::string& name) const {
    for (std::size_t k = 0; k < m_.materials.size(); ++k)
      if (m_.materials[k].name == name) return static_cast<int>(k);
    throw StageError("plant", "no material '" + name + "'");
  }
  int organ(const std::string& name, const std::string& mat, double volume, double density, double moisture,
            OrganClass c, int par, std::string how_to_fix) {
    m_.plant.organs.push_back({name, mat, volume, volume * density, 0.0, 0.0, moisture});
    cls_.push_back(c);
    parent_.push_back(par);
    fix_.push_back(std::move(how_to_fix));
    return static_cast<int>(m_.plant.organs.size()) - 1;
  }
  int bond_kind(int i, int j) const;

  Model& m_;
  PlantData& P_;
  const PlantRecipe& r_;
  const double s_;
  const Material& corm_;
  const Material& pet_;
  int corm_id_ = -1, pet_id_ = -1;
  double rc_corm_ = 0.0, rc_pet_ = 0.0;
  std::vector<OrganClass> cls_;   ///< per organ
  std::vector<int> parent_;       ///< per organ: the petiole organ of a leaf, else -1
  std::vector<std::string> fix_;  ///< per organ: what to change when it ends up detached
};

/// Mother corm: its top on the vertical axis `corm_exposed` above the soil.
PlacedMother Assembly::place_mother(const ClumpTemplate& source) {
  PlacedMother mother;
  mother.t = with_density(scaled(source, s_), corm_.density);
  mother.t.name = "mother_corm";
  mother.t.material = "corm";
  m_.templates.push_back(mother.t);
  mother.top = r_.corm_exposed * s_;
  mother.x = Eigen::Vector3d(0.0, 0.0, mother.top - top_on_axis(mother.t));
  const int mother_organ = organ("mother_corm", "corm", mother.t.volume, corm_.density, r_.moisture.corm,
                                 OrganClass::mother, -1, "");
  P_.clumps.push_back({mother.t.name, "mother_corm", mother.x, Eigen::Quaterniond::Identity()});
  mother.particles =
      place(mother.t, mother.x, Eigen::Quaterniond::Identity(), rc_corm_, corm_id_, mother_organ, 0);
  P_.particles.insert(P_.particles.end(), mother.particles.begin(), mother.particles.end());
  return mother;
}

/// Sister corms: tilted outward by `tilt`, moved out along the azimuth until they touch the mother.
void Assembly::place_sisters(const std::vector<ClumpTemplate>& sources, const PlacedMother& mother) {
  for (std::size_t k = 0; k < r_.sisters.size(); ++k) {
    const SisterCorm& sc = r_.sisters[k];
    ClumpTemplate t = with_density(scaled(sources.at(k), s_), corm_.density);
    t.name = sc.name;
    t.material = "corm";
    m_.templates.push_back(t);
    const Eigen::Vector3d dir(std::cos(sc.azimuth), std::sin(sc.azimuth), 0.0);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(sc.tilt, Eigen::Vector3d::UnitZ().cross(dir)));
    const Eigen::Vector3d base = mother.x + Eigen::Vector3d(0, 0, sc.height_offset * s_);
    const int organ_index =
        organ(sc.name, "corm", t.volume, corm_.density, r_.moisture.corm, OrganClass::sister, -1,
              "bring it closer to the mother (height_offset_mm of its [[sister_corms]] entry)");
    const int clump = static_cast<int>(P_.clumps.size());
    auto at = [&](double d) { return place(t, base + d * dir, q, rc_corm_, corm_id_, organ_index, clump); };
    double rmin = 1e300, reach = 0.0;
    for (const auto& sp : t.spheres) rmin = std::min(rmin, sp.radius), reach = std::max(reach, sp.center.norm() + sp.radius);
    for (const auto& sp : mother.t.spheres) reach = std::max(reach, sp.center.norm() + sp.radius);
    // March outward in steps of a quarter of the smallest sphere until the gap opens, then bisect.
    double lo = 0.0, hi = 0.0;
    const double step = 0.25 * rmin;
    while (min_gap(at(hi), mother.particles) < 0.0 && hi < 4.0 * reach) lo = hi, hi += step;
    if (hi == 0.0)
      throw StageError("plant", "sister corm '" + sc.name + "' does not touch the mother corm at its height; " +
                                    "bring it closer (height_offset_mm of its [[sister_corms]] entry)");
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (min_gap(at(mid), mother.particles) < 0.0 ? lo : hi) = mid;
    }
    P_.clumps.push_back({t.name, sc.name, base + hi * dir, q});
    const auto sp = at(hi);
    P_.particles.insert(P_.particles.end(), sp.begin(), sp.end());
  }
}

/// Pseudostem: a solid bundle from the corm top (its bottom disc half inside the corm) to its top.
/// Returns the height of its last ring.
double Assembly::add_pseudostem(double corm_top, SeededUniform& phase) {
  const double r_ps = r_.pseudostem.particle_radius * s_;
  const Bundle stem = solid_cylinder(Eigen::Vector3d(0, 0, corm_top), r_.pseudostem.top_height * s_,
                                     r_.pseudostem.diameter * s_, r_ps, phase);
  const int stem_organ =
      organ("pseudostem", "petiole", stem.volume, pet_.density, r_.moisture.petiole, OrganClass::pseudostem,
            -1, "it does not reach the corm: widen it (pseudostem.diameter_mm) or change corm.exposed_mm");
  for (const auto& b : stem.spheres)
    P_.particles.push_back({b.center, b.radius, b.radius * rc_pet_, 0.0, pet_id_, stem_organ, -1, -1});
  return corm_top + (stem.rings - 1) * 2.0 * r_ps;
}

/// Petioles and their leaves.
void Assembly::add_petioles(double stem_last_z, SeededUniform& phase) {
  const double r_ps = r_.pseudostem.particle_radius * s_;
  for (std::size_t k = 0; k < r_.petioles.size(); ++k) {
    const Petiole& p = r_.petioles[k];
    const double rp = p.particle_radius * s_;
    double bands[4];
    for (int b = 0; b < 4; ++b) bands[b] = p.diameters[static_cast<std::size_t>(b)] * s_;
    auto diameter = [&](double z) { return band_diameter(bands, z, s_); };
    const Eigen::Vector3d u(std::sin(p.tilt) * std::cos(p.azimuth), std::sin(p.tilt) * std::sin(p.azimuth), std::cos(p.tilt));
    // The base ring sits on the pseudostem's top disc, inside its rim, towards the petiole's azimuth.
    const double z0 = stem_last_z + r_ps + rp;
    const double offset = std::max(0.0, 0.5 * r_.pseudostem.diameter * s_ - 0.5 * diameter(z0));
    const Eigen::Vector3d base(offset * std::cos(p.azimuth), offset * std::sin(p.azimuth), z0);
    const double length = (p.height * s_ - z0) / std::cos(p.tilt);
    if (length < 2.0 * rp)
      throw InputError(p.where, "petiole '" + p.name + "' is shorter than two particles above the pseudostem",
                       "raise its height_cm or lower pseudostem.height_mm");
    const Bundle tube = hollow_tube(base, u, length, diameter, p.wall * s_, rp, phase);
    const int po =
        organ(p.name, "petiole", tube.volume, pet_.density, r_.moisture.petiole, OrganClass::petiole, -1,
              "its rings do not bond: check particle_radius_mm against wall_mm and diameters_mm");
    for (const auto& b : tube.spheres)
      P_.particles.push_back({b.center, b.radius, b.radius * rc_pet_, 0.0, pet_id_, po, -1, -1});

    // Leaf: equivalent particles in a chain from the petiole tip up to the leaf height (paper 2.1.3: only
    // its weight matters; petiole material, Hertz-Mindlin no slip).
    const Leaf& leaf = p.leaf;
    const double rl = leaf.particle_radius * s_;
    const Eigen::Vector3d tip = base + length * u;
    const double reach = (leaf.height * s_ - tip.z()) / std::cos(p.tilt);
    const double leaf_volume = leaf.mass * s_ * s_ * s_ / pet_.density;
    const int lo =
        organ("leaf_" + std::to_string(k + 1), "petiole", leaf_volume, pet_.density, r_.moisture.petiole,
              OrganClass::leaf, po,
              "its particles do not bond: raise leaf_particles or leaf_particle_radius_mm, or lower "
              "leaf_height_cm of " +
                  p.name);
    for (int j = 0; j < leaf.particles; ++j) {
      const double along = leaf.particles == 1 ? reach : reach * j / (leaf.particles - 1);
      const Eigen::Vector3d c = tip + along * u;
      P_.particles.push_back({c, rl, rl * rc_pet_, 0.0, pet_id_, lo, -1, -1});
    }
  }
}

/// Density correction (paper eq 11) for the flexible organs; corm members keep their template's.
void Assembly::correct_densities() {
  const std::size_t n_organs = P_.organs.size();
  std::vector<double> vs(n_organs, 0.0);
  for (const auto& q : P_.particles) vs[static_cast<std::size_t>(q.organ)] += sphere_volume(q.radius);
  for (std::size_t o = 0; o < n_organs; ++o) {
    Organ& g = P_.organs[o];
    if (cls_[o] == OrganClass::mother || cls_[o] == OrganClass::sister) {
      g.particle_density = m_.templates[o].sphere_density;  // organs and templates share the corm order
    } else {
      g.particle_density = corrected_density(g.volume, m_.find_material(g.material)->density, vs[o]);
    }
  }
  for (auto& q : P_.particles)
    if (q.clump < 0) q.density = P_.organs[static_cast<std::size_t>(q.organ)].particle_density;
  for (const auto& q : P_.particles)
    P_.organs[static_cast<std::size_t>(q.organ)].particle_mass += q.density * sphere_volume(q.radius);
}

/// The bond kind of particles i and j by their organs' classes (the rule in the file's rationale), or
/// -1 where they may not bond.
int Assembly::bond_kind(int i, int j) const {
  const auto& a = P_.particles[static_cast<std::size_t>(i)];
  const auto& b = P_.particles[static_cast<std::size_t>(j)];
  if (a.clump >= 0 && a.clump == b.clump) return -1;
  const std::size_t oa = static_cast<std::size_t>(a.organ), ob = static_cast<std::size_t>(b.organ);
  const OrganClass ca = cls_[oa], cb = cls_[ob];
  auto stem_like = [](OrganClass c) { return c == OrganClass::pseudostem || c == OrganClass::petiole; };
  auto corm_like = [](OrganClass c) { return c == OrganClass::mother || c == OrganClass::sister; };
  if ((ca == OrganClass::mother && cb == OrganClass::sister) ||
      (ca == OrganClass::sister && cb == OrganClass::mother))
    return kSisterMother;
  if (corm_like(ca) && corm_like(cb)) return -1;
  if (stem_like(ca) && stem_like(cb)) return kPetiolePetiole;
  if ((stem_like(ca) && cb == OrganClass::mother) || (stem_like(cb) && ca == OrganClass::mother))
    return kPseudostemCorm;
  if (ca == OrganClass::leaf && cb == OrganClass::leaf) return oa == ob ? kPetioleLeaf : -1;
  if (ca == OrganClass::leaf && cb == OrganClass::petiole)
    return parent_[oa] == static_cast<int>(ob) ? kPetioleLeaf : -1;
  if (cb == OrganClass::leaf && ca == OrganClass::petiole)
    return parent_[ob] == static_cast<int>(oa) ? kPetioleLeaf : -1;
  return -1;
}

/// Bonds where contact radii overlap, for the pairs of organs that may bond. Returns the overlapping
/// pairs left unbonded.
int Assembly::form_plant_bonds() {
  BondFormation bf = form_bonds(P_.particles, [this](int i, int j) { return bond_kind(i, j); });
  P_.bonds = std::move(bf.bonds);
  return bf.unbonded_overlaps;
}

/// Everything must hang together through bonds and clumps, or the run would drop loose organs.
void Assembly::check_connected() const {
  const int n = static_cast<int>(P_.particles.size());
  std::vector<int> up(static_cast<std::size_t>(n));
  std::iota(up.begin(), up.end(), 0);
  auto unite = [&](int a, int b) { up[static_cast<std::size_t>(find_root(up, a))] = find_root(up, b); };
  std::vector<int> first_of_clump(P_.clumps.size(), -1);
  for (int i = 0; i < n; ++i) {
    const int c = P_.particles[static_cast<std::size_t>(i)].clump;
    if (c < 0) continue;
    int& f = first_of_clump[static_cast<std::size_t>(c)];
    if (f < 0) f = i; else unite(i, f);
  }
  for (const auto& b : P_.bonds) unite(b.i, b.j);
  const int root = find_root(up, 0);
  for (int i = 0; i < n; ++i)
    if (find_root(up, i) != root) {
      const std::size_t o = static_cast<std::size_t>(P_.particles[static_cast<std::size_t>(i)].organ);
      throw StageError("plant", "organ '" + P_.organs[o].name +
                                    "' is not bonded to the rest of the plant (particle " +
                                    std::to_string(i) + "); " + fix_[o] + " in " + r_.file.string());
    }
}

void Assembly::report(PlantReport& rep, int unbonded_overlaps) const {
  rep.particles = static_cast<int>(P_.particles.size());
  rep.bonds = static_cast<int>(P_.bonds.size());
  for (const auto& k : P_.bond_kinds) rep.bonds_by_kind[k.name] = 0;
  for (const auto& b : P_.bonds) ++rep.bonds_by_kind[P_.bond_kinds[static_cast<std::size_t>(b.kind)].name];
  rep.unbonded_overlaps = unbonded_overlaps;
  if (unbonded_overlaps > 0)
    rep.warnings.push_back(
        std::to_string(unbonded_overlaps) +
        " pairs of particles overlap without a bond (e.g. a sister corm against the pseudostem); a run "
        "starts with contact forces between them");
  rep.lo = Eigen::Vector3d::Constant(1e300);
  rep.hi = Eigen::Vector3d::Constant(-1e300);
  for (std::size_t o = 0; o < P_.organs.size(); ++o) {
    const Organ& g = P_.organs[o];
    OrganReport orr;
    orr.name = g.name;
    orr.kind = class_name(cls_[o]);
    orr.volume = g.volume;
    orr.mass = g.mass;
    orr.particle_mass = g.particle_mass;
    orr.particle_density = g.particle_density;
    orr.min_radius = 1e300;
    rep.organs.push_back(orr);
    rep.total_mass += g.mass;
  }
  for (const auto& q : P_.particles) {
    OrganReport& orr = rep.organs[static_cast<std::size_t>(q.organ)];
    ++orr.particles;
    orr.min_radius = std::min(orr.min_radius, q.radius);
    orr.max_radius = std::max(orr.max_radius, q.radius);
    rep.lo = rep.lo.cwiseMin(q.position - Eigen::Vector3d::Constant(q.radius));
    rep.hi = rep.hi.cwiseMax(q.position + Eigen::Vector3d::Constant(q.radius));
  }
  for (const auto& p : r_.petioles)
    if (p.particle_radius > 0.5 * p.wall * 1.5)
      rep.warnings.push_back("petiole '" + p.name + "': particle radius " + std::to_string(p.particle_radius * 1e3) +
                             " mm is well over half the wall (" + std::to_string(p.wall * 1e3) +
                             " mm): the bundle's wall is thicker than the real one (its mass is still corrected)");
}

}  // namespace

PlantBuild assemble_plant(const PlantRecipe& r, const CormTemplates& corms) {
  PlantBuild out;
  Assembly as(out.model, r);
  const PlacedMother mother = as.place_mother(corms.mother);
  as.place_sisters(corms.sisters, mother);
  SeededUniform phase(r.seed);
  const double stem_last_z = as.add_pseudostem(mother.top, phase);
  as.add_petioles(stem_last_z, phase);
  as.correct_densities();
  const int unbonded_overlaps = as.form_plant_bonds();
  as.check_connected();
  as.report(out.report, unbonded_overlaps);
  return out;
}

std::string model_fingerprint(const Model& m) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 offset basis
  auto bytes = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ c[k]) * 0x100000001b3ull;
  };
  auto d = [&](double v) { bytes(&v, sizeof v); };
  auto i = [&](int v) { bytes(&v, sizeof v); };
  auto str = [&](const std::string& v) {
    i(static_cast<int>(v.size()));
    bytes(v.data(), v.size());
  };
  auto vec = [&](const Eigen::Vector3d& v) { d(v.x()), d(v.y()), d(v.z()); };
  for (const auto& x : m.materials) str(x.name), d(x.density), d(x.youngs_modulus), d(x.poisson_ratio);
  for (const auto& t : m.templates) {
    str(t.name), str(t.material), d(t.volume), d(t.mass), d(t.sphere_density), d(t.sphere_volume_sum);
    for (const auto& sp : t.spheres) vec(sp.center), d(sp.radius);
    for (int a = 0; a < 9; ++a) d(t.inertia.data()[a]);
  }
  const auto& p = m.plant;
  for (const auto& x : p.interactions) str(x.material_a), str(x.material_b), d(x.restitution), d(x.static_friction), d(x.rolling_friction);
  for (const auto& o : p.organs) str(o.name), str(o.material), d(o.volume), d(o.mass), d(o.particle_mass), d(o.particle_density), d(o.moisture);
  for (const auto& q : p.particles)
    vec(q.position), d(q.radius), d(q.contact_radius), d(q.density), i(q.material), i(q.organ), i(q.clump), i(q.clump_sphere);
  for (const auto& c : p.clumps)
    str(c.template_name), str(c.organ), vec(c.position), d(c.orientation.w()), d(c.orientation.x()), d(c.orientation.y()), d(c.orientation.z());
  for (const auto& k : p.bond_kinds) str(k.name), d(k.normal_stiffness), d(k.shear_stiffness), d(k.normal_strength), d(k.shear_strength);
  for (const auto& b : p.bonds) i(b.i), i(b.j), d(b.radius), i(b.kind);
  return support::hex64(h);
}

}  // namespace plantdem::builder
