// One DEM time step and its set-up; see world.hpp for the rationale.
#include "solver/world.hpp"

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/rigid_body.hpp"
#include "solver/timestep.hpp"
#include "support/format.hpp"

namespace plantdem::dem {

using support::format_number;
using support::num;

namespace {

std::string vec_str(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", v.x(), v.y(), v.z());
  return buf;
}

template <class T>
size_t bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

World::World(const WorldSettings& settings) : settings_(settings), gravity_(settings.gravity) {}

void World::set_threads(int n) {
  if (n < 0)
    throw InputError("threads", "is " + std::to_string(n) + "; allowed range [0, inf)",
                     "pass 0 for as many as OpenMP reports, or a positive count");
  threads_ = n;
}

void World::set_active_zone(const ActiveZone& zone) {
  if (initialized_)
    throw InputError("active_zone", "set after the world was initialised", "set it before initialize()");
  check_zone(zone);
  settings_.active_zone = zone;
}

void World::check_zone(const ActiveZone& zone) const {
  if (!(zone.wake_distance >= 0.0) || !std::isfinite(zone.wake_distance))
    throw InputError("active_zone.wake_distance", "is " + num(zone.wake_distance) + " m; allowed range [0, inf)", "");
  if (!(zone.wake_speed >= 0.0) || !std::isfinite(zone.wake_speed))
    throw InputError("active_zone.wake_speed", "is " + num(zone.wake_speed) + " m/s; allowed range [0, inf)", "");
  for (int m : zone.materials)
    if (m < 0 || m >= table_.material_count())
      throw InputError("active_zone.materials", "unknown material id " + std::to_string(m), "");
}

int World::threads() const { return threads_ > 0 ? threads_ : omp_get_max_threads(); }

int World::add_sphere(const SphereDef& s) {
  const std::string where = "particles[" + std::to_string(p_.size()) + "]";
  if (s.material < 0 || s.material >= table_.material_count())
    throw InputError(where + ".material", "unknown material id " + std::to_string(s.material), "");
  if (!(s.radius > 0.0) || !std::isfinite(s.radius))
    throw InputError(where + ".radius", "is " + num(s.radius) + " m; allowed range (0, inf)", "");
  if (s.contact_radius && !(*s.contact_radius >= s.radius))
    throw InputError(where + ".contact_radius",
                     "is " + num(*s.contact_radius) + " m; allowed range [radius, inf)",
                     "the contact radius includes the sphere");
  const double rho = table_.material(s.material).density;
  const double m = 4.0 / 3.0 * M_PI * s.radius * s.radius * s.radius * rho;
  p_.x.push_back(s.position);
  p_.v.push_back(s.velocity);
  p_.w.push_back(s.angular_velocity);
  p_.f.push_back(Vec3::Zero());
  p_.t.push_back(Vec3::Zero());
  p_.f_ext.push_back(s.external_force);
  p_.r.push_back(s.radius);
  p_.rc.push_back(s.contact_radius.value_or(s.radius));
  p_.m.push_back(m);
  p_.m_contact.push_back(m);
  const bool fixed = s.motion == Motion::prescribed;
  p_.inv_m.push_back(fixed ? 0.0 : 1.0 / m);
  p_.inv_i.push_back(fixed ? 0.0 : 1.0 / (0.4 * m * s.radius * s.radius));
  p_.material.push_back(s.material);
  p_.body.push_back(-1);
  p_.motion.push_back(s.motion);
  return p_.size() - 1;
}

int World::add_clump(const ClumpDef& c) {
  const std::string where = "clumps[" + std::to_string(b_.size()) + "] (template '" + c.shape.name + "')";
  if (c.shape.spheres.empty()) throw InputError(where, "template has no spheres", "");
  if (!(c.shape.mass > 0.0)) throw InputError(where + ".mass", "is not positive", "");
  // Principal frame of the full inertia tensor: I = V diag(I_k) V^T, V a proper rotation.
  Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (c.shape.inertia + c.shape.inertia.transpose()));
  Mat3 vmat = eig.eigenvectors();
  if (vmat.determinant() < 0.0) vmat.col(2) = -vmat.col(2);
  const Vec3 moments = eig.eigenvalues();
  if (!(moments.minCoeff() > 0.0)) throw InputError(where + ".inertia", "is not positive definite", "");
  const int body = b_.size();
  b_.x.push_back(c.position);
  b_.v.push_back(c.velocity);
  b_.q.push_back((c.orientation * Quat(vmat)).normalized());
  b_.l.push_back(Vec3::Zero());
  b_.inertia.push_back(moments);
  b_.m.push_back(c.shape.mass);
  b_.f.push_back(Vec3::Zero());
  b_.t.push_back(Vec3::Zero());
  if (b_.member_start.empty()) b_.member_start.push_back(0);
  const Mat3 rot = b_.q.back().toRotationMatrix();
  // Space angular momentum L = R I R^T w.
  b_.l.back() = rot * moments.asDiagonal() * rot.transpose() * c.angular_velocity;
  const double scale = c.contact_radius_scale.value_or(1.0);
  for (const TemplateSphere& s : c.shape.spheres) {
    const Vec3 offset = vmat.transpose() * s.center;
    SphereDef d;
    d.material = c.material;
    d.radius = s.radius;
    d.contact_radius = s.radius * scale;
    d.position = c.position + rot * offset;
    d.velocity = c.velocity + c.angular_velocity.cross(rot * offset);
    d.angular_velocity = c.angular_velocity;
    const int i = add_sphere(d);
    p_.body[i] = body;
    p_.m_contact[i] = c.shape.mass;
    b_.members.push_back(i);
    b_.member_offset.push_back(offset);
  }
  b_.member_start.push_back(static_cast<int>(b_.members.size()));
  return body;
}

int World::add_geometry(const GeometryDef& g) {
  Geometry geo;
  geo.def = g;
  if (g.kind == GeometryKind::plane) geo.def.normal = g.normal.normalized();
  geo.position = g.point;
  geo.velocity = profile_velocity(g.velocity_profile, 0.0);
  geoms_.push_back(geo);
  return static_cast<int>(geoms_.size()) - 1;
}

void World::add_bond(int i, int j, BondStart start) {
  bond_i_.push_back(i);
  bond_j_.push_back(j);
  start_.push_back(start);
}

void World::initialize() {
  const int n = p_.size();
  table_.finalize();
  // Explicit bonds: both particles must exist and their materials must have bond parameters.
  std::vector<int> bi, bj;
  std::vector<BondStart> starts;
  bi.swap(bond_i_);
  bj.swap(bond_j_);
  starts.swap(start_);
  partners_.assign(n, {});
  for (size_t k = 0; k < bi.size(); ++k) {
    const std::string where = "bonds[" + std::to_string(k) + "]";
    for (int idx : {bi[k], bj[k]})
      if (idx < 0 || idx >= n)
        throw InputError(where, "particle " + std::to_string(idx) + " does not exist (there are " +
                         std::to_string(n) + " particles, indices 0.." + std::to_string(n - 1) + ")", "");
    if (bi[k] == bj[k]) throw InputError(where, "bonds a particle to itself", "");
    const PairParams& pp = table_.pair(p_.material[bi[k]], p_.material[bj[k]]);
    if (!pp.bondable)
      throw InputError(where, "materials '" + table_.material(p_.material[bi[k]]).name + "' and '" +
                       table_.material(p_.material[bj[k]]).name + "' have no bond parameters",
                       "add a bond table to their interaction");
  }
  if (settings_.active_zone.enabled()) check_zone(settings_.active_zone);
  if (!(settings_.rayleigh_fraction > 0.0 && settings_.rayleigh_fraction <= 1.0))
    throw InputError("simulation.rayleigh_fraction",
                     "is " + num(settings_.rayleigh_fraction) + "; allowed range (0, 1]", "");
  if (!(settings_.bond_step_fraction > 0.0 && settings_.bond_step_fraction < 1.0))
    throw InputError(
        "simulation.bond_step_fraction",
        "is " + num(settings_.bond_step_fraction) +
            "; allowed range (0, 1) of the critical bond step, where Verlet is stable",
        "use the default " + format_number("%.2g", kBondStepFraction) + " or a smaller fraction");
  // Walls: every particle centre must be on the particle side of every plane and outside every box.
  for (int i = 0; i < n; ++i)
    for (const Geometry& g : geoms_) {
      const WallGap gap = wall_gap(g, p_.x[i]);
      if (gap.distance < 0.0)
        throw InputError("particles[" + std::to_string(i) + "]",
                         "centre " + vec_str(p_.x[i]) + " is outside the domain: behind/inside geometry '" +
                             g.def.name + "' by " + num(-gap.distance) + " m",
                         "move the particle or the geometry");
    }
  // Bonds with their sections and parameters (before the time step: their stiffness bounds it).
  for (size_t k = 0; k < bi.size(); ++k) {
    const int i = std::min(bi[k], bj[k]), j = std::max(bi[k], bj[k]);
    const PairParams& pp = table_.pair(p_.material[i], p_.material[j]);
    append_bond(i, j, pp);
  }
  // Time step from the smallest Rayleigh step and the critical bond step (solver/timestep.hpp).
  rayleigh_ = 1e300;
  double rmin = 1e300;
  for (int i = 0; i < n; ++i) {
    const Material& m = table_.material(p_.material[i]);
    rayleigh_ = std::min(rayleigh_, rayleigh_time_step(p_.r[i], m.density, m.youngs_modulus, m.poisson_ratio));
    rmin = std::min(rmin, p_.r[i]);
  }
  if (n == 0) {
    rayleigh_ = 1e-3;
    rmin = 1e-3;
  }
  update_bond_step();
  if (settings_.time_step > 0.0) {
    if (settings_.time_step > rayleigh_ && !settings_.force_time_step)
      throw InputError("simulation.time_step",
                       "is " + num(settings_.time_step) + " s, above the Rayleigh step " + num(rayleigh_) +
                           " s of the smallest particle",
                       "use a smaller step (the paper used 4.6 % of it) or set force_time_step = true");
    dt_ = settings_.time_step;
  } else if (settings_.subcycle_bonds) {
    dt_ = settings_.rayleigh_fraction * rayleigh_;
  } else {
    dt_ = std::min(settings_.rayleigh_fraction * rayleigh_, settings_.bond_step_fraction * bond_step_);
  }
  set_substeps();
  if (settings_.time_step > 0.0) check_bond_step("simulation.time_step");
  skin_ = settings_.skin > 0.0 ? settings_.skin : 0.5 * rmin;
  double rmax = 0.0;
  for (double r : p_.r) rmax = std::max(rmax, r);
  margin_ = skin_ + table_.max_jkr_reach(rmax);
  for (Geometry& g : geoms_) g.velocity = profile_velocity(g.def.velocity_profile, 0.0);
  initialized_ = true;
  mark_fast();
  rebuild_lists();
  if (settings_.bonded_contact == BondedContact::parallel) {
    // A pair bonded where it was placed overlapping has its contact unloaded there (it was never a
    // contact, and the full overlap's force would throw the spheres apart at the first step).
    for (size_t k = 0; k < bi.size(); ++k) {
      if (starts[k] != BondStart::placed) continue;
      const int i = std::min(bi[k], bj[k]), j = std::max(bi[k], bj[k]);
      const double overlap = p_.r[i] + p_.r[j] - (p_.x[i] - p_.x[j]).norm();
      const int slot = pairs_.find(i, j);
      if (slot >= 0 && overlap > 0.0) hist_[slot].rest_overlap = static_cast<float>(overlap);
    }
  }
  compute_forces(0.0);  // forces of the initial state: no history increment
  if (substeps_ > 1) {
    bond_forces(0.0);
    fast_pair_forces(0.0, true);
    fast_totals(0.0);
    fast_sensor_f_.assign(geoms_.size(), Vec3::Zero());
    fast_sensor_t_.assign(geoms_.size(), Vec3::Zero());
    add_fast_sensor(1.0);
    sensor_forces();  // with the fast particles' wall forces
  }
}

void World::set_substeps() {
  substeps_ = 1;
  if (settings_.subcycle_bonds && bond_step_ < 1e299) {
    // Within both limits a single step would keep: the bonds', and the Rayleigh share of the smallest
    // sphere (the bonded particles' wall contacts are in the substeps). The second matters only when
    // time_step is longer than that share.
    const double sub = std::min(settings_.bond_step_fraction * bond_step_, settings_.rayleigh_fraction * rayleigh_);
    substeps_ = std::max(1, static_cast<int>(std::ceil(dt_ / sub * (1.0 - 1e-12))));
  }
}

void World::rebuild_lists() {
  const int n = p_.size();
  ++rebuilds_;
  PairList fresh;
  if (!asleep_.empty() && pairs_.rows() == n) {
    // Sleeping spheres have not moved since the last build: their pairs with each other are kept,
    // and only around the others is the grid searched.
    std::vector<unsigned char> still(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      still[static_cast<size_t>(i)] = asleep_[static_cast<size_t>(i)] && p_.x[i] == x_build_[static_cast<size_t>(i)];
    update_half_list(p_.x, p_.r, p_.body, margin_, still, pairs_, fresh);
  } else {
    build_half_list(p_.x, p_.r, p_.body, margin_, fresh, threads());
  }
  std::vector<ContactHistory> hist(fresh.size());
  std::vector<unsigned char> bonded(fresh.size(), 0);
  // Carry contact histories over: both rows are sorted by j, so a merge finds the survivors.
  if (!pairs_.start.empty()) {
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
    for (int i = 0; i < n; ++i) {
      int a = pairs_.start[i];
      const int ae = pairs_.start[i + 1];
      for (int k = fresh.start[i]; k < fresh.start[i + 1]; ++k) {
        const int j = fresh.nbr[k];
        while (a < ae && pairs_.nbr[a] < j) ++a;
        if (a < ae && pairs_.nbr[a] == j) hist[k] = hist_[a];
      }
    }
  }
  // With the contact beside the bond (BondedContact::parallel), no pair is screened out for a bond.
  if (settings_.bonded_contact == BondedContact::none) {
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
    for (int i = 0; i < n; ++i)
      for (int k = fresh.start[i]; k < fresh.start[i + 1]; ++k)
        for (int j : partners_[i])
          if (j == fresh.nbr[k]) bonded[k] = 1;
  }
  pairs_ = std::move(fresh);
  hist_ = std::move(hist);
  bonded_ = std::move(bonded);
  // A contact carried over stays active (the contact loop reads this flag for the last pass's state).
  // Fresh vectors rather than resize(): a resize past the capacity doubles it, and the list's length
  // drifts up and down from build to build.
  active_ = std::vector<unsigned char>(pairs_.size());
  for (int k = 0; k < pairs_.size(); ++k) active_[k] = hist_[k].active;
  slot_ = std::vector<PairSlot>(pairs_.size());
  split_threads_ = 0;  // and the new split clears the rows' sums (split_rows)

  // Wall candidates: geometries within the margin of each sphere (plus their travel until the next build).
  std::vector<int> wstart(n + 1, 0);
  const int ng = static_cast<int>(geoms_.size());
  auto near = [&](int i, int g) { return wall_gap(geoms_[g], p_.x[i]).distance - p_.r[i] < margin_; };
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int c = 0;
    for (int g = 0; g < ng; ++g) c += near(i, g) ? 1 : 0;
    wstart[i + 1] = c;
  }
  for (int i = 0; i < n; ++i) wstart[i + 1] += wstart[i];
  std::vector<int> wgeom(wstart[n]);
  std::vector<ContactHistory> whist(wstart[n]);
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    int k = wstart[i];
    for (int g = 0; g < ng; ++g)
      if (near(i, g)) {
        wgeom[k] = g;
        if (!wstart_.empty())
          for (int o = wstart_[i]; o < wstart_[i + 1]; ++o)
            if (wgeom_[o] == g) whist[k] = whist_[o];
        ++k;
      }
  }
  wstart_ = std::move(wstart);
  wgeom_ = std::move(wgeom);
  whist_ = std::move(whist);
  wactive_.assign(wgeom_.size(), 0);
  wforce_.assign(wgeom_.size(), Vec3::Zero());
  wpoint_.assign(wgeom_.size(), Vec3::Zero());
  wroll_.assign(wgeom_.size(), Vec3::Zero());
  e_wall_.assign(n, 0.0);
  x_build_ = p_.x;
  for (Geometry& g : geoms_) g.moved = Vec3::Zero();
  update_zone();
}

