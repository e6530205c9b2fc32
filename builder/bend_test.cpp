// The virtual three-point bending test and the bond-stiffness calibration (see bend_test.hpp).
#include "builder/bend_test.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "analysis/modulus.hpp"
#include "builder/bonds.hpp"
#include "builder/petiole_bundle.hpp"
#include "builder/plant_physics.hpp"
#include "solver/error.hpp"
#include "solver/materials.hpp"
#include "solver/timestep.hpp"
#include "solver/world.hpp"
#include "support/format.hpp"

namespace plantdem::builder {

namespace {

using support::num;

/// The interaction of materials `a` and `b` in either order, or nullptr when the list has none.
const Interaction* find_interaction(const std::vector<Interaction>& list, const std::string& a, const std::string& b) {
  for (const auto& x : list)
    if ((x.material_a == a && x.material_b == b) || (x.material_a == b && x.material_b == a)) return &x;
  return nullptr;
}

const char* kTargetFromMaterial =
    "petiole youngs_modulus_pa of the materials (paper Table 1: 1.67e8 Pa; its text gives 16.69 MPa)";

/// Hertz indentation of a sphere of radius r on a flat under force f, m.
double hertz_indentation(double f, double e_star, double r) {
  return std::pow(3.0 * f / (4.0 * e_star * std::sqrt(r)), 2.0 / 3.0);
}

int find_root(std::vector<int>& up, int i) {
  while (up[static_cast<std::size_t>(i)] != i) i = up[static_cast<std::size_t>(i)] = up[static_cast<std::size_t>(up[static_cast<std::size_t>(i)])];
  return i;
}

}  // namespace

BendSetup bend_setup_from_recipe(const PlantRecipe& r, const std::string& petiole) {
  BendSetup s;
  s.source = r.file.empty() ? std::string("recipe") : r.file.string();
  if (r.petioles.empty()) throw InputError(s.source, "the recipe has no petiole", "give [petioles] count >= 1");
  const Petiole* p = &r.petioles.front();
  if (!petiole.empty()) {
    p = nullptr;
    std::string known;
    for (const auto& q : r.petioles) {
      if (q.name == petiole) p = &q;
      known += (known.empty() ? "" : ", ") + q.name;
    }
    if (!p) throw InputError("--petiole", "no petiole '" + petiole + "' in " + s.source, "known petioles: " + known);
  }
  s.petiole_name = p->name;
  s.diameter = p->diameters[1] * r.scale;  // band II, 5-10 cm: where the paper cut its specimens
  s.wall = p->wall * r.scale;
  s.particle_radius = p->particle_radius * r.scale;
  s.petiole = r.material("petiole");
  s.steel = r.material("steel");
  s.contact_radius_factor = contact_radius(1.0, r.moisture.petiole, s.petiole.density, r.moisture.water_density);
  const Interaction* pp = find_interaction(r.interactions, "petiole", "petiole");
  const Interaction* ps = find_interaction(r.interactions, "petiole", "steel");
  if (!pp || !ps)
    throw InputError(s.source, "no petiole_petiole or petiole_steel interaction", "add them to [interactions]");
  s.petiole_petiole = *pp;
  s.petiole_steel = *ps;
  s.bond = r.petiole_petiole;
  s.target_modulus = s.petiole.youngs_modulus;
  s.target_source = kTargetFromMaterial;
  s.seed = r.seed;
  return s;
}

BendSetup bend_setup_from_model(const Model& m, const std::string& source, const std::string& petiole) {
  BendSetup s;
  s.source = source;
  const PlantData& P = m.plant;
  if (P.particles.empty())
    throw InputError(source, "the model holds no plant (it has only corm templates)",
                     "build a plant with `plantdem build RECIPE.toml` or give the recipe");
  const auto rec = m.provenance.parameters.find("recipe");
  if (rec == m.provenance.parameters.end())
    throw InputError(source, "no recipe in the model's provenance (/provenance parameter 'recipe')",
                     "the petiole's diameter and wall come from it: give the recipe (.toml) instead");
  // The canonical recipe text (recipe.cpp, canonical_text): "scale=S", "seed=N" and one line per petiole,
  // "petiole NAME height tilt azimuth d1 d2 d3 d4 wall radius leaf ...", lengths in m before scaling.
  double scale = 1.0;
  std::istringstream in(rec->second);
  std::string line;
  bool found = false;
  std::string known;
  while (std::getline(in, line)) {
    if (line.rfind("scale=", 0) == 0) scale = std::stod(line.substr(6));
    if (line.rfind("seed=", 0) == 0) s.seed = std::stoull(line.substr(5));
    if (line.rfind("petiole ", 0) != 0) continue;
    std::istringstream f(line.substr(8));
    std::string name;
    double h, tilt, az, d[4], wall, radius;
    if (!(f >> name >> h >> tilt >> az >> d[0] >> d[1] >> d[2] >> d[3] >> wall >> radius))
      throw InputError(source, "unreadable petiole line in the provenance recipe: '" + line + "'", "rebuild the model");
    known += (known.empty() ? "" : ", ") + name;
    if (found || (!petiole.empty() && name != petiole)) continue;
    found = true;
    s.petiole_name = name;
    s.diameter = d[1];
    s.wall = wall;
    s.particle_radius = radius;
  }
  if (!found)
    throw InputError(petiole.empty() ? source : "--petiole",
                     petiole.empty() ? "the model's recipe has no petiole" : "no petiole '" + petiole + "' in " + source,
                     known.empty() ? "rebuild the model" : "known petioles: " + known);
  s.diameter *= scale;
  s.wall *= scale;
  s.particle_radius *= scale;
  // The radii as built: the first particle of the petiole's organ.
  int organ = -1;
  for (std::size_t o = 0; o < P.organs.size(); ++o)
    if (P.organs[o].name == s.petiole_name) organ = static_cast<int>(o);
  for (const auto& q : P.particles)
    if (q.organ == organ && organ >= 0) {
      s.particle_radius = q.radius;
      s.contact_radius_factor = q.contact_radius / q.radius;
      break;
    }
  if (organ < 0)
    throw InputError(source, "no organ '" + s.petiole_name + "' among the model's organs", "rebuild the model");
  const Material* pm = m.find_material("petiole");
  const Material* st = m.find_material("steel");
  if (!pm || !st) throw InputError(source, "the model has no 'petiole' or 'steel' material", "rebuild the model");
  s.petiole = *pm;
  s.steel = *st;
  const Interaction* pp = find_interaction(P.interactions, "petiole", "petiole");
  const Interaction* ps = find_interaction(P.interactions, "petiole", "steel");
  if (!pp || !ps) throw InputError(source, "no petiole-petiole or petiole-steel interaction in the model", "rebuild the model");
  s.petiole_petiole = *pp;
  s.petiole_steel = *ps;
  const BondKind* bk = nullptr;
  for (const auto& k : P.bond_kinds)
    if (k.name == "petiole_petiole") bk = &k;
  if (!bk) throw InputError(source, "the model has no 'petiole_petiole' bond kind", "rebuild the model");
  s.bond = *bk;
  s.target_modulus = s.petiole.youngs_modulus;
  s.target_source = kTargetFromMaterial;
  if (const auto t = m.provenance.parameters.find("target_modulus_pa"); t != m.provenance.parameters.end()) {
    s.target_modulus = std::stod(t->second);
    s.target_source = "target_modulus_pa of the calibrated build (model provenance)";
  }
  return s;
}

PetioleSegment make_petiole_segment(const BendSetup& s, double length) {
  if (!(s.particle_radius > 0.0) || !(s.diameter > 2.0 * s.wall) || !(s.wall > 0.0))
    throw InputError(s.source, "petiole '" + s.petiole_name + "': diameter " + num(s.diameter * 1e3) + " mm, wall " +
                     num(s.wall * 1e3) + " mm, particle radius " + num(s.particle_radius * 1e3) + " mm",
                     "need 0 < 2 wall < diameter and a positive particle radius");
  PetioleSegment seg;
  const double r = s.particle_radius;
  seg.pitch = 2.0 * r;
  const int half = static_cast<int>(std::floor(length / (2.0 * seg.pitch) + 1e-9));
  if (half < 1)
    throw InputError("--length", "segment of " + num(length * 1e3) + " mm is shorter than three rings of " +
                     num(r * 1e3) + " mm particles", "give a longer segment");
  seg.length = 2.0 * half * seg.pitch;
  seg.rings = 2 * half + 1;
  const Eigen::Vector3d base(-0.5 * seg.length, 0.0, 0.0);
  SeededUniform phase(s.seed);
  const double d = s.diameter;
  const Bundle b = hollow_tube(base, Eigen::Vector3d::UnitX(), seg.length, [d](double) { return d; }, s.wall, r, phase);
  seg.volume = b.volume;
  double vs = 0.0;
  for (const auto& q : b.spheres) vs += sphere_volume(q.radius);
  seg.particle_density = corrected_density(seg.volume, s.petiole.density, vs);
  for (const auto& q : b.spheres) {
    seg.particles.push_back({q.center, q.radius, q.radius * s.contact_radius_factor, seg.particle_density, 0, 0, -1, -1});
    seg.ring.push_back(static_cast<int>(std::lround((q.center.x() - base.x()) / seg.pitch)));
  }
  seg.bonds = form_bonds(seg.particles, [](int, int) { return 0; }).bonds;
  // The bundle must hang together, as the plant's petioles must (plant.cpp).
  const int n = static_cast<int>(seg.particles.size());
  std::vector<int> up(static_cast<std::size_t>(n));
  std::iota(up.begin(), up.end(), 0);
  for (const auto& bd : seg.bonds) up[static_cast<std::size_t>(find_root(up, bd.i))] = find_root(up, bd.j);
  for (int i = 1; i < n; ++i)
    if (find_root(up, i) != find_root(up, 0))
      throw StageError("bend", "the segment of petiole '" + s.petiole_name + "' is not bonded together (particle " +
                                   std::to_string(i) + "): check particle_radius_mm against wall_mm and diameters_mm");
  return seg;
}

double bundle_bending_stiffness(const PetioleSegment& seg, const BondKind& k, int first_ring, int last_ring) {
  const double x0 = -0.5 * seg.length;
  double inv_sum = 0.0;
  int planes = 0;
  for (int g = std::max(0, first_ring); g < std::min(last_ring, seg.rings - 1); ++g) {
    const double xc = x0 + (g + 0.5) * seg.pitch;
    struct Spring {
      double k, z, own;
    };
    std::vector<Spring> springs;
    for (const auto& b : seg.bonds) {
      const Eigen::Vector3d& pi = seg.particles[static_cast<std::size_t>(b.i)].position;
      const Eigen::Vector3d& pj = seg.particles[static_cast<std::size_t>(b.j)].position;
      if ((pi.x() - xc) * (pj.x() - xc) >= 0.0) continue;  // does not cross the plane
      const Eigen::Vector3d dvec = pj - pi;
      const double len = dvec.norm(), nx = dvec.x() / len, dx = std::abs(dvec.x());
      const double area = M_PI * b.radius * b.radius, ib = 0.25 * M_PI * std::pow(b.radius, 4);
      const double kxx = area * (k.normal_stiffness * nx * nx + k.shear_stiffness * (1.0 - nx * nx));
      springs.push_back({kxx * dx, 0.5 * (pi.z() + pj.z()), k.normal_stiffness * ib * dx});
    }
    double ksum = 0.0, kz = 0.0;
    for (const auto& sp : springs) ksum += sp.k, kz += sp.k * sp.z;
    if (ksum <= 0.0) continue;
    const double z0 = kz / ksum;
    double ei = 0.0;
    for (const auto& sp : springs) ei += sp.k * (sp.z - z0) * (sp.z - z0) + sp.own;
    inv_sum += 1.0 / ei;
    ++planes;
  }
  if (planes == 0) throw StageError("bend", "no bonds cross the segment between its rings");
  return planes / inv_sum;
}

namespace {

/// Fewest first bending periods a loading may last: below, inertia shows in the curve.
constexpr double kMinLoadingPeriods = 5.0;

void check_bend_options(const BendSetup& s, const PetioleSegment& seg, const BendOptions& o) {
  if (!(o.rig_speed > 0.0) || !std::isfinite(o.rig_speed))
    throw InputError("--speed", "is " + num(o.rig_speed * 6e4) + " mm/min; the loading speed must be positive",
                     "e.g. --speed 60 (the paper's 60 mm/min)");
  if (!(o.span > 0.0) || !std::isfinite(o.span))
    throw InputError("--span", "is " + num(o.span * 1e3) + " mm; the support span must be positive", "e.g. --span 40");
  if (o.span > seg.length + 1e-12)
    throw InputError("--span", "span " + num(o.span * 1e3) + " mm is longer than the segment: its rings cover " +
                     num(seg.length * 1e3) + " mm (--length " + num(o.segment_length * 1e3) + " mm of " +
                     num(s.particle_radius * 1e3) + " mm particles)",
                     "give a span up to " + num(seg.length * 1e3) + " mm or a longer --length");
  if (o.max_deflection < 0.0 || !std::isfinite(o.max_deflection))
    throw InputError("--deflection", "must not be negative", "e.g. --deflection 0.08");
  if (!(o.loading_periods >= kMinLoadingPeriods) || !std::isfinite(o.loading_periods))
    throw InputError("loading_periods", "is " + num(o.loading_periods) + "; below 5 first periods inertia shows",
                     "give 5 or more");
}

/// The petiole material as the world sees it: at the segment's corrected particle density.
Material specimen_material(const BendSetup& s, const PetioleSegment& seg) {
  Material pet = s.petiole;
  pet.density = seg.particle_density;
  return pet;
}

/// Time scales: first bending period of the span from the bonds' EI and the real mass per length, and
/// the mass-proportional damping of `damping_ratio` in that mode.
void set_time_scales(BendResult& res, const BendSetup& s, const PetioleSegment& seg, const BendOptions& o) {
  const double L = o.span, x0 = -0.5 * seg.length;
  const int ring_lo = static_cast<int>(std::floor((-0.5 * L - x0) / seg.pitch));
  const int ring_hi = static_cast<int>(std::ceil((0.5 * L - x0) / seg.pitch));
  res.bond_bending_stiffness = bundle_bending_stiffness(seg, s.bond, ring_lo, ring_hi);
  double mass = 0.0;
  for (const auto& q : seg.particles) mass += q.density * sphere_volume(q.radius);
  const double mu = mass / (seg.length + seg.pitch);  // each ring carries one pitch of tube
  const double omega1 = std::pow(M_PI / L, 2) * std::sqrt(res.bond_bending_stiffness / mu);
  res.first_period = 2.0 * M_PI / omega1;
  res.damping = 2.0 * o.damping_ratio * omega1;
}

/// Stable step: the Rayleigh step of the contacts, and the stiffest bonded particle.
double stable_time_step(const BendSetup& s, const PetioleSegment& seg) {
  const int n = static_cast<int>(seg.particles.size());
  const double r = s.particle_radius;
  std::vector<double> kt(static_cast<std::size_t>(n), 0.0), kr(static_cast<std::size_t>(n), 0.0);
  const double sn = s.bond.normal_stiffness, st = s.bond.shear_stiffness;
  for (const auto& b : seg.bonds) {
    const double area = M_PI * b.radius * b.radius, j = 0.5 * M_PI * std::pow(b.radius, 4);
    const double arm = 0.5 * (seg.particles[static_cast<std::size_t>(b.i)].position -
                              seg.particles[static_cast<std::size_t>(b.j)].position).norm();
    for (int idx : {b.i, b.j}) {
      kt[static_cast<std::size_t>(idx)] += std::max(sn, st) * area;
      kr[static_cast<std::size_t>(idx)] += st * area * arm * arm + std::max(0.5 * sn * j, st * j);
    }
  }
  const double m_p = seg.particle_density * sphere_volume(r), i_p = 0.4 * m_p * r * r;
  double w2 = 0.0;
  for (int i = 0; i < n; ++i)
    w2 = std::max({w2, kt[static_cast<std::size_t>(i)] / m_p, kr[static_cast<std::size_t>(i)] / i_p});
  // Verlet is stable for omega dt < 2; the row sum over-estimates omega_max by at most sqrt(2).
  const double dt_bond = 0.4 / std::sqrt(w2);
  const double dt_rayleigh = dem::kDefaultRayleighFraction *
                             dem::rayleigh_time_step(r, seg.particle_density, s.petiole.youngs_modulus, s.petiole.poisson_ratio);
  return std::min(dt_bond, dt_rayleigh);
}

/// Quasi-static nose speed: the expected nose travel (deflection + Hertz indentation under the nose and
/// the supports) over `loading_periods` first periods. A rig slower than that is simulated at this
/// speed (same curve, the model being rate-independent); a faster one as it is. Sets
/// res.simulated_speed and returns the planned loading time, s.
double plan_loading(BendResult& res, const BendSetup& s, const PetioleSegment& seg, const BendOptions& o) {
  const double r = s.particle_radius, L = o.span;
  const Material pet = specimen_material(s, seg);
  const double e_star = dem::effective_modulus(pet, s.steel);
  const double f_max = 48.0 * res.bond_bending_stiffness / (L * L * L) * res.max_deflection;
  const double travel = res.max_deflection + hertz_indentation(f_max, e_star, r) + hertz_indentation(0.5 * f_max, e_star, r);
  const double v_qs = travel / (o.loading_periods * res.first_period);
  res.simulated_speed = std::max(o.rig_speed, v_qs);
  return travel / res.simulated_speed;
}

/// World indices of the rig: materials, then the two supports and the nose.
struct BendRig {
  int petiole = -1, steel = -1, support_steel = -1;
  int support_left = -1, support_right = -1, nose = -1;
};

/// Materials and interactions (the supports have their own steel, so their friction can differ from
/// the nose's), then the segment's spheres and bonds.
BendRig add_specimen(dem::World& w, const BendSetup& s, const PetioleSegment& seg, const BendOptions& o) {
  BendRig rig;
  rig.petiole = w.add_material(specimen_material(s, seg));
  rig.steel = w.add_material(s.steel);
  Material support_steel = s.steel;
  support_steel.name = "steel_support";
  rig.support_steel = w.add_material(support_steel);
  const int mp = rig.petiole, ms = rig.steel, msup = rig.support_steel;
  dem::InteractionParams ipp;
  ipp.restitution = s.petiole_petiole.restitution;
  ipp.static_friction = s.petiole_petiole.static_friction;
  ipp.rolling_friction = s.petiole_petiole.rolling_friction;
  ipp.bond = dem::BondParams{
      s.bond.normal_stiffness, s.bond.shear_stiffness, s.bond.normal_strength, s.bond.shear_strength, {}};
  dem::InteractionParams ips;
  ips.restitution = s.petiole_steel.restitution;
  ips.static_friction = s.petiole_steel.static_friction;
  ips.rolling_friction = s.petiole_steel.rolling_friction;
  dem::validate_interaction(ipp, s.source + ": petiole-petiole");
  dem::validate_interaction(ips, s.source + ": petiole-steel");
  dem::InteractionParams isup = ips;
  isup.static_friction = o.support_friction;
  isup.rolling_friction = 0.0;
  dem::validate_interaction(isup, "support_friction");
  w.interactions().set(mp, mp, ipp);
  w.interactions().set(mp, ms, ips);
  w.interactions().set(mp, msup, isup);
  for (int a : {ms, msup})
    for (int b : {ms, msup}) w.interactions().set(a, b, ips);
  for (const auto& q : seg.particles) {
    dem::SphereDef d;
    d.material = mp;
    d.radius = q.radius;
    d.contact_radius = q.contact_radius;
    d.position = q.position;
    w.add_sphere(d);
  }
  for (const auto& b : seg.bonds) w.add_bond(b.i, b.j);
  return rig;
}

/// Supports and nose: boxes 1 mm wide along the segment, each touching the sphere that reaches furthest
/// towards it (top of a support, bottom of the nose). The nose moves down at `speed`.
void add_supports_and_nose(dem::World& w, BendRig& rig, const BendSetup& s, const PetioleSegment& seg,
                           double L, double speed) {
  const double half_w = 0.5e-3, half_y = s.diameter, half_z = std::max(2.5e-3, s.particle_radius);
  auto reach = [&](double xs, int sign) {
    double z = sign < 0 ? 1e300 : -1e300;
    for (const auto& q : seg.particles) {
      const double dx = std::max(0.0, std::abs(q.position.x() - xs) - half_w);
      if (dx >= q.radius) continue;
      const double h = std::sqrt(q.radius * q.radius - dx * dx);
      z = sign < 0 ? std::min(z, q.position.z() - h) : std::max(z, q.position.z() + h);
    }
    return z;
  };
  auto box = [&](const std::string& name, double xs, double z_face, int sign) {
    dem::GeometryDef g;
    g.name = name;
    g.kind = dem::GeometryKind::box;
    g.material = sign < 0 ? rig.support_steel : rig.steel;
    g.point = dem::Vec3(xs, 0.0, z_face + sign * half_z);
    g.half_extents = dem::Vec3(half_w, half_y, half_z);
    return g;
  };
  rig.support_left = w.add_geometry(box("support_left", -0.5 * L, reach(-0.5 * L, -1), -1));
  rig.support_right = w.add_geometry(box("support_right", 0.5 * L, reach(0.5 * L, -1), -1));
  dem::GeometryDef nose_def = box("nose", 0.0, reach(0.0, +1), +1);
  nose_def.velocity_profile = {{0.0, dem::Vec3(0.0, 0.0, -speed)}};
  rig.nose = w.add_geometry(nose_def);
}

/// What the bench reads: the midspan deflection from ring centroids, interpolated along the axis and
/// measured from the start, the nose travel and the nose and support forces.
class BendGauge {
 public:
  BendGauge(const dem::World& w, const PetioleSegment& seg, const BendRig& rig, double span)
      : w_(w),
        seg_(seg),
        rig_(rig),
        L_(span),
        x0_(-0.5 * seg.length),
        ring_count_(static_cast<std::size_t>(seg.rings), 0) {
    for (int k : seg.ring) ++ring_count_[static_cast<std::size_t>(k)];
    std::vector<double> z0;
    ring_z(z0);
    s0_ = 0.5 * (at(z0, -0.5 * L_) + at(z0, 0.5 * L_)) - at(z0, 0.0);
    nose_z0_ = w.geometries()[static_cast<std::size_t>(rig.nose)].position.z();
  }

