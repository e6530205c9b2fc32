// The clamp-and-pull run, phase by phase; see pull_run.hpp for the order and protocol.hpp for the
// protocol, the sensors and the checks.
#include "pull/pull_run.hpp"

#include <algorithm>
#include <cmath>

#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

using support::format_number;

// Numbers in the pull's messages: four significant digits.
std::string num(double v) { return format_number("%.4g", v); }

dem::WorldSettings world_settings(const Model& plant, const BinConfig& cfg) {
  dem::WorldSettings ws;
  ws.rayleigh_fraction = cfg.pull_rayleigh_fraction > 0.0 ? cfg.pull_rayleigh_fraction : cfg.rayleigh_fraction;
  ws.bond_step_fraction = cfg.bond_step_fraction;
  ws.subcycle_bonds = cfg.subcycle_bonds;
  ws.bonded_contact = cfg.bonded_contact;
  if (cfg.soil_step) {
    // The settle world's step; the bonds take substeps within their own limit.
    ws.time_step = soil_time_step(plant, cfg);
    ws.subcycle_bonds = true;
  }
  return ws;
}

double lowest_underground(const Model& m) {
  double lo = 0.0;
  for (const PlantParticle& q : m.plant.particles) lo = std::min(lo, q.position.z() - q.radius);
  return lo;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Set-up

Pull::Pull(const Model& plant, const SettledBed& bed, const BinConfig& cfg, const PullSpec& spec,
           const std::string& model_where, const Progress& progress)
    : plant_(plant),
      bed_(bed),
      cfg_(cfg),
      spec_(spec),
      model_where_(model_where),
      progress_(progress),
      ps_(spec.plates),
      site_(clamp_site(plant, spec.plates)),
      off_(bed.plant_offset),
      surface_(bed.plant_offset.z()),
      w_(world_settings(plant, cfg)) {
  w_.set_threads(spec.threads);
  res_.spec = spec;
  res_.config = cfg.name;
  res_.surface = bed.plant_offset.z();
  mats_ = setup_materials(w_, plant, cfg.soil.contact, model_where);
  res_.notes = mats_.notes;
  add_trough_walls(w_, cfg.trough, mats_.steel);
  add_plates();
  add_plant_and_soil();
  bond_soil_to_plant();
  if (cfg.zone.enabled) {
    double dsum = 0.0;
    for (double r : bed.r) dsum += 2.0 * r;
    const double d = bed.r.empty() ? 0.0 : dsum / static_cast<double>(bed.r.size());
    w_.set_active_zone({{mats_.soil}, cfg.zone.wake_diameters * d, cfg.zone.wake_speed});
  }
  w_.initialize();
  ledger_.attach(w_);
  res_.dt = w_.dt();
  res_.rayleigh = w_.rayleigh_step();
  res_.bond_step = w_.bond_step();
  set_up_monitors();
  // Effects (pull/effect_hooks.hpp): the plant's and the spec's, each through its hook; none: no hook.
  hooks_ = EffectHooks(pull_effects(plant, spec.effects), hook_site(), w_);
  if (!hooks_.empty()) res_.notes.push_back("effects: " + hooks_.key());
  const dem::Particles& P = w_.particles();
  for (int i : group_) group_mass_ += P.m[i];
  res_.particles_start = P.size();
  res_.mass_start = total_mass();
  res_.plant_mass = plant_mass();

  depth_ = -lowest_underground(plant) + spec.clearance;
  t_approach_ = ps_.gap / spec.clamp_speed;
  // The derived time limit comes in two parts: the approach and the clamp, which may close the plates
  // over half the section (a soft bundle squeezes far before it holds a set force), plus a second; then,
  // from the rise on (start_rise), a second of clamping while rising, three times the depth at the
  // pull speed, and the hang.
  max_time_ = spec.max_time > 0.0 ? spec.max_time
                                  : t_approach_ + 0.5 * (site_.xmax - site_.xmin) / spec.clamp_speed + 1.0;
  set_up_slip_window();
  next_sample_ = spec.sample_interval;
  snapshots_ = !spec.run_dir.empty() && spec.snapshot_interval > 0.0;
  next_snapshot_ = spec.snapshot_interval;
  next_checkpoint_ = spec.checkpoint_interval;
  min_gap_ = 0.1 * (site_.xmax - site_.xmin);
}

// Two steel boxes centred on the petiole section in y, `gap` clear of it on each side in x, their bottom
// edge `bottom` above the soil; closing at clamp_speed, or servo-driven to the clamp force.
void Pull::add_plates() {
  const double zc = surface_ + ps_.bottom + 0.5 * ps_.height;
  const double yc = off_.y() + site_.yc;
  const double x_left = off_.x() + site_.xmin - ps_.gap - 0.5 * ps_.thickness;
  const double x_right = off_.x() + site_.xmax + ps_.gap + 0.5 * ps_.thickness;
  const double gain =
      spec_.servo_gain > 0.0 ? spec_.servo_gain : spec_.clamp_speed / (0.25 * spec_.clamp_force);
  for (int side = 0; side < 2; ++side) {
    dem::GeometryDef g;
    g.name = side == 0 ? "plate_left" : "plate_right";
    g.kind = dem::GeometryKind::box;
    g.material = mats_.steel;
    g.point = Vec3(side == 0 ? x_left : x_right, yc, zc);
    g.half_extents = Vec3(0.5 * ps_.thickness, 0.5 * ps_.width, 0.5 * ps_.height);
    const Vec3 inward = side == 0 ? Vec3(Vec3::UnitX()) : Vec3(-Vec3::UnitX());
    if (spec_.mode == ClampMode::fixed_force)
      g.servo = dem::Servo{inward, spec_.clamp_force, gain, spec_.clamp_speed, 0.0, 1e300};
    else
      g.velocity_profile = {{0.0, spec_.clamp_speed * inward}};
    plate_[side] = w_.add_geometry(g);
  }
  z_plate0_ = zc;
}

// The plant with its own bonds, then the soil spheres of the settled bed.
void Pull::add_plant_and_soil() {
  for (const BondKind& k : plant_.plant.bond_kinds) ledger_.add_kind(k.name);
  soil_corm_ = ledger_.add_kind("soil_corm");
  soil_petiole_ = ledger_.add_kind("soil_petiole");
  pidx_ = add_plant(w_, plant_, mats_, off_, false, model_where_);
  for (const Bond& b : plant_.plant.bonds) ledger_.add(pidx_[b.i], pidx_[b.j], b.kind);
  first_soil_ = w_.particles().size();
  for (size_t i = 0; i < bed_.x.size(); ++i) {
    dem::SphereDef d;
    d.material = mats_.soil;
    d.radius = bed_.r[i];
    d.contact_radius = soil_contact_radius(plant_, cfg_.soil, bed_.r[i]);
    d.position = bed_.x[i];
    w_.add_sphere(d);
  }
  nsoil_ = static_cast<int>(bed_.x.size());
  res_.soil_particles = nsoil_;
  res_.plant_particles = static_cast<int>(pidx_.size());
}

// The soil-plant bonds (paper 2.3.1: formed once the bed has settled): every soil sphere whose contact
// radius overlaps a plant particle's, found on the soil sorted by height.
void Pull::bond_soil_to_plant() {
  const dem::Particles& p = w_.particles();
  std::vector<int> order(static_cast<size_t>(nsoil_));
  for (int k = 0; k < nsoil_; ++k) order[static_cast<size_t>(k)] = first_soil_ + k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.x[a].z() < p.x[b].z(); });
  double rc_soil_max = 0.0;
  for (int k : order) rc_soil_max = std::max(rc_soil_max, p.rc[k]);
  for (size_t m = 0; m < pidx_.size(); ++m) {
    const int i = pidx_[m];
    const double reach = p.rc[i] + rc_soil_max;
    auto it = std::lower_bound(order.begin(), order.end(), p.x[i].z() - reach,
                               [&](int a, double z) { return p.x[a].z() < z; });
    for (; it != order.end() && p.x[*it].z() < p.x[i].z() + reach; ++it) {
      const int s = *it;
      const double d = (p.x[i] - p.x[s]).norm();
      if (d >= p.rc[i] + p.rc[s]) continue;
      w_.add_bond(i, s, dem::BondStart::in_contact);  // the settled soil's contact goes on beside the bond
      const bool corm = mats_.organ_kind[plant_.plant.particles[m].organ] == OrganKind::corm;
      ledger_.add(i, s, corm ? soil_corm_ : soil_petiole_);
    }
  }
}