std::string World::describe(int i) const {
  return "particle " + std::to_string(i) + " (material '" + table_.material(p_.material[i]).name +
         "', r = " + format_number("%.4g", p_.r[i]) + " m, at " + vec_str(p_.x[i]) +
         ", v = " + vec_str(p_.v[i]) + " m/s)";
}

void World::check_blow_up() {
  const int i = bad_particle_;
  const std::string when = "step " + std::to_string(steps_) + " (t = " + num(time_) + " s)";
  std::string step_info = "dt = " + format_number("%.4g", dt_) +
                          " s = " + format_number("%.3g", dt_ / rayleigh_ * 100.0) +
                          " % of the Rayleigh step";
  if (bond_step_ < 1e299)
    step_info += " and " + format_number("%.3g", dt_ / bond_step_ * 100.0) + " % of the critical bond step";
  if (!std::isfinite(p_.f[i].squaredNorm()) || !std::isfinite(p_.x[i].squaredNorm()) ||
      !std::isfinite(p_.v[i].squaredNorm()))
    throw BlowUpError("blow-up at " + when + ": force or state of " + describe(i) +
                      " is not finite; likely cause: a time step too large for the contact or bond stiffness (" +
                      step_info + "), or an infinite or zero parameter", i, steps_);
  // Find the worst overlap of i for the message.
  double worst = 0.0;
  std::string with = "a geometry";
  for (int k = pairs_.start[i]; k < pairs_.start[i + 1]; ++k) {
    const int j = pairs_.nbr[k];
    const double ov = p_.r[i] + p_.r[j] - (p_.x[i] - p_.x[j]).norm();
    if (active_[k] && ov / std::min(p_.r[i], p_.r[j]) > worst) {
      worst = ov / std::min(p_.r[i], p_.r[j]);
      with = "particle " + std::to_string(j);
    }
  }
  for (int k = wstart_[i]; k < wstart_[i + 1]; ++k) {
    const double ov = p_.r[i] - wall_gap(geoms_[wgeom_[k]], p_.x[i]).distance;
    if (wactive_[k] && ov / p_.r[i] > worst) {
      worst = ov / p_.r[i];
      with = "geometry '" + geoms_[wgeom_[k]].def.name + "'";
    }
  }
  throw BlowUpError(
      "blow-up at " + when + ": " + describe(i) + " overlaps " + with + " by " +
          format_number("%.3g", worst * 100.0) + " % of the radius (limit " +
          format_number("%.3g", settings_.max_overlap_fraction * 100.0) +
          " %); likely cause: particles created overlapping, a geometry driven into the particles "
          "too fast or too far, impact speeds too high for the stiffness, or " +
          step_info,
      i, steps_);
}

