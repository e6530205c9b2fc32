// Pull-out force cross-check against LIGGGHTS-PUBLIC 3.8; see liggghts_crosscheck.hpp for the rationale.
#include "solver/find_program.hpp"
#include "crosscheck/liggghts_crosscheck.hpp"

#include <unistd.h>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "analysis/metrics.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/timestep.hpp"
#include "solver/world.hpp"

namespace plantdem::pull {

namespace fs = std::filesystem;

namespace {

/// Shortest text that reads back as exactly `v`: both engines see the same bits.
std::string g(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

/// The corm spheres of the plant (organ 0, the only organ of corm_only_plant) at `offset`.
void corm_spheres(const Model& corm_plant, const Vec3& offset, std::vector<Vec3>& x, std::vector<double>& r) {
  x.clear();
  r.clear();
  for (const PlantParticle& q : corm_plant.plant.particles) {
    x.push_back(q.position + offset);
    r.push_back(q.radius);
  }
  if (x.empty()) throw InputError("cross-check corm", "the plant has no particles", "use corm_only_plant()");
}

/// Removes the soil spheres that overlap any corm sphere.
int remove_overlaps(CrosscheckBed& b) {
  std::vector<Vec3> x;
  std::vector<double> r;
  int removed = 0;
  for (size_t i = 0; i < b.soil_x.size(); ++i) {
    bool hit = false;
    for (size_t k = 0; k < b.corm_x.size() && !hit; ++k)
      hit = (b.soil_x[i] - b.corm_x[k]).norm() < b.soil_r[i] + b.corm_r[k];
    if (hit) {
      ++removed;
      continue;
    }
    x.push_back(b.soil_x[i]);
    r.push_back(b.soil_r[i]);
  }
  b.soil_x = std::move(x);
  b.soil_r = std::move(r);
  return removed;
}

double min_soil_radius(const CrosscheckBed& b) {
  if (b.soil_r.empty())
    throw InputError("cross-check bed", "has no soil spheres", "settle or load a bed first");
  return *std::min_element(b.soil_r.begin(), b.soil_r.end());
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

/// The world of a cross-check: materials soil 0, steel 1, corm 2 (setup_materials order), no cohesion,
/// no bonds, walls, the corm held (prescribed), the soil free. Returns the corm particle indices.
std::vector<int> build_world(dem::World& w, const Model& corm_plant, const CrosscheckBed& bed) {
  // No cohesion (see the header); the bond numbers only satisfy setup_materials' checks and are dropped
  // below.
  const SoilContact soil{0.0, kSoilBondStiffness, kSoilBondStrength};
  const MaterialMap mats = setup_materials(w, corm_plant, soil, "cross-check", true);
  if (mats.soil != 0 || mats.steel != 1 || mats.organ_material.size() != 1 || mats.organ_material[0] != 2)
    throw InputError("cross-check corm", "expected one organ (the corm)", "use corm_only_plant()");
  // Corm-soil bonds (X3, X4) have no LIGGGHTS-PUBLIC counterpart: the pair gets its contact law only.
  auto& table = w.interactions();
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) {
      dem::InteractionParams ip = table.interaction(a, b);
      ip.bond.reset();
      ip.law = dem::ContactLaw::hertz_mindlin;
      ip.surface_energy = 0.0;
      table.set(a, b, ip);
    }
  add_trough_walls(w, bed.trough, mats.steel);
  std::vector<int> corm;
  for (size_t k = 0; k < bed.corm_x.size(); ++k) {
    dem::SphereDef s;
    s.material = 2;
    s.radius = bed.corm_r[k];
    s.position = bed.corm_x[k];
    s.motion = dem::Motion::prescribed;
    corm.push_back(w.add_sphere(s));
  }
  for (size_t i = 0; i < bed.soil_x.size(); ++i) {
    dem::SphereDef s;
    s.material = 0;
    s.radius = bed.soil_r[i];
    s.position = bed.soil_x[i];
    w.add_sphere(s);
  }
  return corm;
}

dem::WorldSettings world_settings(const CrosscheckPlan& plan) {
  dem::WorldSettings ws;
  ws.time_step = plan.dt;
  // The corm's small end spheres are prescribed, not integrated: the soil sets the step.
  ws.force_time_step = true;
  ws.skin = plan.skin;
  ws.track_energy = false;
  // The corm's spheres overlap one another (a clump's members) and never move relative to each other:
  // their mutual contacts cancel in the corm's force, but the overlap guard would stop the run at step 0.
  ws.max_overlap_fraction = 1e9;
  return ws;
}

double corm_top(const CrosscheckBed& b) {
  double top = -1e300;
  for (size_t k = 0; k < b.corm_x.size(); ++k) top = std::max(top, b.corm_x[k].z() + b.corm_r[k]);
  return top;
}

}  // namespace

int liggghts_types(const CrosscheckPlan& plan) { return 2 + static_cast<int>(plan.corm_type_radius.size()); }

int corm_type(const CrosscheckPlan& plan, double radius) {
  for (size_t t = 0; t < plan.corm_type_radius.size(); ++t)
    if (std::abs(plan.corm_type_radius[t] - radius) <= 1e-9 * radius) return 3 + static_cast<int>(t);
  throw InputError("cross-check corm", "a sphere radius has no LIGGGHTS type",
                   "build the plan from this bed");
}

double liggghts_rolling(const CrosscheckPlan& plan, int a, int b) {
  const int nt = liggghts_types(plan);
  if (a < 1 || b < 1 || a > nt || b > nt) throw InputError("cross-check types", "out of range", "");
  if (a > b) std::swap(a, b);
  auto base = [](int type) { return type <= 2 ? type - 1 : 2; };
  const double mu = plan.rolling[base(a)][base(b)];
  if (a == 2 || b == 2 || a != 1) return mu;  // walls: mu Fn R_i in both; corm-corm: excluded pairs
  // LIGGGHTS cdt: mu' Fn R*; plantdem: mu Fn R_soil. mu' = mu R_soil / R* = mu (R_s + R_j) / R_j.
  const double rj = b == 1 ? plan.soil_radius : plan.corm_type_radius[static_cast<size_t>(b - 3)];
  return mu * (plan.soil_radius + rj) / rj;
}

double pull_displacement(const CrosscheckSpec& spec, double t) {
  const double tr = spec.ramp_time;
  if (t <= 0.0) return 0.0;
  if (t < tr) return 0.5 * spec.speed * t * t / tr;
  return spec.speed * (t - 0.5 * tr);
}

CrosscheckSize crosscheck_size(const std::string& name) {
  CrosscheckSize z;
  z.bin = quick_bin();
  if (name == "quick") return z;
  if (name != "small") throw InputError("cross-check size", "is '" + name + "'", "use small or quick");
  constexpr double k = 0.6;
  z.bin.name = "crosscheck-small";
  z.bin.trough = {0.120, 0.120, 0.120};
  z.bin.soil.fill_depth = 0.100;
  z.bin.scaling.push_back("cross-check small: trough 120 x 120 mm filled 100 mm deep, corm scaled by 0.6");
  z.corm.corm_length *= k;
  z.corm.corm_width *= k;
  z.corm.corm_height *= k;
  z.corm.cover *= k;
  return z;
}

Model corm_only_plant(const CompactPlantSpec& spec) {
  Model m = compact_plant(spec);
  PlantData& p = m.plant;
  std::vector<PlantParticle> corm;
  for (const PlantParticle& q : p.particles)
    if (q.organ == 0) corm.push_back(q);
  p.particles = std::move(corm);
  p.organs.resize(1);
  p.bonds.clear();
  p.bond_kinds.clear();
  m.provenance.command = "corm_only_plant";
  return m;
}

CrosscheckBed crosscheck_bed(const Model& corm_plant, const SettledBed& bed, const TroughSpec& trough) {
  CrosscheckBed b;
  b.trough = trough;
  b.soil_x = bed.x;
  b.soil_r = bed.r;
  corm_spheres(corm_plant, bed.plant_offset, b.corm_x, b.corm_r);
  // The soil settled against the held corm: its contacts with the corm are part of the bed, kept.
  b.surface = measure_surface(b.soil_x, b.soil_r, trough);
  b.source = "plantdem-settled bed " + bed.key + " (" + std::to_string(bed.x.size()) +
             " soil spheres settled around the held corm)";
  return b;
}

CrosscheckBed insert_corm(const Model& corm_plant, const std::vector<Vec3>& soil_x,
                          const std::vector<double>& soil_r, const TroughSpec& trough, const Vec3& offset,
                          const std::string& source) {
  if (soil_x.size() != soil_r.size()) throw InputError(source, "positions and radii differ in count", "");
  CrosscheckBed b;
  b.trough = trough;
  b.soil_x = soil_x;
  b.soil_r = soil_r;
  corm_spheres(corm_plant, offset, b.corm_x, b.corm_r);
  for (size_t k = 0; k < b.corm_x.size(); ++k) {
    const Vec3& c = b.corm_x[k];
    const double r = b.corm_r[k];
    if (c.x() - r < 0 || c.y() - r < 0 || c.x() + r > trough.length || c.y() + r > trough.width ||
        c.z() - r < 0)
      throw InputError(source, "the corm does not fit the trough at the requested offset",
                       "move the corm inside the walls");
  }
  b.removed = remove_overlaps(b);
  b.surface = measure_surface(b.soil_x, b.soil_r, trough);
  b.source = source + " (" + std::to_string(soil_x.size()) + " soil spheres, " + std::to_string(b.removed) +
             " removed to insert the corm)";
  return b;
}

CrosscheckPlan crosscheck_plan(const Model& corm_plant, const CrosscheckBed& bed,
                               const CrosscheckSpec& spec) {
  auto need = [](bool ok, const char* field, const std::string& range) {
    if (!ok) throw InputError(std::string("CrosscheckSpec.") + field, "out of range " + range, "");
  };
  need(spec.speed > 0.0 && std::isfinite(spec.speed), "speed", "(0, inf) m/s");
  need(spec.relax_time >= 0.0, "relax_time", "[0, inf) s");
  need(spec.pull_distance >= 0.0, "pull_distance", "[0, inf) m");
  need(spec.window > 0.0, "window", "(0, inf) s");
  need(spec.ramp_time >= 0.0, "ramp_time", "[0, inf) s");
  need(spec.rayleigh_fraction > 0.0 && spec.rayleigh_fraction <= 1.0, "rayleigh_fraction", "(0, 1]");
  need(spec.threads >= 0, "threads", "[0, inf)");

  CrosscheckPlan plan;
  dem::World w;
  build_world(w, corm_plant, CrosscheckBed{bed.trough, {}, {}, {}, {}, 0.0, 0, ""});
  const auto& t = w.interactions();
  for (int a = 0; a < 3; ++a) {
    const Material& m = t.material(a);
    plan.youngs[a] = m.youngs_modulus;
    plan.poisson[a] = m.poisson_ratio;
    plan.density[a] = m.density;
    for (int b = 0; b < 3; ++b) {
      const dem::InteractionParams& ip = t.interaction(a, b);
      plan.restitution[a][b] = ip.restitution;
      plan.friction[a][b] = ip.static_friction;
      plan.rolling[a][b] = ip.rolling_friction;
    }
  }
  const double rmin = min_soil_radius(bed);
  const double rs = mean(bed.soil_r);
  plan.soil_radius = rs;
  // One LIGGGHTS type per distinct corm sphere radius, so the cdt coefficient can carry that radius.
  for (double r : bed.corm_r) {
    bool seen = false;
    for (double q : plan.corm_type_radius) seen = seen || std::abs(q - r) <= 1e-9 * r;
    if (!seen) plan.corm_type_radius.push_back(r);
  }
  const Material& soil = t.material(0);
  plan.dt = spec.rayleigh_fraction *
            dem::rayleigh_time_step(rmin, soil.density, soil.youngs_modulus, soil.poisson_ratio);
  plan.skin = 0.5 * rmin;
  plan.window_steps = std::max(1L, std::lround(spec.window / plan.dt));
  // Whole windows: LIGGGHTS' fix ave/time writes on steps that are multiples of the window.
  const long relax = std::lround(spec.relax_time / plan.dt);
  plan.relax_steps = (relax + plan.window_steps - 1) / plan.window_steps * plan.window_steps;
  double bottom = 1e300;
  for (size_t k = 0; k < bed.corm_x.size(); ++k) bottom = std::min(bottom, bed.corm_x[k].z() - bed.corm_r[k]);
  const double dmax = 2.0 * *std::max_element(bed.soil_r.begin(), bed.soil_r.end());
  const double distance = spec.pull_distance > 0.0 ? spec.pull_distance : bed.surface + dmax - bottom;
  need(distance > 0.0, "pull_distance", "(0, inf) m: the corm is above the soil already");
  const long n = static_cast<long>(std::ceil((distance / spec.speed + 0.5 * spec.ramp_time) / plan.dt));
  plan.pull_steps = (n + plan.window_steps - 1) / plan.window_steps * plan.window_steps;
  double ztop = corm_top(bed) + pull_displacement(spec, static_cast<double>(plan.pull_steps) * plan.dt);
  for (size_t i = 0; i < bed.soil_x.size(); ++i) ztop = std::max(ztop, bed.soil_x[i].z() + bed.soil_r[i]);
  plan.box_top = ztop + 0.05;  // m: soil thrown up by the corm stays inside too
  return plan;
}

void write_crosscheck_data(const CrosscheckBed& bed, const CrosscheckPlan& plan, const fs::path& file) {
  std::ostringstream o;
  o << "plantdem pull cross-check bed: " << bed.source << "; type 1 soil, 2 steel (walls), 3+ corm\n\n";
  o << bed.soil_x.size() + bed.corm_x.size() << " atoms\n" << liggghts_types(plan) << " atom types\n\n";
  // The box holds the corm over its whole pull (LIGGGHTS drops atoms that leave a fixed box).
  o << "0.0 " << g(bed.trough.length) << " xlo xhi\n0.0 " << g(bed.trough.width) << " ylo yhi\n0.0 "
    << g(plan.box_top) << " zlo zhi\n\nAtoms\n\n";
  long id = 1;
  for (size_t i = 0; i < bed.soil_x.size(); ++i, ++id)
    o << id << " 1 " << g(2.0 * bed.soil_r[i]) << ' ' << g(plan.density[0]) << ' ' << g(bed.soil_x[i].x())
      << ' ' << g(bed.soil_x[i].y()) << ' ' << g(bed.soil_x[i].z()) << '\n';
  for (size_t k = 0; k < bed.corm_x.size(); ++k, ++id)
    o << id << ' ' << corm_type(plan, bed.corm_r[k]) << ' ' << g(2.0 * bed.corm_r[k]) << ' '
      << g(plan.density[2]) << ' ' << g(bed.corm_x[k].x()) << ' ' << g(bed.corm_x[k].y()) << ' '
      << g(bed.corm_x[k].z()) << '\n';
  write_text_atomically(file, o.str());
}

std::string liggghts_crosscheck_deck(const CrosscheckBed& bed, const CrosscheckPlan& plan,
                                     const CrosscheckSpec& spec, const std::string& data_file,
                                     const std::string& force_file) {
  const int nt = liggghts_types(plan);
  auto base = [](int type) { return type <= 2 ? type - 1 : 2; };  // LIGGGHTS type -> soil, steel, corm
  auto per_type = [&](const double(&v)[3]) {
    std::string s;
    for (int a = 1; a <= nt; ++a) s += (a > 1 ? " " : "") + g(v[base(a)]);
    return s;
  };
  auto per_pair = [&](const double(&v)[3][3]) {
    std::string s = std::to_string(nt);
    for (int a = 1; a <= nt; ++a)
      for (int b = 1; b <= nt; ++b) s += " " + g(v[base(a)][base(b)]);
    return s;
  };
  std::string rolling = std::to_string(nt);
  for (int a = 1; a <= nt; ++a)
    for (int b = 1; b <= nt; ++b) rolling += " " + g(liggghts_rolling(plan, a, b));
  std::string corm_types;
  for (int a = 3; a <= nt; ++a) corm_types += " " + std::to_string(a);
  std::ostringstream d;
  d << "# Pull-out cross-check (plantdem crosscheck/liggghts_crosscheck.cpp): a rigid corm (types 3+) held in a "
       "settled\n"
       "# soil bed (type 1) while it relaxes, then pulled up at constant speed; the window-mean z force of "
       "the\n"
       "# soil on the corm is written to the force file. Hertz-Mindlin (EDEM damping), CDT rolling "
       "friction,\n"
       "# steel walls (type 2), no cohesion. Parameters are plantdem's; rolling coefficients converted to\n"
       "# LIGGGHTS' R* convention (see liggghts_crosscheck.hpp).\n"
       "# bed: "
    << bed.source << "\n"
    << "atom_style      granular\n"
       "atom_modify     map array\n"
       "boundary        f f f\n"
       "newton          off\n"
       "communicate     single vel yes\n"
       "units           si\n"
       "hard_particles  yes                # the steel wall has E > 1e9 Pa\n"
       "processors      * * 1\n"
    << "read_data       " << data_file << "\n"
    << "neighbor        " << g(plan.skin) << " bin\n"
    << "group           soil type 1\n"
    << "group           corm type" << corm_types << "   # one type per corm sphere radius\n"
    << "neigh_modify    delay 0 exclude group corm corm   # the corm is rigid: no contacts among its "
       "spheres\n"
    << "fix m1 all property/global youngsModulus peratomtype " << per_type(plan.youngs) << "\n"
    << "fix m2 all property/global poissonsRatio peratomtype " << per_type(plan.poisson) << "\n"
    << "fix m3 all property/global coefficientRestitution peratomtypepair " << per_pair(plan.restitution)
    << "\n"
    << "fix m4 all property/global coefficientFriction peratomtypepair " << per_pair(plan.friction) << "\n"
    << "fix m5 all property/global coefficientRollingFriction peratomtypepair " << rolling << "\n"
    << "pair_style gran model hertz tangential history rolling_friction cdt\n"
       "pair_coeff * *\n"
    << "timestep " << g(plan.dt) << "\n"
    << "fix gravi soil gravity 9.81 vector 0.0 0.0 -1.0   # the corm's weight is not part of the measured "
       "force\n";
  const char* walls[5][2] = {{"wxlo", "xplane 0.0"},
                             {"wxhi", nullptr},
                             {"wylo", "yplane 0.0"},
                             {"wyhi", nullptr},
                             {"wzlo", "zplane 0.0"}};
  for (auto& wl : walls) {
    std::string where = wl[1] ? wl[1] : "";
    if (std::string(wl[0]) == "wxhi") where = "xplane " + g(bed.trough.length);
    if (std::string(wl[0]) == "wyhi") where = "yplane " + g(bed.trough.width);
    d << "fix " << wl[0]
      << " all wall/gran model hertz tangential history rolling_friction cdt primitive type 2 " << where
      << "\n";
  }
  d << "fix integr soil nve/sphere       # the corm is not integrated: held, then moved by fix move\n"
       "compute fcorm corm reduce sum fz\n"
       "thermo_style custom step atoms ke c_fcorm cpu\n"
       "thermo_modify norm no lost ignore\n"
       "thermo 1000\n"
    << "run " << plan.relax_steps << "\n"
    << "# corm motion: speed ramped linearly from 0 to V over T, then constant (pull_displacement())\n"
    << "variable tp equal (step-" << plan.relax_steps << ")*" << g(plan.dt) << "\n"
    << "variable V equal " << g(spec.speed) << "\n"
    << "variable T equal " << g(std::max(spec.ramp_time, 1e-300)) << "\n"
    << "variable dz equal (v_tp<v_T)*0.5*v_V*v_tp*v_tp/v_T+(v_tp>=v_T)*v_V*(v_tp-0.5*v_T)\n"
    << "variable vz equal (v_tp<v_T)*v_V*v_tp/v_T+(v_tp>=v_T)*v_V\n"
    << "fix pull corm move variable NULL NULL v_dz NULL NULL v_vz\n"
    << "fix fave all ave/time 1 " << plan.window_steps << ' ' << plan.window_steps << " c_fcorm file "
    << force_file << "\n"
    << "run " << plan.pull_steps << "\n"
    << "print \"CROSSCHECK_END\"\n";
  return d.str();
}

ForceCurve run_plantdem_crosscheck(const Model& corm_plant, const CrosscheckBed& bed,
                                   const CrosscheckPlan& plan, const CrosscheckSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  dem::World w(world_settings(plan));
  const std::vector<int> corm = build_world(w, corm_plant, bed);
  w.set_threads(spec.threads);
  w.initialize();
  w.run_steps(plan.relax_steps);
  auto& p = w.particles_mutable();
  const Vec3 grav = w.settings().gravity;
  ForceCurve c;
  const long windows = plan.pull_steps / plan.window_steps;
  long n = 0;  // pull steps done
  for (long k = 0; k < windows; ++k) {
    double sum = 0.0;
    for (long s = 0; s < plan.window_steps; ++s) {
      // The step's drift lands the corm exactly on the ramp's displacement, as LIGGGHTS' fix move does.
      const double v = (pull_displacement(spec, static_cast<double>(n + 1) * plan.dt) -
                        pull_displacement(spec, static_cast<double>(n) * plan.dt)) /
                       plan.dt;
      for (int i : corm) p.v[i] = Vec3(0.0, 0.0, v);
      ++n;
      w.step();
      const auto& q = w.particles();
      double fz = 0.0;
      for (int i : corm) fz += q.f[i].z() - q.m[i] * grav.z();
      sum += fz;
    }
    c.t.push_back((static_cast<double>(k) + 0.5) * static_cast<double>(plan.window_steps) * plan.dt);
    c.f.push_back(-sum / static_cast<double>(plan.window_steps));
  }
  c.steps = w.step_count();
  c.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

bool liggghts_available(const std::string& exe) {
  return !find_program(exe).empty();
}

ForceCurve run_liggghts_crosscheck(const CrosscheckBed& bed, const CrosscheckPlan& plan,
                                   const CrosscheckSpec& spec, const fs::path& work_dir,
                                   const std::string& liggghts_exe) {
  fs::create_directories(work_dir);
  write_crosscheck_data(bed, plan, work_dir / "bed.data");
  write_text_atomically(work_dir / "in.crosscheck",
                        liggghts_crosscheck_deck(bed, plan, spec, "bed.data", "forces.txt"));
  fs::remove(work_dir / "forces.txt");
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  const std::string cmd = "cd " + quote(work_dir.string()) + " && " + quote(liggghts_exe) +
                          " -in in.crosscheck -log log.liggghts -screen none > liggghts.out 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  ForceCurve c;
  c.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto tail = [&]() {
    std::ifstream in(work_dir / "log.liggghts");
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    std::string s;
    for (size_t i = lines.size() > 5 ? lines.size() - 5 : 0; i < lines.size(); ++i) s += "\n  " + lines[i];
    return s;
  };
  if (rc != 0)
    throw StageError("liggghts",
                     "`" + cmd + "` failed (status " + std::to_string(rc) + "); log tail:" + tail());
  std::ifstream in(work_dir / "forces.txt");
  if (!in) throw StageError("liggghts", "no force file in " + work_dir.string() + "; log tail:" + tail());
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    long step = 0;
    double fz = 0.0;
    if (!(ls >> step >> fz)) throw StageError("liggghts", "unreadable force line '" + line + "'");
    const long k = (step - plan.relax_steps) / plan.window_steps - 1;
    c.t.push_back((static_cast<double>(k) + 0.5) * static_cast<double>(plan.window_steps) * plan.dt);
    c.f.push_back(-fz);
  }
  if (c.t.size() != static_cast<size_t>(plan.pull_steps / plan.window_steps))
    throw StageError("liggghts", "force file has " + std::to_string(c.t.size()) + " windows, expected " +
                                     std::to_string(plan.pull_steps / plan.window_steps) +
                                     "; log tail:" + tail());
  c.steps = plan.relax_steps + plan.pull_steps;
  return c;
}

CrosscheckResult compare_crosscheck(const ForceCurve& a, const ForceCurve& b, double t_from) {
  CrosscheckResult r;
  if (a.t.size() < 3 || b.t.size() < 3)
    throw InputError("cross-check curves", "fewer than 3 samples", "pull longer");
  if (t_from > 0.0) {
    ForceCurve ca, cb;
    for (size_t i = 0; i < a.t.size(); ++i)
      if (a.t[i] >= t_from) {
        ca.t.push_back(a.t[i]);
        ca.f.push_back(a.f[i]);
      }
    for (size_t i = 0; i < b.t.size(); ++i)
      if (b.t[i] >= t_from) {
        cb.t.push_back(b.t[i]);
        cb.f.push_back(b.f[i]);
      }
    return compare_crosscheck(ca, cb, 0.0);
  }
  auto peak = [](const ForceCurve& c, double& f, double& t) {
    const auto it = std::max_element(c.f.begin(), c.f.end());
    f = *it;
    t = c.t[static_cast<size_t>(it - c.f.begin())];
  };
  peak(a, r.peak_plantdem, r.t_peak_plantdem);
  peak(b, r.peak_liggghts, r.t_peak_liggghts);
  r.peak_difference = std::abs(r.peak_plantdem - r.peak_liggghts) / std::abs(r.peak_liggghts);
  // The common time base ends one window after the last sample where either curve is above 1 % of the
  // larger peak: past it the corm is out of contact in both, and a tail of zeros would inflate r.
  const double quiet = 0.01 * std::max(std::abs(r.peak_plantdem), std::abs(r.peak_liggghts));
  double t_end = std::min(a.t.back(), b.t.back());
  for (size_t i = 0; i < a.t.size(); ++i)
    if (std::abs(a.f[i]) > quiet) t_end = a.t[std::min(i + 1, a.t.size() - 1)];
  double t_end_b = b.t.front();
  for (size_t i = 0; i < b.t.size(); ++i)
    if (std::abs(b.f[i]) > quiet) t_end_b = b.t[std::min(i + 1, b.t.size() - 1)];
  t_end = std::min(std::max(t_end, t_end_b), std::min(a.t.back(), b.t.back()));
  r.t_end = t_end;
  std::vector<double> t, fa;
  for (size_t i = 0; i < a.t.size(); ++i)
    if (a.t[i] >= b.t.front() && a.t[i] <= t_end) {
      t.push_back(a.t[i]);
      fa.push_back(a.f[i]);
    }
  const std::vector<double> fb = analysis::resample(analysis::Series{b.t, b.f}, t);
  r.pearson_r = analysis::pearson(fa, fb);
  r.samples = t.size();
  return r;
}

}  // namespace plantdem::pull