void Pull::set_up_monitors() {
  for (int m : site_.band) group_.push_back(pidx_[m]);
  for (size_t m = 0; m < pidx_.size(); ++m)
    if (mats_.organ_kind[plant_.plant.particles[m].organ] == OrganKind::corm) corm_.push_back(pidx_[m]);
  if (corm_.empty()) corm_ = pidx_;
}

HookSite Pull::hook_site() const {
  HookSite hs;
  hs.corm = corm_;
  hs.clamp = group_;
  for (size_t m = 0; m < pidx_.size(); ++m)
    if (mats_.organ_kind[plant_.plant.particles[m].organ] == OrganKind::petiole)
      hs.petiole.push_back(pidx_[m]);
  hs.is_soil.assign(static_cast<size_t>(w_.particles().size()), 0);
  for (int k = 0; k < nsoil_; ++k) hs.is_soil[static_cast<size_t>(first_soil_ + k)] = 1;
  hs.plates = {plate_[0], plate_[1]};
  hs.plate_normals = {Vec3::UnitX(), -Vec3::UnitX()};
  for (size_t o = 0; o < mats_.organ_kind.size(); ++o)
    if (mats_.organ_kind[o] == OrganKind::petiole &&
        std::find(hs.petiole_materials.begin(), hs.petiole_materials.end(), mats_.organ_material[o]) ==
            hs.petiole_materials.end())
      hs.petiole_materials.push_back(mats_.organ_material[o]);
  hs.plate_material = mats_.steel;
  hs.surface = surface_;
  hs.sample_interval = spec_.sample_interval;
  hs.seed = cfg_.soil.seed;
  return hs;
}