void World::kick(double h) {
  const int n = p_.size();
  const int m = visited_count();  // a sleeping sphere is not integrated (world_zone.cpp)
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int q = 0; q < m; ++q) {
    const int i = visited(q);
    if (p_.body[i] >= 0 || p_.motion[i] != Motion::free) continue;
    p_.v[i] += (h * p_.inv_m[i]) * p_.f[i];
    p_.w[i] += (h * p_.inv_i[i]) * p_.t[i];
  }
  const int nb = b_.size();
#pragma omp parallel for schedule(static) num_threads(threads()) if (nb > kParallelMin)
  for (int b = 0; b < nb; ++b) {
    b_.v[b] += (h / b_.m[b]) * b_.f[b];
    b_.l[b] += h * b_.t[b];
  }
}

void World::drift_body(Bodies& b, int k, double dt) {
  b.x[k] += dt * b.v[k];
  const Mat3 rot = b.q[k].toRotationMatrix();
  Vec3 lb = rot.transpose() * b.l[k];
  free_rotation_step(dt, b.inertia[k], b.q[k], lb);
  b.l[k] = b.q[k].toRotationMatrix() * lb;
}

void World::place_members(const Bodies& b, int k, bool positions, Particles& p) {
  const Mat3 rot = b.q[k].toRotationMatrix();
  const Vec3 om = rot * (rot.transpose() * b.l[k]).cwiseQuotient(b.inertia[k]);
  for (int m = b.member_start[k]; m < b.member_start[k + 1]; ++m) {
    const int i = b.members[m];
    const Vec3 arm = rot * b.member_offset[m];
    if (positions) p.x[i] = b.x[k] + arm;
    p.v[i] = b.v[k] + om.cross(arm);
    p.w[i] = om;
  }
}