  BendSample sample() {
    BendSample b;
    ring_z(z_);
    const auto& g = w_.geometries();
    const auto nose = static_cast<std::size_t>(rig_.nose);
    b.time = w_.time();
    b.nose_travel = nose_z0_ - g[nose].position.z();
    b.deflection = 0.5 * (at(z_, -0.5 * L_) + at(z_, 0.5 * L_)) - at(z_, 0.0) - s0_;
    b.force = g[nose].force.z();
    b.support_force = -(g[static_cast<std::size_t>(rig_.support_left)].force.z() +
                        g[static_cast<std::size_t>(rig_.support_right)].force.z());
    const dem::Energies e = w_.energies();
    b.kinetic = e.kinetic();
    b.elastic = e.elastic();
    b.broken_bonds = w_.bond_counts().broken;
    return b;
  }

 private:
  void ring_z(std::vector<double>& z) const {
    const int n = static_cast<int>(seg_.particles.size());
    z.assign(static_cast<std::size_t>(seg_.rings), 0.0);
    const auto& x = w_.particles().x;
    for (int i = 0; i < n; ++i)
      z[static_cast<std::size_t>(seg_.ring[static_cast<std::size_t>(i)])] +=
          x[static_cast<std::size_t>(i)].z();
    for (int k = 0; k < seg_.rings; ++k)
      z[static_cast<std::size_t>(k)] /= ring_count_[static_cast<std::size_t>(k)];
  }
  double at(const std::vector<double>& z, double x) const {
    const double u = std::clamp((x - x0_) / seg_.pitch, 0.0, static_cast<double>(seg_.rings - 1));
    const int k = std::min(static_cast<int>(std::floor(u)), seg_.rings - 2);
    const double f = u - k;
    return (1.0 - f) * z[static_cast<std::size_t>(k)] + f * z[static_cast<std::size_t>(k + 1)];
  }