void Pull::set_up_slip_window() {
  window_ = std::max(1, static_cast<int>(std::lround(spec_.eta_window / w_.dt())));
  win_.plate.assign(static_cast<size_t>(window_), 0.0);
  win_.plant.assign(static_cast<size_t>(window_), 0.0);
}

// ---------------------------------------------------------------------------------------------------
// Start, the step loop and the end

PullResult Pull::run() {
  if (spec_.resume)
    resume_from_checkpoint();
  else
    start_fresh();
  say("pull " + num(spec_.speed) + " m/s (" + clamp_mode_name(spec_.mode) +
      "): " + std::to_string(w_.particles().size()) + " particles (" + std::to_string(nsoil_) + " soil), " +
      std::to_string(ledger_.size()) + " bonds (" + std::to_string(bonds_soil_) + " soil-plant), dt " +
      num(w_.dt()) + " s");
  wall0_ = std::chrono::steady_clock::now();
  t_wall0_ = w_.time();
  last_say_ = wall0_;
  while (step()) {
  }
  if (res_.stopped_at_rise) {  // the shared part of a sweep: its checkpoint and run.h5.tmp are the result
    res_.steps = w_.step_count();
    res_.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    return std::move(res_);
  }
  finish();
  return std::move(res_);
}

std::string Pull::title() const {
  return "pull " + num(spec_.speed) + " m/s " + clamp_mode_name(spec_.mode) + " (" + cfg_.name + ")";
}

void Pull::start_fresh() {
  if (!spec_.run_dir.empty()) {
    out_ = std::make_unique<io::RunOutput>(io::RunOutput::create(spec_.run_dir, channels(), title(), w_.dt()));
    label_organs();
  }
  record_sample(false);
  if (snapshots_) {
    out_->snapshot(w_);
    last_snapshot_step_ = w_.step_count();
  }
  bonds_soil_ = soil_intact();
}