void World::update_members(bool positions) {
  const int nb = b_.size();
#pragma omp parallel for schedule(static) num_threads(threads()) if (nb > kParallelMin)
  for (int b = 0; b < nb; ++b) place_members(b_, b, positions, p_);
}

void World::drift() {
  const int n = p_.size();
  const double dt = dt_;
  const int m = visited_count();
#pragma omp parallel for schedule(static) num_threads(threads()) if (n > kParallelMin)
  for (int q = 0; q < m; ++q) {
    const int i = visited(q);
    if (p_.body[i] < 0) p_.x[i] += dt * p_.v[i];
  }
  const int nb = b_.size();
#pragma omp parallel for schedule(static) num_threads(threads()) if (nb > kParallelMin)
  for (int b = 0; b < nb; ++b) drift_body(b_, b, dt);
  update_members(true);
}

void World::move_geometries(double dt) {
  // Geometries: prescribed velocity plus the servo's correction from the last force pass.
  for (Geometry& g : geoms_) {
    Vec3 vel = profile_velocity(g.def.velocity_profile, time_);
    if (g.def.servo && time_ >= g.def.servo->t_start && time_ < g.def.servo->t_end) {
      const Servo& s = *g.def.servo;
      // The particles push back on the geometry: its push along `direction` is -force . direction.
      const double pushed = -g.force.dot(s.direction);
      const double speed = std::clamp(s.gain * (s.target_force - pushed), -s.max_speed, s.max_speed);
      vel += speed * s.direction;
    }
    g.velocity = vel;
    g.position += dt * vel;
    g.moved += dt * vel;
  }
}

