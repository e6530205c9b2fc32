// The cache key of a batch job (pull/cache_key.hpp).
#include "pull/cache_key.hpp"

#include <filesystem>
#include <ostream>
#include <sstream>

#include "plantdem/version.hpp"
#include "pull/result_cache.hpp"
#include "solver/io/sha256.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

using support::exact;

// ---- content text of the cache key --------------------------------------------------------------------

void plant_text(std::ostream& o, const Model& m) {
  for (const Material& x : m.materials)
    o << "material " << x.name << ' ' << exact(x.density) << ' ' << exact(x.youngs_modulus) << ' '
      << exact(x.poisson_ratio) << '\n';
  for (const ClumpTemplate& t : m.templates) {
    o << "template " << t.name << ' ' << t.material << ' ' << exact(t.volume) << ' ' << exact(t.mass) << ' '
      << exact(t.sphere_density) << ' ' << exact(t.sphere_volume_sum);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) o << ' ' << exact(t.inertia(i, j));
    for (const TemplateSphere& s : t.spheres)
      o << ' ' << exact(s.center.x()) << ' ' << exact(s.center.y()) << ' ' << exact(s.center.z()) << ' '
        << exact(s.radius);
    o << '\n';
  }
  const PlantData& p = m.plant;
  for (const Interaction& x : p.interactions)
    o << "interaction " << x.material_a << ' ' << x.material_b << ' ' << exact(x.restitution) << ' '
      << exact(x.static_friction) << ' ' << exact(x.rolling_friction) << '\n';
  for (const Organ& x : p.organs)
    o << "organ " << x.name << ' ' << x.material << ' ' << exact(x.volume) << ' ' << exact(x.mass) << ' '
      << exact(x.particle_mass) << ' ' << exact(x.particle_density) << ' ' << exact(x.moisture) << '\n';
  for (const PlantParticle& q : p.particles)
    o << "p " << exact(q.position.x()) << ' ' << exact(q.position.y()) << ' ' << exact(q.position.z()) << ' '
      << exact(q.radius) << ' ' << exact(q.contact_radius) << ' ' << exact(q.density) << ' ' << q.material
      << ' ' << q.organ << ' ' << q.clump << ' ' << q.clump_sphere << '\n';
  for (const ClumpInstance& c : p.clumps)
    o << "clump " << c.template_name << ' ' << c.organ << ' ' << exact(c.position.x()) << ' '
      << exact(c.position.y()) << ' ' << exact(c.position.z()) << ' ' << exact(c.orientation.w()) << ' '
      << exact(c.orientation.x()) << ' ' << exact(c.orientation.y()) << ' ' << exact(c.orientation.z())
      << '\n';
  for (const BondKind& k : p.bond_kinds)
    o << "kind " << k.name << ' ' << exact(k.normal_stiffness) << ' ' << exact(k.shear_stiffness) << ' '
      << exact(k.normal_strength) << ' ' << exact(k.shear_strength) << '\n';
  for (const Bond& b : p.bonds)
    o << "b " << b.i << ' ' << b.j << ' ' << exact(b.radius) << ' ' << b.kind << '\n';
}

void effects_text(std::ostream& o, const std::vector<EffectSetting>& list) {
  for (const EffectSetting& e : list) {
    o << "effect " << e.name;
    for (const auto& [k, v] : e.params) o << ' ' << k << '=' << exact(v);
    o << '\n';
  }
}

/// Every field of the spec that shapes the sensor series (not the run folder, threads, snapshots,
/// checkpoints or the resume test switches).
void spec_text(std::ostream& o, const PullSpec& s) {
  o << "spec " << exact(s.speed) << ' ' << clamp_mode_name(s.mode) << ' ' << exact(s.clamp_force) << ' '
    << exact(s.clamp_speed) << " plates " << exact(s.plates.width) << ' ' << exact(s.plates.height) << ' '
    << exact(s.plates.thickness) << ' ' << exact(s.plates.bottom) << ' ' << exact(s.plates.gap) << ' '
    << exact(s.touch_force) << ' ' << exact(s.eta_tolerance) << ' ' << exact(s.eta_window) << ' '
    << exact(s.servo_gain) << ' ' << exact(s.clearance) << ' ' << exact(s.hang_time) << ' '
    << exact(s.max_time) << ' ' << exact(s.sample_interval) << '\n';
  effects_text(o, s.effects);
}

void cfg_text(std::ostream& o, const BinConfig& c) {
  const SoilSpec& s = c.soil;
  const SettleSpec& st = c.settle;
  o << "bin " << c.name << " trough " << exact(c.trough.length) << ' ' << exact(c.trough.width) << ' '
    << exact(c.trough.height) << " soil " << s.count << ' ' << exact(s.fill_depth) << ' '
    << exact(s.radius_min) << ' ' << exact(s.radius_max) << ' ' << exact(s.moisture) << ' '
    << exact(s.contact.surface_energy) << ' ' << exact(s.contact.bond_stiffness) << ' '
    << exact(s.contact.bond_strength) << ' ' << s.seed << " settle " << exact(st.damping) << ' '
    << exact(st.kinetic_ratio) << ' ' << exact(st.min_time) << ' ' << exact(st.max_time) << ' '
    << exact(st.check_interval) << ' ' << exact(st.packing) << ' ' << exact(st.surface_tolerance) << ' '
    << exact(st.shift_speed) << ' ' << st.max_shifts << ' ' << st.rolling_friction << ' '
    << exact(c.rayleigh_fraction) << ' ' << exact(c.bond_step_fraction) << '\n';
  // Appended only when on, so the keys of pulls without them are unchanged.
  if (c.zone.enabled) o << "zone " << exact(c.zone.wake_diameters) << ' ' << exact(c.zone.wake_speed) << '\n';
  if (c.subcycle_bonds) o << "subcycle_bonds\n";
  if (c.soil_step) o << "soil_step\n";
  if (c.pull_rayleigh_fraction > 0.0) o << "pull_rayleigh_fraction " << exact(c.pull_rayleigh_fraction) << '\n';
  if (c.bonded_contact == dem::BondedContact::none) o << "bonded_contact none\n";
}

/// The engine build: SHA-256 of the running executable. The version string alone does not change when
/// the engine's code does, and a pull cached by another build may differ from what this one computes.
const std::string& engine_build() {
  static const std::string id = [] {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("unknown-build") : io::sha256_file(exe);
  }();
  return id;
}

}  // namespace

std::string job_key(const Model& plant, const PreparedJob& p, const Variant& v) {
  std::ostringstream o;
  o << kCacheFormat << ' ' << kCacheVersion << ' ' << kVersion << ' ' << engine_build() << '\n';
  plant_text(o, plant);
  effects_text(o, plant.effects);
  o << "variant " << variant_key(v) << '\n';
  spec_text(o, p.spec);
  cfg_text(o, p.cfg);
  o << "bed " << p.bed << '\n';
  return io::sha256_text(o.str());
}

std::string job_key(const Model& plant, const SimJob& job, const SimOptions& opt) {
  const PreparedJob p = prepare_job(plant, "model", job, opt);
  return job_key(plant, p, job.variant);
}

}  // namespace plantdem::pull