// run.h5's snapshots carry each particle's organ (the model's PlantParticle::organ; soil: the organ
// count, named "soil").
void Pull::label_organs() {
  std::vector<std::string> organ_names;
  for (const Organ& o : plant_.plant.organs) organ_names.push_back(o.name);
  organ_names.push_back("soil");
  std::vector<int> organ(static_cast<size_t>(w_.particles().size()),
                         static_cast<int>(plant_.plant.organs.size()));
  for (size_t m = 0; m < pidx_.size(); ++m)
    organ[static_cast<size_t>(pidx_[m])] = plant_.plant.particles[m].organ;
  out_->set_particle_label("organ", std::move(organ), std::move(organ_names));
}

// One engine step and what follows it; false once the run is over.
bool Pull::step() {
  hooks_.before_step(w_);
  w_.step();
  ledger_.after_step(w_);
  const double t = w_.time();
  const Vec3 fl = plate_force(0), fr = plate_force(1);
  const double f_c = 0.5 * (-fl.x() + fr.x());
  const double v_plate = w_.geometries()[plate_[0]].velocity.z();
  const double v_plant = plant_speed();
  read_slip_ratio(v_plate, v_plant);
  add_to_sums(fl, fr, f_c, v_plate, v_plant);
  switch (phase_) {
    case Phase::approach:
      approach(t, fl, fr, f_c);
      break;
    case Phase::slip:
      clamp(t, f_c);
      break;
    case Phase::pulling:
    case Phase::hanging:
      break;
  }
  snapshot_if_due(t);
  if (t + 1e-12 >= next_sample_) {
    if (cfg_.zone.enabled && nsoil_ > 0) {
      zone_awake_ += 1.0 - static_cast<double>(w_.asleep_count()) / nsoil_;
      ++zone_samples_;
    }
    if (!sample(t)) return false;
  }
  checkpoint_if_due(t);
  if (spec_.stop_at_rise && phase_ != Phase::approach) {
    save_checkpoint();
    res_.stopped_at_rise = true;
    return false;
  }
  return true;
}

void Pull::finish() {
  if (out_) {
    if (snapshots_ && last_snapshot_step_ != w_.step_count()) out_->snapshot(w_);  // the final state
    out_->finish();
  }
  res_.steps = w_.step_count();
  if (cfg_.soil_step)
    res_.notes.push_back("step from the soil: " + num(w_.dt()) + " s, " +
                         num(100.0 * w_.dt() / w_.rayleigh_step()) + " % of the smallest sphere's Rayleigh step");
  if (cfg_.pull_rayleigh_fraction > 0.0)
    res_.notes.push_back("the pull's Rayleigh share: step " + num(w_.dt()) + " s, " +
                         num(100.0 * w_.dt() / w_.rayleigh_step()) + " % of the smallest sphere's Rayleigh step (" +
                         num(100.0 * cfg_.pull_rayleigh_fraction) + " % asked), " +
                         num(w_.dt() / w_.bond_step()) + " of the critical bond step");
  if (w_.substeps() > 1)
    res_.notes.push_back("bond substeps: " + std::to_string(w_.substeps()) + " per step of " + num(w_.dt()) + " s");
  res_.notes.push_back("neighbour lists built " + std::to_string(w_.rebuild_count()) + " times (skin " +
                       num(w_.skin() * 1e3) + " mm)");
  if (cfg_.zone.enabled && zone_samples_ > 0)
    res_.notes.push_back("active zone: " + num(100.0 * zone_awake_ / static_cast<double>(zone_samples_)) +
                         " % of the soil awake on average over the samples (wake distance " +
                         num(cfg_.zone.wake_diameters) + " soil diameters, wake speed " +
                         num(cfg_.zone.wake_speed) + " m/s)");
  res_.wall_seconds =
      spec_.shared_wall_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  tally_bonds();
  weigh_hanging_load();
  check_bookkeeping();
}