void World::step() {
  if (!initialized_) initialize();
  if (substeps_ > 1) {
    step_subcycled();
    return;
  }
  move_geometries(dt_);
  kick(0.5 * dt_);
  drift();
  finish_step();
}

void World::finish_step() {
  const double h = 0.5 * dt_;
  if (settings_.bond_formation_time && !bonds_formed_ && time_ + dt_ >= *settings_.bond_formation_time) form_bonds();
  // Verlet criterion: rebuild when a sphere or a geometry has moved more than half the skin.
  const int n = p_.size();
  // A sleeping sphere has not moved since the build that put it to sleep.
  double max2 = 0.0;
  const int m = visited_count();
#pragma omp parallel for schedule(static) num_threads(threads()) reduction(max : max2) if (n > kParallelMin)
  for (int q = 0; q < m; ++q) {
    const int i = visited(q);
    max2 = std::max(max2, (p_.x[i] - x_build_[i]).squaredNorm());
  }
  double gmax = 0.0;
  for (const Geometry& g : geoms_) gmax = std::max(gmax, g.moved.norm());
  const double half = 0.5 * skin_;
  if (max2 > half * half || gmax > half) rebuild_lists();
  time_ += dt_;
  ++steps_;
  compute_forces(dt_);
  kick(h);
  update_members(false);
}

