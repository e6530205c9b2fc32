// The clamp-and-pull run; see protocol.hpp for the protocol, the sensors and the checks.
#include "pull/protocol.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <type_traits>

#include "pull/bond_ledger.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/run_output.hpp"

namespace plantdem::pull {

namespace {

std::string num(double v, const char* f = "%.4g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

constexpr double kReachOverlap = 0.10;  // overlap / radius at which the clamp force counts as unreachable

// The petiole section the plates meet, in the plant frame (z = 0 the soil surface).
struct ClampSite {
  std::vector<int> band;  // model particles in the plate band, within the plate width
  double xmin = 0.0, xmax = 0.0, yc = 0.0;
  double reachable = 0.0;  // N, smaller side's Hertz force at kReachOverlap
  double top = -1e300;     // m, highest plant point
};

ClampSite clamp_site(const Model& m, const PlateSpec& p) {
  ClampSite s;
  const auto& P = m.plant.particles;
  const double z0 = p.bottom, z1 = p.bottom + p.height;
  std::vector<int> in_band;
  double ysum = 0.0;
  for (int i = 0; i < static_cast<int>(P.size()); ++i) {
    s.top = std::max(s.top, P[i].position.z() + P[i].radius);
    if (P[i].position.z() + P[i].radius > z0 && P[i].position.z() - P[i].radius < z1) {
      in_band.push_back(i);
      ysum += P[i].position.y();
    }
  }
  if (in_band.empty()) return s;
  s.yc = ysum / static_cast<double>(in_band.size());
  s.xmin = 1e300;
  s.xmax = -1e300;
  for (int i : in_band)
    if (std::abs(P[i].position.y() - s.yc) < 0.5 * p.width + P[i].radius) {
      s.band.push_back(i);
      s.xmin = std::min(s.xmin, P[i].position.x() - P[i].radius);
      s.xmax = std::max(s.xmax, P[i].position.x() + P[i].radius);
    }
  // Hertz force of the spheres facing each plate (within one radius of the outermost) at 10 % overlap.
  const Material steel = base_material(m, "steel");
  double left = 0.0, right = 0.0;
  for (int i : s.band) {
    const PlantParticle& q = P[i];
    const Material mat = base_material(m, m.materials[q.material].name);
    const double e_star = 1.0 / ((1 - mat.poisson_ratio * mat.poisson_ratio) / mat.youngs_modulus +
                                 (1 - steel.poisson_ratio * steel.poisson_ratio) / steel.youngs_modulus);
    const double f = 4.0 / 3.0 * e_star * std::sqrt(q.radius) * std::pow(kReachOverlap * q.radius, 1.5);
    if (q.position.x() + q.radius >= s.xmax - q.radius) right += f;
    if (q.position.x() - q.radius <= s.xmin + q.radius) left += f;
  }
  s.reachable = std::min(left, right);
  return s;
}

// Checkpoint file: magic, version, then raw little-endian values (one machine's checkpoint, as World's).
constexpr char kPullCheckpointMagic[8] = {'P', 'D', 'P', 'U', 'L', 'L', 'C', 'K'};
// 2: the ledger keeps flags only; 3: the effects' identity after the header, their hook state after the world.
constexpr std::uint32_t kPullCheckpointVersion = 3;

template <class T>
void put_raw(std::ostream& o, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void get_raw(std::istream& in, T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  in.read(reinterpret_cast<char*>(&v), sizeof v);
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put_raw(o, static_cast<std::uint64_t>(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void get_vec(std::istream& in, std::vector<T>& v, const std::string& where) {
  std::uint64_t n = 0;
  get_raw(in, n);
  if (!in || n > (std::uint64_t{1} << 32)) throw InputError(where, "is truncated or corrupt", "rerun without --resume");
  v.resize(static_cast<size_t>(n));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

double lowest_underground(const Model& m) {
  double lo = 0.0;
  for (const PlantParticle& q : m.plant.particles) lo = std::min(lo, q.position.z() - q.radius);
  return lo;
}

}  // namespace

void apply_quick(PullSpec& spec) { spec.plates.gap = 0.0005; }

const char* clamp_mode_name(ClampMode m) { return m == ClampMode::fixed_force ? "fixed_force" : "until_no_slip"; }

void validate_pull(const Model& plant, const BinConfig& cfg, const PullSpec& s, const std::string& model_where) {
  validate_effects(plant.effects, s.sample_interval, model_where + " (effects)");
  validate_effects(pull_effects(plant, s.effects), s.sample_interval, "effects");
  if (!(s.speed > 0.0) || !std::isfinite(s.speed))
    throw InputError("--speed", "pull speed " + num(s.speed) + " m/s; it must be positive",
                     "give the platform's rise speed in m/s, e.g. --speed 0.3 (paper: 0.1-0.5)");
  if (!(s.clamp_speed > 0.0)) throw InputError("clamp_speed", "must be positive", "paper: 0.012 m/s");
  if (s.mode == ClampMode::fixed_force && !(s.clamp_force > 0.0 && std::isfinite(s.clamp_force)))
    throw InputError("--clamp-force", "clamp force " + num(s.clamp_force) + " N; it must be positive",
                     "give the force the plates hold in N, e.g. --clamp-force 300 (paper 3.3)");
  if (!(s.sample_interval > 0.0)) throw InputError("--sample-rate", "must be positive", "e.g. 1000 Hz");
  if (!(s.checkpoint_interval >= 0.0) || !std::isfinite(s.checkpoint_interval))
    throw InputError("--checkpoint-interval", "checkpoint interval " + num(s.checkpoint_interval) +
                     " s; it must be 0 or positive", "give the simulated time between checkpoints in s, e.g. 0.1");
  if ((s.checkpoint_interval > 0.0 || s.resume) && s.run_dir.empty())
    throw InputError("--checkpoint-interval", "checkpoints need a run folder", "pass -o RUN_DIR");
  if (s.resume && !std::filesystem::exists(std::filesystem::path(s.run_dir) / "checkpoint.bin"))
    throw InputError((std::filesystem::path(s.run_dir) / "checkpoint.bin").string(), "is missing: nothing to resume",
                     "run with --checkpoint-interval first, or leave out --resume");
  if (!(s.snapshot_interval >= 0.0) || !std::isfinite(s.snapshot_interval))
    throw InputError("--snapshot-interval", "snapshot interval " + num(s.snapshot_interval) + " s; it must be 0 or positive",
                     "give the simulated time between particle snapshots in s, e.g. 0.005, or 0 for none");
  const PlateSpec& p = s.plates;
  if (!(p.width > 0 && p.height > 0 && p.thickness > 0 && p.gap >= 0 && p.bottom > 0))
    throw InputError("plates", "width, height and thickness must be positive, the gap not negative, the bottom above the soil",
                     "paper: 100 x 50 mm plates 5 cm above the soil");
  check_plant_model(plant, model_where);
  check_plant_fits(plant, cfg, model_where);
  const ClampSite site = clamp_site(plant, p);
  if (site.band.empty())
    throw InputError("--plate-height", "the plates (" + num(p.bottom * 1e2) + "-" + num((p.bottom + p.height) * 1e2) +
                     " cm above the soil) are above the petioles, whose highest point is " + num(site.top * 1e2) +
                     " cm above the soil", "lower the plates (paper: 5-10 cm) or pull a plant with longer petioles");
  if (s.mode == ClampMode::fixed_force && s.clamp_force > site.reachable)
    throw InputError("--clamp-force", "the plates cannot reach " + num(s.clamp_force) + " N on this plant: the " +
                     "petiole spheres facing them would overlap the plates by more than " +
                     num(kReachOverlap * 100) + " % of their radius (the Hertz law's range) at about " +
                     num(site.reachable) + " N", "give at most " + num(std::floor(site.reachable)) +
                     " N, or use the until-no-slip mode (leave out --clamp-force)");
}

PullResult run_pull(const Model& plant, const SettledBed& bed, const BinConfig& cfg, const PullSpec& spec,
                    const std::string& model_where, const Progress& progress) {
  validate_pull(plant, cfg, spec, model_where);
  if (spec.threads > 0) omp_set_num_threads(spec.threads);
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  PullResult res;
  res.spec = spec;
  res.config = cfg.name;
  res.surface = bed.plant_offset.z();
  const PlateSpec& ps = spec.plates;
  const ClampSite site = clamp_site(plant, ps);
  const Vec3 off = bed.plant_offset;
  const double surface = off.z();

  dem::WorldSettings ws;
  ws.rayleigh_fraction = cfg.rayleigh_fraction;
  ws.bond_step_fraction = cfg.bond_step_fraction;
  dem::World w(ws);
  const MaterialMap mats = setup_materials(w, plant, cfg.soil.contact, model_where);
  res.notes = mats.notes;
  add_trough_walls(w, cfg.trough, mats.steel);
  // Plates: box centres in the trough frame.
  const double zc = surface + ps.bottom + 0.5 * ps.height;
  const double yc = off.y() + site.yc;
  const double x_left = off.x() + site.xmin - ps.gap - 0.5 * ps.thickness;
  const double x_right = off.x() + site.xmax + ps.gap + 0.5 * ps.thickness;
  const double gain = spec.servo_gain > 0.0 ? spec.servo_gain : spec.clamp_speed / (0.25 * spec.clamp_force);
  int plate[2];
  for (int side = 0; side < 2; ++side) {
    dem::GeometryDef g;
    g.name = side == 0 ? "plate_left" : "plate_right";
    g.kind = dem::GeometryKind::box;
    g.material = mats.steel;
    g.point = Vec3(side == 0 ? x_left : x_right, yc, zc);
    g.half_extents = Vec3(0.5 * ps.thickness, 0.5 * ps.width, 0.5 * ps.height);
    const Vec3 inward = side == 0 ? Vec3(Vec3::UnitX()) : Vec3(-Vec3::UnitX());
    if (spec.mode == ClampMode::fixed_force)
      g.servo = dem::Servo{inward, spec.clamp_force, gain, spec.clamp_speed, 0.0, 1e300};
    else
      g.velocity_profile = {{0.0, spec.clamp_speed * inward}};
    plate[side] = w.add_geometry(g);
  }

  // The plant, then the soil, then the soil-plant bonds (paper 2.3.1: formed once the bed has settled).
  BondLedger ledger;
  for (const BondKind& k : plant.plant.bond_kinds) ledger.add_kind(k.name);
  const int soil_corm = ledger.add_kind("soil_corm");
  const int soil_petiole = ledger.add_kind("soil_petiole");
  const std::vector<int> pidx = add_plant(w, plant, mats, off, false, model_where);
  for (const Bond& b : plant.plant.bonds) ledger.add(pidx[b.i], pidx[b.j], b.kind);
  const int first_soil = w.particles().size();
  for (size_t i = 0; i < bed.x.size(); ++i) {
    dem::SphereDef d;
    d.material = mats.soil;
    d.radius = bed.r[i];
    d.contact_radius = soil_contact_radius(plant, cfg.soil, bed.r[i]);
    d.position = bed.x[i];
    w.add_sphere(d);
  }
  const int nsoil = static_cast<int>(bed.x.size());
  res.soil_particles = nsoil;
  res.plant_particles = static_cast<int>(pidx.size());
  {
    const dem::Particles& p = w.particles();
    std::vector<int> order(static_cast<size_t>(nsoil));
    for (int k = 0; k < nsoil; ++k) order[static_cast<size_t>(k)] = first_soil + k;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return p.x[a].z() < p.x[b].z(); });
    double rc_soil_max = 0.0;
    for (int k : order) rc_soil_max = std::max(rc_soil_max, p.rc[k]);
    for (size_t m = 0; m < pidx.size(); ++m) {
      const int i = pidx[m];
      const double reach = p.rc[i] + rc_soil_max;
      auto it = std::lower_bound(order.begin(), order.end(), p.x[i].z() - reach,
                                 [&](int a, double z) { return p.x[a].z() < z; });
      for (; it != order.end() && p.x[*it].z() < p.x[i].z() + reach; ++it) {
        const int s = *it;
        const double d = (p.x[i] - p.x[s]).norm();
        if (d >= p.rc[i] + p.rc[s]) continue;
        w.add_bond(i, s);
        ledger.add(i, s, mats.organ_kind[plant.plant.particles[m].organ] == OrganKind::corm ? soil_corm : soil_petiole);
      }
    }
  }
  w.initialize();
  ledger.attach(w);
  res.dt = w.dt();
  res.rayleigh = w.rayleigh_step();
  res.bond_step = w.bond_step();

  // Monitors.
  const dem::Particles& P = w.particles();
  std::vector<int> group;  // petiole particles between the plates (paper Figure 8's velocity monitors)
  for (int m : site.band) group.push_back(pidx[m]);
  std::vector<int> corm;
  for (size_t m = 0; m < pidx.size(); ++m)
    if (mats.organ_kind[plant.plant.particles[m].organ] == OrganKind::corm) corm.push_back(pidx[m]);
  if (corm.empty()) corm = pidx;
  // Effects (pull/effect_hooks.hpp): the plant's and the spec's, each through its hook; none: no hook.
  EffectHooks hooks;
  {
    HookSite hs;
    hs.corm = corm;
    hs.clamp = group;
    for (size_t m = 0; m < pidx.size(); ++m)
      if (mats.organ_kind[plant.plant.particles[m].organ] == OrganKind::petiole) hs.petiole.push_back(pidx[m]);
    hs.is_soil.assign(static_cast<size_t>(P.size()), 0);
    for (int k = 0; k < nsoil; ++k) hs.is_soil[static_cast<size_t>(first_soil + k)] = 1;
    hs.plates = {plate[0], plate[1]};
    hs.plate_normals = {Vec3::UnitX(), -Vec3::UnitX()};
    for (size_t o = 0; o < mats.organ_kind.size(); ++o)
      if (mats.organ_kind[o] == OrganKind::petiole &&
          std::find(hs.petiole_materials.begin(), hs.petiole_materials.end(), mats.organ_material[o]) ==
              hs.petiole_materials.end())
        hs.petiole_materials.push_back(mats.organ_material[o]);
    hs.plate_material = mats.steel;
    hs.surface = surface;
    hs.sample_interval = spec.sample_interval;
    hs.seed = cfg.soil.seed;
    hooks = EffectHooks(pull_effects(plant, spec.effects), hs, w);
    if (!hooks.empty()) res.notes.push_back("effects: " + hooks.key());
  }
  double group_mass = 0.0;
  for (int i : group) group_mass += P.m[i];
  auto total_mass = [&]() {
    double m = 0.0;
    for (int i = 0; i < P.size(); ++i)
      if (P.body[i] < 0) m += P.m[i];
    for (int b = 0; b < w.bodies().size(); ++b) m += w.bodies().m[b];
    return m;
  };
  res.particles_start = P.size();
  res.mass_start = total_mass();
  {
    double m = 0.0;
    for (int b = 0; b < w.bodies().size(); ++b) m += w.bodies().m[b];
    for (int i : pidx)
      if (P.body[i] < 0) m += P.m[i];
    res.plant_mass = m;
  }
  auto corm_bottom = [&]() {
    double lo = 1e300;
    for (int i : corm) lo = std::min(lo, P.x[i].z() - P.r[i]);
    return lo - surface;
  };
  auto soil_intact = [&]() { return ledger.intact(soil_corm) + ledger.intact(soil_petiole); };
  // Intact soil-plant bonds whose soil sphere is still in the bed (centre below the surface): the plant is
  // out when none is left. Bonded soil lifted with the corm is carried soil, not an anchor.
  auto anchoring = [&]() {
    int c = 0;
    for (int b = 0; b < ledger.size(); ++b) {
      const int k = ledger.bond_kind(b);
      if ((k != soil_corm && k != soil_petiole) || ledger.is_broken(b)) continue;
      const int s = std::max(ledger.bond_i(b), ledger.bond_j(b));  // soil spheres come after the plant
      if (P.x[s].z() < surface) ++c;
    }
    return c;
  };
  auto plate_force = [&](int side) { return w.geometries()[plate[side]].force; };

  const double depth = -lowest_underground(plant) + spec.clearance;
  const double t_approach = ps.gap / spec.clamp_speed;
  const double max_time = spec.max_time > 0.0 ? spec.max_time
                                              : t_approach + 1.0 + 3.0 * depth / spec.speed + spec.hang_time;

  enum class Phase { approach, slip, pulling, hanging };
  Phase phase = Phase::approach;
  const char* phase_name[] = {"approach", "slip", "pulling", "hanging"};
  // Running window of the plate and plant speeds for eta.
  const int window = std::max(1, static_cast<int>(std::lround(spec.eta_window / w.dt())));
  std::vector<double> win_plate(static_cast<size_t>(window), 0.0), win_plant(static_cast<size_t>(window), 0.0);
  double sum_plate = 0.0, sum_plant = 0.0;
  int win_pos = 0, win_fill = 0;
  double eta = 0.0;
  // Sample accumulators.
  double acc_fl1 = 0, acc_fl2 = 0, acc_fc = 0, acc_eta = 0, acc_vp = 0, acc_vq = 0;
  int acc_n = 0;
  double next_sample = spec.sample_interval;
  const double z_plate0 = zc;
  // run.h5 / run.xdmf: the CSV's channels as sensor series, particle snapshots with their organ.
  std::unique_ptr<io::RunOutput> out;
  const std::vector<std::string> channels = {"F_L1_N", "F_L2_N", "F_L_N", "F_C_N", "eta", "V_plate_m_s", "V_plant_m_s",
                                             "plate_rise_m", "plate_gap_m", "corm_bottom_m", "soil_bonds_1",
                                             "anchoring_bonds_1"};
  auto label_organs = [&]() {
    std::vector<std::string> organ_names;
    for (const Organ& o : plant.plant.organs) organ_names.push_back(o.name);
    organ_names.push_back("soil");
    std::vector<int> organ(static_cast<size_t>(P.size()), static_cast<int>(plant.plant.organs.size()));
    for (size_t m = 0; m < pidx.size(); ++m) organ[static_cast<size_t>(pidx[m])] = plant.plant.particles[m].organ;
    out->set_particle_label("organ", std::move(organ), std::move(organ_names));
  };
  auto sample_now = [&](bool means) {
    Sample s;
    s.t = w.time();
    const Vec3 fl = plate_force(0), fr = plate_force(1);
    if (means && acc_n > 0) {
      s.f_l1 = acc_fl1 / acc_n;
      s.f_l2 = acc_fl2 / acc_n;
      s.f_c = acc_fc / acc_n;
      s.eta = acc_eta / acc_n;
      s.v_plate = acc_vp / acc_n;
      s.v_plant = acc_vq / acc_n;
    } else {
      s.f_l1 = -fl.z();
      s.f_l2 = -fr.z();
      s.f_c = 0.5 * (-fl.x() + fr.x());
    }
    if (!hooks.empty()) {  // sensor effects: what the load cells record
      ForceReading reading{s.f_l1, s.f_l2, s.f_c};
      hooks.on_sample(reading);
      s.f_l1 = reading.f_l1;
      s.f_l2 = reading.f_l2;
      s.f_c = reading.f_c;
    }
    const auto& g = w.geometries();
    s.rise = g[plate[0]].position.z() - z_plate0;
    s.gap = (g[plate[1]].position.x() - 0.5 * ps.thickness) - (g[plate[0]].position.x() + 0.5 * ps.thickness);
    s.corm_bottom = corm_bottom();
    s.soil_bonds = soil_intact();
    s.anchoring_bonds = anchoring();
    res.samples.push_back(s);
    if (out)
      out->append_row(s.t, w.step_count(),
                      {s.f_l1, s.f_l2, s.f_l1 + s.f_l2, s.f_c, s.eta, s.v_plate, s.v_plant, s.rise, s.gap, s.corm_bottom,
                       static_cast<double>(s.soil_bonds), static_cast<double>(s.anchoring_bonds)});
    acc_fl1 = acc_fl2 = acc_fc = acc_eta = acc_vp = acc_vq = 0.0;
    acc_n = 0;
  };
  const bool snapshots = !spec.run_dir.empty() && spec.snapshot_interval > 0.0;
  double next_snapshot = spec.snapshot_interval;
  long last_snapshot_step = -1;
  double next_checkpoint = spec.checkpoint_interval;
  double t_hang_end = 0.0;
  int bonds_soil = 0;
  auto set_plates = [&](double vx, double vz) {
    for (int side = 0; side < 2; ++side) {
      auto& g = w.geometries_mutable()[plate[side]];
      const double sign = side == 0 ? 1.0 : -1.0;
      g.def.velocity_profile = {{0.0, Vec3(sign * vx, 0.0, vz)}};
    }
  };
  const std::filesystem::path ckpt_file = std::filesystem::path(spec.run_dir) / "checkpoint.bin";
  const std::string ckpt_where = ckpt_file.string();
  // The protocol's own state, in one order for writing and reading.
  auto protocol_state = [&](auto& io_raw, auto& io_vec) {
    int ph = static_cast<int>(phase);
    io_raw(ph);
    phase = static_cast<Phase>(ph);
    io_vec(win_plate);
    io_vec(win_plant);
    io_raw(sum_plate);
    io_raw(sum_plant);
    io_raw(win_pos);
    io_raw(win_fill);
    io_raw(eta);
    io_raw(acc_fl1);
    io_raw(acc_fl2);
    io_raw(acc_fc);
    io_raw(acc_eta);
    io_raw(acc_vp);
    io_raw(acc_vq);
    io_raw(acc_n);
    io_raw(next_sample);
    io_raw(next_snapshot);
    io_raw(last_snapshot_step);
    io_raw(next_checkpoint);
    io_raw(t_hang_end);
    io_raw(bonds_soil);
    io_vec(res.samples);
    io_raw(res.t_touch);
    io_raw(res.t_pull_start);
    io_raw(res.t_slip_stop);
    io_raw(res.f_c_slip_stop);
    io_raw(res.f_l_peak);
    io_raw(res.t_peak);
    io_raw(res.t_detach);
    io_raw(res.detached);
  };
  auto write_checkpoint = [&]() {
    out->flush();  // the outputs hold at least what the checkpoint says they do
    write_atomically(ckpt_file, [&](const std::filesystem::path& tmp) {
      std::ofstream o(tmp, std::ios::binary);
      o.write(kPullCheckpointMagic, sizeof kPullCheckpointMagic);
      put_raw(o, kPullCheckpointVersion);
      put_raw(o, spec.speed);
      put_raw(o, static_cast<int>(spec.mode));
      put_raw(o, w.dt());
      put_raw(o, static_cast<std::int64_t>(P.size()));
      put_raw(o, static_cast<std::int64_t>(out->rows()));
      put_raw(o, static_cast<std::int64_t>(out->snapshots()));
      put_raw(o, static_cast<std::uint64_t>(hooks.key().size()));
      o.write(hooks.key().data(), static_cast<std::streamsize>(hooks.key().size()));
      auto r = [&](auto& v) { put_raw(o, v); };
      auto v = [&](auto& x) { put_vec(o, x); };
      protocol_state(r, v);
      ledger.save_state(o);
      w.save_state(o);
      hooks.save_state(o);
      o.close();
      if (!o) throw StageError("checkpoint", tmp.string() + ": writing failed (disk full?)");
    });
  };
  if (spec.resume) {
    std::ifstream in(ckpt_file, std::ios::binary);
    char magic[sizeof kPullCheckpointMagic] = {};
    in.read(magic, sizeof magic);
    if (!in || std::memcmp(magic, kPullCheckpointMagic, sizeof magic) != 0)
      throw InputError(ckpt_where, "is not a plantdem pull checkpoint (wrong magic bytes)",
                       "give the run folder a `plantdem pull --checkpoint-interval` wrote, or leave out --resume");
    std::uint32_t version = 0;
    double speed = 0.0, dt = 0.0;
    int mode = -1;
    std::int64_t n = 0, rows = 0, snaps = 0;
    get_raw(in, version);
    if (version != kPullCheckpointVersion)
      throw InputError(ckpt_where, "has checkpoint version " + std::to_string(version) + "; this plantdem reads " +
                       std::to_string(kPullCheckpointVersion), "resume with the plantdem that wrote it, or leave out --resume");
    get_raw(in, speed);
    get_raw(in, mode);
    get_raw(in, dt);
    get_raw(in, n);
    get_raw(in, rows);
    get_raw(in, snaps);
    if (!in || speed != spec.speed || mode != static_cast<int>(spec.mode) || dt != w.dt() || n != static_cast<std::int64_t>(P.size()))
      throw InputError(ckpt_where, "was written by another pull (speed " + num(speed) + " m/s, " + std::to_string(n) +
                       " particles, dt " + num(dt) + " s; this one: " + num(spec.speed) + " m/s, " +
                       std::to_string(P.size()) + " particles, dt " + num(w.dt()) + " s)",
                       "resume with the plant, options and bed that wrote it, or leave out --resume");
    std::uint64_t key_size = 0;
    get_raw(in, key_size);
    std::string key(static_cast<size_t>(std::min<std::uint64_t>(key_size, 1u << 20)), '\0');
    in.read(key.data(), static_cast<std::streamsize>(key.size()));
    if (!in || key != hooks.key())
      throw InputError(ckpt_where, "was written by a pull with other effects (" + (key.empty() ? std::string("none") : key) +
                       "; this one: " + (hooks.key().empty() ? std::string("none") : hooks.key()) + ")",
                       "resume with the effects that wrote it, or leave out --resume");
    auto r = [&](auto& v) { get_raw(in, v); };
    auto v = [&](auto& x) { get_vec(in, x, ckpt_where); };
    protocol_state(r, v);
    if (!in) throw InputError(ckpt_where, "is truncated (protocol state)", "rerun without --resume");
    ledger.load_state(in, ckpt_where);
    w.load_state(in);
    hooks.load_state(in, ckpt_where);
    // The plates' kinematics of the saved phase (the transitions in the loop below).
    if (phase == Phase::slip) set_plates(spec.clamp_speed, spec.speed);
    else if (phase == Phase::pulling || phase == Phase::hanging) set_plates(0.0, spec.speed);
    if (!spec.run_dir.empty()) {
      out = std::make_unique<io::RunOutput>(io::RunOutput::resume(spec.run_dir, channels, rows, snaps));
      label_organs();
    }
    say("pull " + num(spec.speed) + " m/s: resumed at t = " + num(w.time(), "%.4f") + " s (step " +
        std::to_string(w.step_count()) + ") from " + ckpt_where);
  } else {
    if (!spec.run_dir.empty()) {
      out = std::make_unique<io::RunOutput>(io::RunOutput::create(
          spec.run_dir, channels,
          std::string("pull ") + num(spec.speed) + " m/s " + clamp_mode_name(spec.mode) + " (" + cfg.name + ")", w.dt()));
      label_organs();
    }
    sample_now(false);
    if (snapshots) {
      out->snapshot(w);
      last_snapshot_step = w.step_count();
    }
    bonds_soil = soil_intact();
  }
  say("pull " + num(spec.speed) + " m/s (" + clamp_mode_name(spec.mode) + "): " + std::to_string(P.size()) +
      " particles (" + std::to_string(nsoil) + " soil), " + std::to_string(ledger.size()) + " bonds (" +
      std::to_string(bonds_soil) + " soil-plant), dt " + num(w.dt()) + " s");

  const auto wall0 = std::chrono::steady_clock::now();
  const double t_wall0 = w.time();
  auto last_say = wall0;
  const double min_gap = 0.1 * (site.xmax - site.xmin);
  while (true) {
    hooks.before_step(w);
    w.step();
    ledger.after_step(w);
    const double t = w.time();
    const Vec3 fl = plate_force(0), fr = plate_force(1);
    const double f_c = 0.5 * (-fl.x() + fr.x());
    const double v_plate = w.geometries()[plate[0]].velocity.z();
    double v_plant = 0.0;
    for (int i : group) v_plant += P.m[i] * P.v[i].z();
    v_plant /= group_mass;
    sum_plate += v_plate - win_plate[static_cast<size_t>(win_pos)];
    sum_plant += v_plant - win_plant[static_cast<size_t>(win_pos)];
    win_plate[static_cast<size_t>(win_pos)] = v_plate;
    win_plant[static_cast<size_t>(win_pos)] = v_plant;
    win_pos = (win_pos + 1) % window;
    win_fill = std::min(win_fill + 1, window);
    const double mp = sum_plate / win_fill, mq = sum_plant / win_fill;
    eta = mp > 0.0 ? mp / std::max(mq, 0.01 * mp) : 0.0;
    acc_fl1 += -fl.z();
    acc_fl2 += -fr.z();
    acc_fc += f_c;
    acc_eta += eta;
    acc_vp += v_plate;
    acc_vq += v_plant;
    ++acc_n;

    switch (phase) {
      case Phase::approach: {
        const bool touching = -fl.x() > spec.touch_force && fr.x() > spec.touch_force;
        if (touching && res.t_touch < 0) res.t_touch = t;
        const bool start = spec.mode == ClampMode::until_no_slip ? touching
                                                                 : f_c >= 0.98 * spec.clamp_force && touching;
        if (start) {
          res.t_pull_start = t;
          phase = spec.mode == ClampMode::until_no_slip ? Phase::slip : Phase::pulling;
          if (spec.mode == ClampMode::fixed_force) res.f_c_slip_stop = spec.clamp_force;
          set_plates(spec.mode == ClampMode::until_no_slip ? spec.clamp_speed : 0.0, spec.speed);
          win_fill = 0;
          sum_plate = sum_plant = 0.0;
          std::fill(win_plate.begin(), win_plate.end(), 0.0);
          std::fill(win_plant.begin(), win_plant.end(), 0.0);
        }
        const auto& g = w.geometries();
        const double gap_now = (g[plate[1]].position.x() - g[plate[0]].position.x()) - ps.thickness;
        if (gap_now < min_gap)
          throw StageError("pull", "the plates closed to " + num(gap_now * 1e3) + " mm without both touching the petiole");
        break;
      }
      case Phase::slip: {
        const auto& g = w.geometries();
        const double gap_now = (g[plate[1]].position.x() - g[plate[0]].position.x()) - ps.thickness;
        if (gap_now < min_gap)
          throw StageError("pull", "the plates closed to " + num(gap_now * 1e3) + " mm and the petiole still slips (eta " +
                           num(eta) + ")");
        if (win_fill == window && eta <= 1.0 + spec.eta_tolerance) {
          res.t_slip_stop = t;
          res.f_c_slip_stop = f_c;
          set_plates(0.0, spec.speed);
          phase = Phase::pulling;
        }
        break;
      }
      case Phase::pulling:
      case Phase::hanging:
        break;
    }

    if (snapshots && t + 1e-12 >= next_snapshot) {
      out->snapshot(w);
      last_snapshot_step = w.step_count();
      while (next_snapshot <= t + 1e-12) next_snapshot += spec.snapshot_interval;
    }
    if (t + 1e-12 >= next_sample) {
      sample_now(true);
      next_sample += spec.sample_interval;
      const Sample& s = res.samples.back();
      const double f_l = s.f_l1 + s.f_l2;
      if (f_l > res.f_l_peak) {
        res.f_l_peak = f_l;
        res.t_peak = s.t;
      }
      if (phase == Phase::pulling && s.anchoring_bonds == 0 && s.corm_bottom > spec.clearance) {
        res.t_detach = s.t;
        res.detached = true;
        phase = Phase::hanging;
        t_hang_end = s.t + spec.hang_time;
      }
      if (phase == Phase::hanging && s.t >= t_hang_end) break;
      if (t > max_time) {
        res.notes.push_back("stopped at the time limit " + num(max_time) + " s before the plant was out (corm bottom " +
                            num(s.corm_bottom * 1e3) + " mm from the surface, " + std::to_string(s.anchoring_bonds) +
                            " soil bonds still reaching into the bed)");
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_say).count() > 2.0) {
        last_say = now;
        const double wall = std::chrono::duration<double>(now - wall0).count();
        double left_sim;
        if (phase == Phase::approach) left_sim = std::max(0.0, t_approach - t) + depth / spec.speed + spec.hang_time;
        else if (phase == Phase::hanging) left_sim = t_hang_end - t;
        else left_sim = std::max(0.0, spec.clearance - s.corm_bottom) / spec.speed + spec.hang_time;
        const double eta_wall = left_sim * wall / std::max(t - t_wall0, 1e-12);
        say("  [" + num(spec.speed) + " m/s] t = " + num(t, "%.3f") + " s " + phase_name[static_cast<int>(phase)] +
            ": F_C " + num(s.f_c, "%.1f") + " N, F_L " + num(f_l, "%.1f") + " N, eta " + num(s.eta, "%.2f") +
            ", corm bottom " + num(s.corm_bottom * 1e3, "%.0f") + " mm, soil bonds " + std::to_string(s.soil_bonds) +
            "/" + std::to_string(bonds_soil) + " (" + std::to_string(s.anchoring_bonds) + " in the bed); about " + num(eta_wall, "%.0f") + " s left");
      }
    }
    if (spec.checkpoint_interval > 0.0 && t + 1e-12 >= next_checkpoint) {
      while (next_checkpoint <= t + 1e-12) next_checkpoint += spec.checkpoint_interval;
      write_checkpoint();
      if (spec.interrupt_at > 0.0 && t + 1e-12 >= spec.interrupt_at)
        throw StageError("pull", "interrupted at t = " + num(t) + " s after the checkpoint " + ckpt_where +
                         " (interrupt_at); continue with --resume");
    }
  }
  if (out) {
    if (snapshots && last_snapshot_step != w.step_count()) out->snapshot(w);  // the final state
    out->finish();
  }
  res.steps = w.step_count();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.ledger_consistent = ledger.consistent();
  if (!ledger.consistent())
    res.notes.push_back("bond ledger differs from the engine's broken-bond total from t = " +
                        num(ledger.mismatch_time()) + " s: per-kind counts are unreliable");
  for (int k = 0; k < ledger.kinds(); ++k)
    res.bonds.push_back({ledger.kind_name(k), ledger.intact(k) + ledger.broken(k), ledger.broken(k)});

  // Hanging weight: the plant plus the soil rising with it at the end; F_L over the hang's last 40 %.
  res.carried_soil_mass = 0.0;
  for (int k = 0; k < nsoil; ++k) {
    const int i = first_soil + k;
    if (P.x[i].z() - P.r[i] > surface && P.v[i].z() > 0.5 * spec.speed) {
      res.carried_soil_mass += P.m[i];
      ++res.carried_soil;
    }
  }
  res.hanging_weight = 9.81 * (res.plant_mass + res.carried_soil_mass);
  if (res.detached) {
    const double from = res.samples.back().t - 0.4 * spec.hang_time;
    double sum = 0.0;
    int n = 0;
    for (const Sample& s : res.samples)
      if (s.t >= from) {
        sum += s.f_l1 + s.f_l2;
        ++n;
      }
    res.f_l_hang = n > 0 ? sum / n : 0.0;
  }
  // Bookkeeping: nothing lost or created.
  res.particles_end = P.size();
  res.mass_end = total_mass();
  const TroughSpec& t = cfg.trough;
  for (int i = 0; i < P.size(); ++i) {
    const Vec3& x = P.x[i];
    if (!std::isfinite(x.squaredNorm()) || x.x() < -P.r[i] || x.x() > t.length + P.r[i] || x.y() < -P.r[i] ||
        x.y() > t.width + P.r[i] || x.z() < -P.r[i])
      ++res.particles_outside;
  }
  const dem::Energies e = w.energies();
  res.energy_kinetic_end = e.kinetic();
  res.energy_elastic_end = e.elastic();
  return res;
}

}  // namespace plantdem::pull