void Pull::tally_bonds() {
  res_.ledger_consistent = ledger_.consistent();
  if (!ledger_.consistent())
    res_.notes.push_back("bond ledger differs from the engine's broken-bond total from t = " +
                         num(ledger_.mismatch_time()) + " s: per-kind counts are unreliable");
  for (int k = 0; k < ledger_.kinds(); ++k)
    res_.bonds.push_back({ledger_.kind_name(k), ledger_.intact(k) + ledger_.broken(k), ledger_.broken(k)});
}

// Hanging weight: the plant plus the soil rising with it at the end; F_L over the hang's last 40 %.
void Pull::weigh_hanging_load() {
  const dem::Particles& P = w_.particles();
  res_.carried_soil_mass = 0.0;
  for (int k = 0; k < nsoil_; ++k) {
    const int i = first_soil_ + k;
    if (P.x[i].z() - P.r[i] > surface_ && P.v[i].z() > 0.5 * spec_.speed) {
      res_.carried_soil_mass += P.m[i];
      ++res_.carried_soil;
    }
  }
  res_.hanging_weight = 9.81 * (res_.plant_mass + res_.carried_soil_mass);
  if (!res_.detached) return;
  const double from = res_.samples.back().t - 0.4 * spec_.hang_time;
  double sum = 0.0;
  int n = 0;
  for (const Sample& s : res_.samples)
    if (s.t >= from) {
      sum += s.f_l1 + s.f_l2;
      ++n;
    }
  res_.f_l_hang = n > 0 ? sum / n : 0.0;
}

// Bookkeeping: nothing lost or created.
void Pull::check_bookkeeping() {
  const dem::Particles& P = w_.particles();
  res_.particles_end = P.size();
  res_.mass_end = total_mass();
  const TroughSpec& t = cfg_.trough;
  for (int i = 0; i < P.size(); ++i) {
    const Vec3& x = P.x[i];
    if (!std::isfinite(x.squaredNorm()) || x.x() < -P.r[i] || x.x() > t.length + P.r[i] || x.y() < -P.r[i] ||
        x.y() > t.width + P.r[i] || x.z() < -P.r[i])
      ++res_.particles_outside;
  }
  const dem::Energies e = w_.energies();
  res_.energy_kinetic_end = e.kinetic();
  res_.energy_elastic_end = e.elastic();
}

// ---------------------------------------------------------------------------------------------------
// Sensors

Vec3 Pull::plate_force(int side) const { return w_.geometries()[plate_[side]].force; }

// V_plant: the mass-weighted mean z velocity of the petiole particles between the plates.
double Pull::plant_speed() const {
  const dem::Particles& P = w_.particles();
  double v_plant = 0.0;
  for (int i : group_) v_plant += P.m[i] * P.v[i].z();
  v_plant /= group_mass_;
  return v_plant;
}

// eta = V_plate / V_plant over the running window; 0 before the plates rise, V_plant floored at
// V_plate / 100 while the plant is still.
void Pull::read_slip_ratio(double v_plate, double v_plant) {
  win_.sum_plate += v_plate - win_.plate[static_cast<size_t>(win_.pos)];
  win_.sum_plant += v_plant - win_.plant[static_cast<size_t>(win_.pos)];
  win_.plate[static_cast<size_t>(win_.pos)] = v_plate;
  win_.plant[static_cast<size_t>(win_.pos)] = v_plant;
  win_.pos = (win_.pos + 1) % window_;
  win_.fill = std::min(win_.fill + 1, window_);
  const double mp = win_.sum_plate / win_.fill, mq = win_.sum_plant / win_.fill;
  eta_ = mp > 0.0 ? mp / std::max(mq, 0.01 * mp) : 0.0;
}

void Pull::add_to_sums(const Vec3& fl, const Vec3& fr, double f_c, double v_plate, double v_plant) {
  acc_.fl1 += -fl.z();
  acc_.fl2 += -fr.z();
  acc_.fc += f_c;
  acc_.eta += eta_;
  acc_.vp += v_plate;
  acc_.vq += v_plant;
  ++acc_.n;
}