void World::set_pair_friction(int a, int b, double mu_s) {
  const int nm = table_.material_count();
  if (a < 0 || a >= nm || b < 0 || b >= nm)
    throw InputError("set_pair_friction", "material ids " + std::to_string(a) + ", " + std::to_string(b) +
                     " out of range (" + std::to_string(nm) + " materials)", "pass ids add_material returned");
  if (!(mu_s >= 0.0) || !std::isfinite(mu_s))
    throw InputError("set_pair_friction", "friction " + num(mu_s) + "; it must be >= 0 and finite", "");
  InteractionParams p = table_.interaction(a, b);
  if (p.static_friction == mu_s) return;
  p.static_friction = mu_s;
  table_.set(a, b, p);
  table_.finalize();
}

void World::set_geometry_load(int g, const Vec3& f) {
  if (g < 0 || g >= static_cast<int>(geoms_.size()))
    throw InputError("set_geometry_load", "geometry " + std::to_string(g) + " does not exist", "");
  if (geom_load_.size() != geoms_.size()) geom_load_.assign(geoms_.size(), Vec3::Zero());
  geom_load_[static_cast<size_t>(g)] = f;
}

void World::run_steps(long count) {
  for (long s = 0; s < count; ++s) step();
}

void World::run_until(double t_end) {
  while (time_ < t_end - 1e-12 * dt_) step();
}