  const dem::World& w_;
  const PetioleSegment& seg_;
  BendRig rig_;
  double L_, x0_;
  std::vector<int> ring_count_;
  std::vector<double> z_;
  double s0_ = 0.0, nose_z0_ = 0.0;
};

/// Loads in chunks of steps, one sample after each, until the midspan reaches the test's deflection
/// or the segment has failed (bonds broken and the load halved); ten planned loading times without
/// getting there means the nose sinks into the segment instead of bending it.
void load_segment(dem::World& w, BendGauge& gauge, BendResult& res, const BendOptions& o, double planned) {
  const long planned_steps = static_cast<long>(std::ceil(planned / res.time_step));
  const long every = std::max(1L, planned_steps / std::max(o.samples, 10));
  const double t_cap = 10.0 * planned;
  for (;;) {
    w.run_steps(every);
    res.curve.push_back(gauge.sample());
    const BendSample& b = res.curve.back();
    res.peak_force = std::max(res.peak_force, b.force);
    if (b.deflection >= res.max_deflection) break;
    if (b.broken_bonds > 0 && b.force < 0.5 * res.peak_force) break;  // the segment has failed
    if (w.time() > t_cap)
      throw StageError("bend", "the midspan deflection reached only " + num(b.deflection * 1e3) + " mm of " +
                                   num(res.max_deflection * 1e3) + " mm after " + num(w.time()) +
                                   " s of loading (nose travel " + num(b.nose_travel * 1e3) +
                                   " mm): the nose sinks into the segment instead of bending it");
  }
}

/// Eq 3 on the loading branch: the fit needs increasing deflection, so samples that do not pass the
/// largest deflection so far (ringing at the start) are left out of it.
/// The start-up transient (the nose sets the segment moving) decays as exp(-zeta omega1 t); after
/// `settle_periods` first periods it is below exp(-2 pi zeta settle) = 0.7 % of its size: the fit sees
/// the quasi-static branch only.
void fit_modulus(BendResult& res, const BendSetup& s, const BendOptions& o) {
  std::vector<double> sd, sf;
  std::vector<std::size_t> idx;
  double smax = -1e300;
  const double t_settled = o.settle_periods * res.first_period;
  for (std::size_t k = 0; k < res.curve.size(); ++k)
    if (res.curve[k].time >= t_settled && res.curve[k].deflection > smax) {
      smax = res.curve[k].deflection;
      sd.push_back(res.curve[k].deflection);
      sf.push_back(res.curve[k].force);
      idx.push_back(k);
    }
  analysis::ElasticFit fit;
  try {
    fit = analysis::fit_elastic_slope(sd, sf, "virtual bending test of " + s.petiole_name);
  } catch (const InputError& e) {
    throw StageError("bend", std::string("no elastic part in the simulated curve: ") + e.what());
  }
  res.fit_samples = idx;
  res.slope = fit.slope;
  res.r_squared = fit.r_squared;
  res.fit_first = idx[fit.first];
  res.fit_last = idx[fit.last];
  res.modulus = analysis::three_point_bending_modulus(fit.slope, o.span, res.second_moment);
  for (std::size_t k = res.fit_first; k <= res.fit_last; ++k)
    if (res.curve[k].elastic > 0.0)
      res.kinetic_to_elastic_max = std::max(res.kinetic_to_elastic_max, res.curve[k].kinetic / res.curve[k].elastic);
  const BendSample& end = res.curve.back();
  if (end.elastic > 0.0) res.kinetic_to_elastic_end = end.kinetic / end.elastic;
}

}  // namespace

BendResult run_bend_test(const BendSetup& s, const PetioleSegment& seg, const BendOptions& o) {
  check_bend_options(s, seg, o);
  BendResult res;
  res.span = o.span;
  res.segment_length = seg.length;
  res.rig_speed = o.rig_speed;
  res.max_deflection = o.max_deflection > 0.0 ? o.max_deflection : o.span / 500.0;
  res.second_moment = analysis::hollow_circle_second_moment(s.diameter, s.wall);
  res.particles = static_cast<int>(seg.particles.size());
  res.bonds = static_cast<int>(seg.bonds.size());
  set_time_scales(res, s, seg, o);
  res.time_step = stable_time_step(s, seg);
  const double planned = plan_loading(res, s, seg, o);
  // A rig faster than the quasi-static speed is simulated as it is: below kMinLoadingPeriods first
  // periods of loading, inertia shows in the curve and the modulus means nothing.
  if (planned < kMinLoadingPeriods * res.first_period) {
    const double fastest = res.simulated_speed * planned / (kMinLoadingPeriods * res.first_period);
    throw InputError("--speed",
                     "is " + num(o.rig_speed * 6e4) + " mm/min; allowed range (0, " + num(fastest * 6e4) +
                         "] mm/min for this segment: faster, the loading lasts fewer than " +
                         num(kMinLoadingPeriods) + " first bending periods and inertia shows in the curve",
                     "e.g. --speed 60 (the paper's 60 mm/min)");
  }

  dem::WorldSettings ws;
  ws.gravity = dem::Vec3::Zero();
  ws.time_step = res.time_step;
  ws.global_damping = res.damping;
  dem::World w(ws);
  BendRig rig = add_specimen(w, s, seg, o);
  add_supports_and_nose(w, rig, s, seg, o.span, res.simulated_speed);
  w.initialize();

  BendGauge gauge(w, seg, rig, o.span);
  res.curve.push_back(gauge.sample());
  load_segment(w, gauge, res, o, planned);
  res.steps = w.step_count();
  res.loading_time = w.time();
  res.broken_bonds = w.bond_counts().broken;
  fit_modulus(res, s, o);
  return res;
}

BondCalibration calibrate_bond_stiffness(const BendSetup& s, double target, const BendOptions& o, double tol) {
  if (!(target > 0.0) || !std::isfinite(target))
    throw InputError("--target-modulus", "is " + num(target) + " Pa; the target modulus must be positive",
                     "e.g. --target-modulus 1.67e8 (paper Table 1) or 16.69e6 (the paper's text)");
  BondCalibration c;
  c.target_modulus = target;
  c.tolerance = tol;
  c.bond = s.bond;
  const double ratio = s.bond.shear_stiffness / s.bond.normal_stiffness;
  const PetioleSegment seg = make_petiole_segment(s, o.segment_length);
  double sn = s.bond.normal_stiffness;
  for (int it = 0; it < 8; ++it) {
    BendSetup t = s;
    t.bond.normal_stiffness = sn;
    t.bond.shear_stiffness = sn * ratio;
    BendResult r = run_bend_test(t, seg, o);
    c.steps.push_back({sn, sn * ratio, r.modulus});
    if (std::abs(r.modulus / target - 1.0) <= tol) {
      c.bond = t.bond;
      c.final_test = std::move(r);
      return c;
    }
    // Proportional first step (E ~ c S_n), secant afterwards.
    double next = sn * target / r.modulus;
    if (c.steps.size() >= 2) {
      const CalibrationStep& a = c.steps[c.steps.size() - 2];
      const CalibrationStep& b = c.steps.back();
      const double sec = b.normal_stiffness + (target - b.modulus) * (b.normal_stiffness - a.normal_stiffness) /
                                                  (b.modulus - a.modulus);
      if (std::isfinite(sec) && sec > 0.0) next = sec;
    }
    sn = next;
  }
  throw StageError("bend", "the bond stiffness calibration did not reach " + num(target) + " Pa within " +
                               num(tol * 100.0) + " % in 8 tests (last: " + num(c.steps.back().modulus) +
                               " Pa at S_n = " + num(c.steps.back().normal_stiffness) + " N/m^3)");
}

}  // namespace plantdem::builder