double Pull::corm_bottom() const {
  const dem::Particles& P = w_.particles();
  double lo = 1e300;
  for (int i : corm_) lo = std::min(lo, P.x[i].z() - P.r[i]);
  return lo - surface_;
}

int Pull::soil_intact() const { return ledger_.intact(soil_corm_) + ledger_.intact(soil_petiole_); }

// Intact soil-plant bonds whose soil sphere is still in the bed (centre below the surface): the plant is
// out when none is left. Bonded soil lifted with the corm is carried soil, not an anchor.
int Pull::anchoring() const {
  const dem::Particles& P = w_.particles();
  int c = 0;
  for (int b = 0; b < ledger_.size(); ++b) {
    const int k = ledger_.bond_kind(b);
    if ((k != soil_corm_ && k != soil_petiole_) || ledger_.is_broken(b)) continue;
    const int s = std::max(ledger_.bond_i(b), ledger_.bond_j(b));  // soil spheres come after the plant
    if (P.x[s].z() < surface_) ++c;
  }
  return c;
}

double Pull::total_mass() const {
  const dem::Particles& P = w_.particles();
  double m = 0.0;
  for (int i = 0; i < P.size(); ++i)
    if (P.body[i] < 0) m += P.m[i];
  for (int b = 0; b < w_.bodies().size(); ++b) m += w_.bodies().m[b];
  return m;
}

double Pull::plant_mass() const {
  const dem::Particles& P = w_.particles();
  double m = 0.0;
  for (int b = 0; b < w_.bodies().size(); ++b) m += w_.bodies().m[b];
  for (int i : pidx_)
    if (P.body[i] < 0) m += P.m[i];
  return m;
}

// ---------------------------------------------------------------------------------------------------
// Phases

// Both plates move at (±vx, vz): the left one closes along +x, the right one along -x.
void Pull::set_plates(double vx, double vz) {
  for (int side = 0; side < 2; ++side) {
    auto& g = w_.geometries_mutable()[plate_[side]];
    const double sign = side == 0 ? 1.0 : -1.0;
    g.def.velocity_profile = {{0.0, Vec3(sign * vx, 0.0, vz)}};
  }
}

// Distance between the plates' inner faces, as the closing check measures it.
double Pull::closing_gap() const {
  const auto& g = w_.geometries();
  return (g[plate_[1]].position.x() - g[plate_[0]].position.x()) - ps_.thickness;
}

// The plates close until both touch (until_no_slip) or, servo-driven, until they hold the clamp force
// (fixed_force); then the rise starts. Plates that close past a tenth of the section never touched it.
void Pull::approach(double t, const Vec3& fl, const Vec3& fr, double f_c) {
  const bool touching = -fl.x() > spec_.touch_force && fr.x() > spec_.touch_force;
  if (touching && res_.t_touch < 0) res_.t_touch = t;
  const bool start =
      spec_.mode == ClampMode::until_no_slip ? touching : f_c >= 0.98 * spec_.clamp_force && touching;
  if (start) start_rise(t);
  const double gap_now = closing_gap();
  if (gap_now < min_gap_)
    throw StageError("pull",
                     "the plates closed to " + num(gap_now * 1e3) + " mm without both touching the petiole");
}

// Plates and platform rise at the pull speed; in until_no_slip mode the plates keep closing (the clamp
// phase), in fixed_force mode they hold the set force. The slip-ratio window starts afresh.
void Pull::start_rise(double t) {
  res_.t_pull_start = t;
  if (spec_.max_time <= 0.0) max_time_ = rise_time_limit(t);
  phase_ = spec_.mode == ClampMode::until_no_slip ? Phase::slip : Phase::pulling;
  if (spec_.mode == ClampMode::fixed_force) res_.f_c_slip_stop = spec_.clamp_force;
  set_plates(spec_.mode == ClampMode::until_no_slip ? spec_.clamp_speed : 0.0, spec_.speed);
  win_.fill = 0;
  win_.sum_plate = win_.sum_plant = 0.0;
  std::fill(win_.plate.begin(), win_.plate.end(), 0.0);
  std::fill(win_.plant.begin(), win_.plant.end(), 0.0);
}