Energies World::energies() const {
  Energies e;
  const int n = p_.size();
  for (int i = 0; i < n; ++i) {
    if (p_.body[i] >= 0) continue;
    e.kinetic_translational += 0.5 * p_.m[i] * p_.v[i].squaredNorm();
    e.kinetic_rotational += 0.5 * 0.4 * p_.m[i] * p_.r[i] * p_.r[i] * p_.w[i].squaredNorm();
    e.gravitational -= p_.m[i] * gravity_.dot(p_.x[i]);
    e.elastic_contact += e_row_.empty() ? 0.0 : e_row_[i] + e_wall_[i];
  }
  for (int i = 0; i < n; ++i)
    if (p_.body[i] >= 0) e.elastic_contact += e_row_.empty() ? 0.0 : e_row_[i] + e_wall_[i];
  for (int b = 0; b < b_.size(); ++b) {
    e.kinetic_translational += 0.5 * b_.m[b] * b_.v[b].squaredNorm();
    const Vec3 lb = b_.q[b].toRotationMatrix().transpose() * b_.l[b];
    e.kinetic_rotational += 0.5 * lb.cwiseProduct(lb).cwiseQuotient(b_.inertia[b]).sum();
    e.gravitational -= b_.m[b] * gravity_.dot(b_.x[b]);
  }
  for (size_t b = 0; b < e_bond_.size(); ++b)
    if (!bond_broken_[b]) e.elastic_bond += e_bond_[b];
  if (substeps_ > 1) e.elastic_contact += e_ff_;
  return e;
}

BondCounts World::bond_counts() const {
  BondCounts c;
  for (unsigned char b : bond_broken_) (b ? c.broken : c.intact) += 1;
  return c;
}

int World::contact_count() const {
  int c = 0;
  for (unsigned char a : active_) c += a;
  return c;
}

std::uint64_t World::state_hash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, size_t len) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t k = 0; k < len; ++k) {
      h ^= p[k];
      h *= 1099511628211ull;
    }
  };
  mix(p_.x.data(), p_.x.size() * sizeof(Vec3));
  mix(p_.v.data(), p_.v.size() * sizeof(Vec3));
  mix(p_.w.data(), p_.w.size() * sizeof(Vec3));
  mix(b_.q.data(), b_.q.size() * sizeof(Quat));
  mix(b_.l.data(), b_.l.size() * sizeof(Vec3));
  for (const ContactHistory& c : hist_) mix(c.xi.data(), sizeof(double) * 3);
  for (const BondLoad& l : bond_load_) {
    mix(&l.fn, sizeof l.fn);
    mix(l.ft.data(), sizeof(double) * 3);
  }
  mix(&time_, sizeof time_);
  return h;
}

size_t World::memory_bytes() const {
  size_t s = 0;
  s += bytes(p_.x) + bytes(p_.v) + bytes(p_.w) + bytes(p_.f) + bytes(p_.t) + bytes(p_.f_ext) + bytes(p_.r) +
       bytes(p_.rc) + bytes(p_.m) + bytes(p_.m_contact) + bytes(p_.inv_m) + bytes(p_.inv_i) + bytes(p_.material) +
       bytes(p_.body) + bytes(p_.motion);
  s += bytes(pairs_.start) + bytes(pairs_.nbr) + bytes(pairs_.tstart) + bytes(pairs_.tpair);
  s += bytes(hist_) + bytes(active_) + bytes(bonded_) + bytes(slot_) + bytes(f_row_) + bytes(t_row_) +
       bytes(e_row_) + bytes(x_build_) + bytes(split_) + bytes(mixed_) + bytes(acc_f_) + bytes(acc_t_) +
       bytes(owner_) + bytes(asleep_) + bytes(sleepy_) + bytes(live_) + bytes(lstart_) + bytes(awake_) +
       bytes(live_rows_) + bytes(border_) + bytes(ff_pairs_) + bytes(ffc_f_) + bytes(ffc_t_);
  s += bytes(wstart_) + bytes(wgeom_) + bytes(whist_) + bytes(wactive_) + bytes(wforce_) + bytes(wpoint_) +
       bytes(wroll_) + bytes(e_wall_);
  s += bytes(bond_i_) + bytes(bond_j_) + bytes(bond_sec_) + bytes(bond_par_) + bytes(bond_load_) +
       bytes(bond_broken_) + bytes(bf_) + bytes(bti_) + bytes(btj_) + bytes(e_bond_) + bytes(bond_share_) + bytes(pbond_start_) +
       bytes(pbond_);
  // Triangle meshes, each once however many geometries share it.
  std::vector<const TriangleMesh*> meshes;
  for (const Geometry& g : geoms_)
    if (g.def.mesh && std::find(meshes.begin(), meshes.end(), g.def.mesh.get()) == meshes.end()) {
      meshes.push_back(g.def.mesh.get());
      s += g.def.mesh->memory_bytes();
    }
  return s;
}

}  // namespace plantdem::dem