// The time limit from a rise that starts at t: 1 s, three times the depth at the pull speed, the hang.
double Pull::rise_time_limit(double t) const { return t + 1.0 + 3.0 * depth_ / spec_.speed + spec_.hang_time; }

// Clamping while rising (until_no_slip, paper 3.2): the plates close until the slip ratio over a full
// window has fallen to 1 within the tolerance.
void Pull::clamp(double t, double f_c) {
  const double gap_now = closing_gap();
  if (gap_now < min_gap_)
    throw StageError("pull", "the plates closed to " + num(gap_now * 1e3) +
                                 " mm and the petiole still slips (eta " + num(eta_) + ")");
  if (win_.fill == window_ && eta_ <= 1.0 + spec_.eta_tolerance) stop_closing(t, f_c);
}

// The plates stop closing: the petiole no longer slips, F_C at this moment is the clamp force, and the
// plates only rise from now on (the pull).
void Pull::stop_closing(double t, double f_c) {
  res_.t_slip_stop = t;
  res_.f_c_slip_stop = f_c;
  set_plates(0.0, spec_.speed);
  phase_ = Phase::pulling;
}

// The plant is out (no soil bond left in the bed, the corm `clearance` above the surface): the pull goes
// on for hang_time so the hanging weight can be read.
void Pull::start_hang(const Sample& s) {
  res_.t_detach = s.t;
  res_.detached = true;
  phase_ = Phase::hanging;
  t_hang_end_ = s.t + spec_.hang_time;
}

// ---------------------------------------------------------------------------------------------------
// Sampling, snapshots, progress

// The sensors now: forces and speeds as means over the sample interval (`means`), or as read at this
// step (the first sample); what the load cells record after the sensor effects; positions and bonds.
Sample Pull::read_sample(bool means) {
  Sample s;
  s.t = w_.time();
  const Vec3 fl = plate_force(0), fr = plate_force(1);
  if (means && acc_.n > 0) {
    s.f_l1 = acc_.fl1 / acc_.n;
    s.f_l2 = acc_.fl2 / acc_.n;
    s.f_c = acc_.fc / acc_.n;
    s.eta = acc_.eta / acc_.n;
    s.v_plate = acc_.vp / acc_.n;
    s.v_plant = acc_.vq / acc_.n;
  } else {
    s.f_l1 = -fl.z();
    s.f_l2 = -fr.z();
    s.f_c = 0.5 * (-fl.x() + fr.x());
  }
  if (!hooks_.empty()) {  // sensor effects: what the load cells record
    ForceReading reading{s.f_l1, s.f_l2, s.f_c};
    hooks_.on_sample(reading);
    s.f_l1 = reading.f_l1;
    s.f_l2 = reading.f_l2;
    s.f_c = reading.f_c;
  }
  const auto& g = w_.geometries();
  s.rise = g[plate_[0]].position.z() - z_plate0_;
  s.gap =
      (g[plate_[1]].position.x() - 0.5 * ps_.thickness) - (g[plate_[0]].position.x() + 0.5 * ps_.thickness);
  s.corm_bottom = corm_bottom();
  s.soil_bonds = soil_intact();
  s.anchoring_bonds = anchoring();
  return s;
}

void Pull::record_sample(bool means) {
  res_.samples.push_back(read_sample(means));
  const Sample& s = res_.samples.back();
  if (out_)
    out_->append_row(
        s.t, w_.step_count(),
        {s.f_l1, s.f_l2, s.f_l1 + s.f_l2, s.f_c, s.eta, s.v_plate, s.v_plant, s.rise, s.gap, s.corm_bottom,
         static_cast<double>(s.soil_bonds), static_cast<double>(s.anchoring_bonds)});
  acc_ = SampleSums{};
}

// A sample is due at `t`: record it, follow the peak, and decide whether the plant is out, the hang over
// or the time limit reached. False once the run is over.
bool Pull::sample(double t) {
  record_sample(true);
  next_sample_ += spec_.sample_interval;
  const Sample& s = res_.samples.back();
  const double f_l = s.f_l1 + s.f_l2;
  if (f_l > res_.f_l_peak) {
    res_.f_l_peak = f_l;
    res_.t_peak = s.t;
  }
  if (phase_ == Phase::pulling && s.anchoring_bonds == 0 && s.corm_bottom > spec_.clearance) start_hang(s);
  if (phase_ == Phase::hanging && s.t >= t_hang_end_) return false;
  if (t > max_time_) {
    res_.notes.push_back("stopped at the time limit " + num(max_time_) +
                         " s before the plant was out (corm bottom " + num(s.corm_bottom * 1e3) +
                         " mm from the surface, " + std::to_string(s.anchoring_bonds) +
                         " soil bonds still reaching into the bed)");
    return false;
  }
  report_progress(t, s, f_l);
  return true;
}

void Pull::snapshot_if_due(double t) {
  if (!(snapshots_ && t + 1e-12 >= next_snapshot_)) return;
  out_->snapshot(w_);
  last_snapshot_step_ = w_.step_count();
  while (next_snapshot_ <= t + 1e-12) next_snapshot_ += spec_.snapshot_interval;
}

// A progress line every 2 s of wall time, with the wall time left estimated from the simulated time left.
// With a clamp force to reach, the squeeze after the plates touch lasts as long as the plant takes to
// hold that force (1.6 s for the paper's plant): its end is not known, so the line says "squeeze" and
// gives the time left after it as a lower bound.
void Pull::report_progress(double t, const Sample& s, double f_l) {
  const auto now = std::chrono::steady_clock::now();
  if (!(std::chrono::duration<double>(now - last_say_).count() > 2.0)) return;
  last_say_ = now;
  const double wall = std::chrono::duration<double>(now - wall0_).count();
  double left_sim;
  const bool squeeze = phase_ == Phase::approach && spec_.mode == ClampMode::fixed_force && t > t_approach_;
  if (squeeze)
    left_sim = depth_ / spec_.speed + spec_.hang_time;
  else if (phase_ == Phase::approach)
    left_sim = std::max(0.0, t_approach_ - t) + depth_ / spec_.speed + spec_.hang_time;
  else if (phase_ == Phase::hanging)
    left_sim = t_hang_end_ - t;
  else
    left_sim = std::max(0.0, spec_.clearance - s.corm_bottom) / spec_.speed + spec_.hang_time;
  const double eta_wall = left_sim * wall / std::max(t - t_wall0_, 1e-12);
  static const char* const phase_name[] = {"approach", "slip", "pulling", "hanging"};
  say("  [" + num(spec_.speed) + " m/s] t = " + format_number("%.3f", t) + " s " +
      (squeeze ? "squeeze to " + format_number("%.0f", spec_.clamp_force) + " N"
               : std::string(phase_name[static_cast<int>(phase_)])) +
      ": F_C " + format_number("%.1f", s.f_c) + " N, F_L " +
      format_number("%.1f", f_l) + " N, eta " + format_number("%.2f", s.eta) + ", corm bottom " +
      format_number("%.0f", s.corm_bottom * 1e3) + " mm, soil bonds " + std::to_string(s.soil_bonds) + "/" +
      std::to_string(bonds_soil_) + " (" + std::to_string(s.anchoring_bonds) + " in the bed); " +
      (squeeze ? "at least " : "about ") + format_number("%.0f", eta_wall) + " s left" +
      (squeeze ? " after the squeeze" : ""));
}

const std::vector<std::string>& Pull::channels() {
  static const std::vector<std::string> c = {
      "F_L1_N",      "F_L2_N",       "F_L_N",       "F_C_N",         "eta",          "V_plate_m_s",
      "V_plant_m_s", "plate_rise_m", "plate_gap_m", "corm_bottom_m", "soil_bonds_1", "anchoring_bonds_1"};
  return c;
}

void Pull::say(const std::string& s) const {
  if (progress_) progress_(s);
}

}  // namespace plantdem::pull
