// Soil bin generation, settling and the bed cache; see soil_bed.hpp for the rationale.
#include "pull/soil_bed.hpp"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/timestep.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace fs = std::filesystem;

namespace {

using support::exact;
using support::format_number;
using support::num;

constexpr const char* kBedFormat = "plantdem-bed-1";

// splitmix64: the same stream on every platform.
struct Rng {
  std::uint64_t s;
  double next() {
    s += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

double mean_cube(double a, double b) {  // E[r^3] of r uniform in [a, b]
  return b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
}

// Volume of the part of a sphere (centre height z, radius r) below the plane z = 0, m^3.
double volume_below(double z, double r) {
  if (z + r <= 0.0) return 4.0 / 3.0 * M_PI * r * r * r;
  if (z - r >= 0.0) return 0.0;
  const double h = -(z - r);  // cap height below the plane
  return M_PI * h * h * (3.0 * r - h) / 3.0;
}

// Plant volume below the soil surface (plant frame z < 0), m^3: an organ entirely below counts its
// real volume (spheres overlap inside a clump), any other its spheres' parts below the surface.
// The organ's real volume (mesh, tube) times the fraction of its particles' volume below the surface.
// Summing the spheres alone would count the overlaps of a sphere-filled corm several times over (a
// 58-sphere corm's spheres add up to several corm volumes) and leave the bin short of soil.
double plant_volume_below(const Model& m) {
  const PlantData& p = m.plant;
  std::vector<double> below(p.organs.size(), 0.0), all(p.organs.size(), 0.0);
  for (const PlantParticle& q : p.particles) {
    below[q.organ] += volume_below(q.position.z(), q.radius);
    all[q.organ] += 4.0 / 3.0 * M_PI * q.radius * q.radius * q.radius;
  }
  double v = 0.0;
  for (size_t o = 0; o < p.organs.size(); ++o)
    v += (p.organs[o].volume > 0.0 && all[o] > 0.0) ? p.organs[o].volume * below[o] / all[o] : below[o];
  return v;
}

double predicted_surface(const Model& plant, const BinConfig& cfg) {
  const SoilSpec& s = cfg.soil;
  if (s.count == 0) return s.fill_depth;
  const double solid = s.count * 4.0 / 3.0 * M_PI * mean_cube(s.radius_min, s.radius_max);
  return (solid / cfg.settle.packing + plant_volume_below(plant)) / (cfg.trough.length * cfg.trough.width);
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Soil kinetic energy over N m g d of the mean soil sphere; `fastest` gets the fastest sphere.
double kinetic_ratio(const dem::World& w, int first, int count, double scale, int* fastest = nullptr) {
  const dem::Particles& p = w.particles();
  double ke = 0.0, vmax = -1.0;
  for (int i = first; i < first + count; ++i) {
    ke += 0.5 * p.m[i] * p.v[i].squaredNorm() + 0.2 * p.m[i] * p.r[i] * p.r[i] * p.w[i].squaredNorm();
    if (fastest && p.v[i].norm() > vmax) {
      vmax = p.v[i].norm();
      *fastest = i;
    }
  }
  return ke / scale;
}

void save_bed(const SettledBed& b, const std::string& config) {
  std::ostringstream o;
  o << "# plantdem settled soil bed (soil sphere centres and radii, trough frame, SI)\n";
  o << "# format = " << kBedFormat << "\n# key = " << b.key << "\n# config = " << config << "\n";
  o << "# surface_m = " << exact(b.surface) << "\n";
  o << "# plant_offset_m = " << exact(b.plant_offset.x()) << " " << exact(b.plant_offset.y()) << " "
    << exact(b.plant_offset.z()) << "\n";
  o << "# settle_time_s = " << exact(b.settle_time) << "\n# steps = " << b.steps << "\n";
  o << "# kinetic_ratio = " << exact(b.kinetic_ratio) << "\n# shifts = " << b.shifts << "\n";
  o << "# wall_s = " << num(b.wall_seconds) << "\n# count = " << b.x.size() << "\n";
  o << "x_m y_m z_m radius_m\n";
  for (size_t i = 0; i < b.x.size(); ++i)
    o << exact(b.x[i].x()) << ' ' << exact(b.x[i].y()) << ' ' << exact(b.x[i].z()) << ' ' << exact(b.r[i])
      << '\n';
  write_text_atomically(b.file, o.str());
}

// Reads a bed file; returns false when it is absent or not the bed of `key` (then it is regenerated).
bool load_bed(const fs::path& file, const std::string& key, SettledBed& b) {
  std::ifstream in(file);
  if (!in) return false;
  std::string line;
  std::map<std::string, std::string> kv;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      const auto eq = line.find(" = ");
      if (eq != std::string::npos) kv[line.substr(2, eq - 2)] = line.substr(eq + 3);
      continue;
    }
    break;  // the column header
  }
  if (kv["format"] != kBedFormat || kv["key"] != key) return false;
  const long count = std::atol(kv["count"].c_str());
  b.key = key;
  b.surface = std::atof(kv["surface_m"].c_str());
  std::istringstream off(kv["plant_offset_m"]);
  off >> b.plant_offset.x() >> b.plant_offset.y() >> b.plant_offset.z();
  b.settle_time = std::atof(kv["settle_time_s"].c_str());
  b.steps = std::atol(kv["steps"].c_str());
  b.kinetic_ratio = std::atof(kv["kinetic_ratio"].c_str());
  b.shifts = std::atoi(kv["shifts"].c_str());
  b.wall_seconds = std::atof(kv["wall_s"].c_str());
  b.x.clear();
  b.r.clear();
  double x, y, z, r;
  while (in >> x >> y >> z >> r) {
    b.x.emplace_back(x, y, z);
    b.r.push_back(r);
  }
  if (static_cast<long>(b.x.size()) != count) return false;  // truncated: regenerate
  b.from_cache = true;
  b.file = file;
  return true;
}

}  // namespace

void add_trough_walls(dem::World& w, const TroughSpec& t, int steel) {
  auto plane = [&](const char* name, Vec3 point, Vec3 normal) {
    dem::GeometryDef g;
    g.name = name;
    g.kind = dem::GeometryKind::plane;
    g.material = steel;
    g.point = point;
    g.normal = normal;
    w.add_geometry(g);
  };
  plane("floor", Vec3(0, 0, 0), Vec3::UnitZ());
  plane("wall_x0", Vec3(0, 0, 0), Vec3::UnitX());
  plane("wall_x1", Vec3(t.length, 0, 0), -Vec3::UnitX());
  plane("wall_y0", Vec3(0, 0, 0), Vec3::UnitY());
  plane("wall_y1", Vec3(0, t.width, 0), -Vec3::UnitY());
}

BinConfig paper_bin() {
  BinConfig c;
  // Sleeping soil: in the paper's trough most of the bed never moves (bench/README.md, "Active zone":
  // the time saved, and the difference it makes against the spread of two beds).
  c.zone.enabled = true;
  return c;
}

double soil_time_step(const Model& plant, const BinConfig& cfg) {
  const Material soil = base_material(plant, "soil");
  return cfg.rayleigh_fraction *
         dem::rayleigh_time_step(cfg.soil.radius_min, soil.density, soil.youngs_modulus, soil.poisson_ratio);
}

std::pair<double, int> plant_rayleigh_step(const Model& plant) {
  std::pair<double, int> best{1e300, -1};
  const auto& ps = plant.plant.particles;
  for (int k = 0; k < static_cast<int>(ps.size()); ++k) {
    const PlantParticle& q = ps[static_cast<size_t>(k)];
    if (q.material < 0 || q.material >= static_cast<int>(plant.materials.size())) continue;
    const Material& m = plant.materials[static_cast<size_t>(q.material)];
    const double rho = q.density > 0.0 ? q.density : m.density;
    const double t = dem::rayleigh_time_step(q.radius, rho, m.youngs_modulus, m.poisson_ratio);
    if (t < best.first) best = {t, k};
  }
  return best;
}

BinConfig quick_bin() {
  BinConfig c;
  c.name = "quick";
  c.trough = {0.180, 0.180, 0.160};
  c.soil.count = 0;
  c.soil.fill_depth = 0.140;
  c.soil.radius_min = 2.0 * 3.8e-3;
  c.soil.radius_max = 2.0 * 4.2e-3;
  c.soil.contact.surface_energy = 2.0 * kSoilSurfaceEnergy;
  c.rayleigh_fraction = 0.10;
  c.scaling = {
      "soil radius x2 (7.6-8.4 mm): 8x fewer spheres per volume",
      "trough 180 x 180 mm filled 140 mm deep (paper 300 x 300 x 200 mm): >= 3 soil diameters around a "
      "paper-size corm",
      "soil count from the fill depth at solid fraction 0.55 (paper: 37,875 given)",
      "soil surface energy x2 (gamma proportional to R keeps the cohesive stress gamma/R of the bed)",
      "soil-plant bond stiffness X3 and strength X4 unchanged (per-area quantities)",
      "time step 10 % of the Rayleigh step (paper 4.6 %)",
  };
  return c;
}

double soil_contact_radius(const Model& plant, const SoilSpec& soil, double r) {
  return moisture_contact_radius(r, soil.moisture, base_material(plant, "soil").density);
}

int soil_count(const Model& plant, const BinConfig& cfg) {
  const SoilSpec& s = cfg.soil;
  if (s.count > 0) return s.count;
  const double v = cfg.trough.length * cfg.trough.width * s.fill_depth - plant_volume_below(plant);
  return static_cast<int>(
      std::lround(cfg.settle.packing * v / (4.0 / 3.0 * M_PI * mean_cube(s.radius_min, s.radius_max))));
}

void check_plant_fits(const Model& plant, const BinConfig& cfg, const std::string& where) {
  const TroughSpec& t = cfg.trough;
  const double d = 2.0 * cfg.soil.radius_max;
  const double surface = predicted_surface(plant, cfg);
  const Vec3 off(0.5 * t.length, 0.5 * t.width, surface);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300), alo = lo, ahi = hi;
  for (const PlantParticle& q : plant.plant.particles) {
    const Vec3 x = q.position + off;
    alo = alo.cwiseMin(x - Vec3::Constant(q.radius));
    ahi = ahi.cwiseMax(x + Vec3::Constant(q.radius));
    if (q.position.z() - q.radius < 0.0) {
      lo = lo.cwiseMin(x - Vec3::Constant(q.radius));
      hi = hi.cwiseMax(x + Vec3::Constant(q.radius));
    }
  }
  const std::string size =
      num(t.length * 1e3) + " x " + num(t.width * 1e3) + " x " + num(t.height * 1e3) + " mm";
  const std::string fix = cfg.name == "quick"
                              ? "pull it in the paper's trough (leave out --quick) or use a smaller plant"
                              : "use a smaller plant";
  if (lo.x() < 2 * d || hi.x() > t.length - 2 * d || lo.y() < 2 * d || hi.y() > t.width - 2 * d)
    throw InputError(where,
                     "the plant does not fit the " + cfg.name + " trough (" + size +
                         "): its underground part spans " + num((hi.x() - lo.x()) * 1e3) + " x " +
                         num((hi.y() - lo.y()) * 1e3) + " mm and must stay two soil diameters (" +
                         num(2 * d * 1e3) + " mm) from the walls",
                     fix);
  if (lo.z() < 2 * d)
    throw InputError(where,
                     "the plant does not fit the " + cfg.name + " trough (" + size + "): it reaches " +
                         num(-(lo.z() - surface) * 1e3) + " mm below the soil surface, which leaves " +
                         num(lo.z() * 1e3) + " mm of soil under it; two soil diameters (" + num(2 * d * 1e3) +
                         " mm) are needed",
                     fix);
  if (alo.x() < 0 || ahi.x() > t.length || alo.y() < 0 || ahi.y() > t.width)
    throw InputError(where,
                     "the plant does not fit the " + cfg.name + " trough (" + size +
                         "): above the soil it spans x " + num(alo.x() * 1e3) + " to " + num(ahi.x() * 1e3) +
                         " mm, y " + num(alo.y() * 1e3) + " to " + num(ahi.y() * 1e3) +
                         " mm, beyond the walls",
                     fix);
}

std::string bed_key(const Model& plant, const BinConfig& cfg) {
  std::ostringstream o;
  auto g = [](double v) { return exact(v); };
  o << kBedFormat << ' ' << kVersion << '\n';
  o << "trough " << g(cfg.trough.length) << ' ' << g(cfg.trough.width) << ' ' << g(cfg.trough.height) << '\n';
  const SoilSpec& s = cfg.soil;
  o << "soil " << soil_count(plant, cfg) << ' ' << g(s.radius_min) << ' ' << g(s.radius_max) << ' ' << s.seed
    << '\n';
  const SettleSpec& st = cfg.settle;
  o << "settle " << g(st.damping) << ' ' << g(st.kinetic_ratio) << ' ' << g(st.min_time) << ' '
    << g(st.max_time) << ' ' << g(st.check_interval) << ' ' << g(st.packing) << ' ' << g(st.surface_tolerance)
    << ' ' << g(st.shift_speed) << ' ' << st.max_shifts << ' ' << g(cfg.rayleigh_fraction) << ' '
    << st.rolling_friction << '\n';
  for (const std::string name : {"soil", "steel"}) {
    const Material m = base_material(plant, name);
    o << "material " << m.name << ' ' << g(m.density) << ' ' << g(m.youngs_modulus) << ' '
      << g(m.poisson_ratio) << '\n';
  }
  for (const Material& m : plant.materials)
    o << "material " << m.name << ' ' << g(m.density) << ' ' << g(m.youngs_modulus) << ' '
      << g(m.poisson_ratio) << '\n';
  for (const Interaction& x : plant.plant.interactions)
    o << "interaction " << x.material_a << ' ' << x.material_b << ' ' << g(x.restitution) << ' '
      << g(x.static_friction) << ' ' << g(x.rolling_friction) << '\n';
  for (const Organ& org : plant.plant.organs) o << "organ " << org.name << ' ' << org.material << '\n';
  for (const PlantParticle& q : plant.plant.particles)
    o << "p " << g(q.position.x()) << ' ' << g(q.position.y()) << ' ' << g(q.position.z()) << ' '
      << g(q.radius) << ' ' << g(q.contact_radius) << ' ' << q.organ << '\n';
  return support::hex64(fnv1a(o.str()));
}

double measure_surface(const std::vector<Vec3>& x, const std::vector<double>& r, const TroughSpec& t) {
  if (x.empty()) return 0.0;
  double rm = 0.0;
  for (double v : r) rm += v;
  rm /= static_cast<double>(r.size());
  const double cell = 4.0 * rm;
  const int nx = std::max(1, static_cast<int>(t.length / cell)),
            ny = std::max(1, static_cast<int>(t.width / cell));
  std::vector<double> top(static_cast<size_t>(nx * ny), -1e300);
  for (size_t i = 0; i < x.size(); ++i) {
    const int cx = std::clamp(static_cast<int>(x[i].x() / t.length * nx), 0, nx - 1);
    const int cy = std::clamp(static_cast<int>(x[i].y() / t.width * ny), 0, ny - 1);
    double& h = top[static_cast<size_t>(cy * nx + cx)];
    h = std::max(h, x[i].z() + r[i]);
  }
  const int skip = (nx >= 5 && ny >= 5) ? 1 : 0;  // the wall columns pack differently
  std::vector<double> v;
  for (int cy = skip; cy < ny - skip; ++cy)
    for (int cx = skip; cx < nx - skip; ++cx)
      if (top[static_cast<size_t>(cy * nx + cx)] > -1e299)
        v.push_back(top[static_cast<size_t>(cy * nx + cx)]);
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

fs::path default_bed_cache() {
  if (const char* p = std::getenv("PLANTDEM_CACHE"); p && *p) return fs::path(p);
  if (const char* p = std::getenv("XDG_CACHE_HOME"); p && *p) return fs::path(p) / "plantdem" / "beds";
  if (const char* p = std::getenv("HOME"); p && *p) return fs::path(p) / ".cache" / "plantdem" / "beds";
  return fs::path("plantdem-beds");
}

namespace {

// Lattice sites, bottom layer first, skipping those that would touch the plant (held at `offset`), until
// `count` spheres are placed: centres `sx`, radii `sr`, both drawn from the bin's seeded stream.
void place_soil(const Model& plant, const BinConfig& cfg, const Vec3& offset, int count,
                std::vector<Vec3>& sx, std::vector<double>& sr) {
  const TroughSpec& t = cfg.trough;
  const SoilSpec& s = cfg.soil;
  const double rmax = s.radius_max;
  const double pitch = 2.04 * rmax;
  const double jitter = 0.45 * (pitch - 2.0 * rmax);
  const double gap = 0.01 * rmax;
  const int nx = static_cast<int>(std::floor((t.length - 2.0 * (rmax + gap)) / pitch)) + 1;
  const int ny = static_cast<int>(std::floor((t.width - 2.0 * (rmax + gap)) / pitch)) + 1;
  const double x0 = 0.5 * (t.length - (nx - 1) * pitch), y0 = 0.5 * (t.width - (ny - 1) * pitch);
  struct PlantBall {
    Vec3 x;
    double reach;
  };
  std::vector<PlantBall> balls;
  double reach_max = 0.0;
  for (const PlantParticle& q : plant.plant.particles) {
    balls.push_back({q.position + offset, q.radius + rmax + std::sqrt(3.0) * jitter + gap});
    reach_max = std::max(reach_max, balls.back().reach);
  }
  std::sort(balls.begin(), balls.end(),
            [](const PlantBall& a, const PlantBall& b) { return a.x.z() < b.x.z(); });
  Rng rng{s.seed};
  sx.reserve(static_cast<size_t>(count));
  for (int layer = 0; static_cast<int>(sx.size()) < count; ++layer) {
    const double z = rmax + gap + layer * pitch;
    if (layer > 100000) throw StageError("soil bed", "cannot place the soil spheres");
    const auto lo = std::lower_bound(balls.begin(), balls.end(), z - reach_max,
                                     [](const PlantBall& b, double v) { return b.x.z() < v; });
    for (int iy = 0; iy < ny && static_cast<int>(sx.size()) < count; ++iy)
      for (int ix = 0; ix < nx && static_cast<int>(sx.size()) < count; ++ix) {
        const Vec3 site(x0 + ix * pitch, y0 + iy * pitch, z);
        bool free_site = true;
        for (auto it = lo; it != balls.end() && it->x.z() < z + reach_max; ++it)
          if ((it->x - site).squaredNorm() < it->reach * it->reach) {
            free_site = false;
            break;
          }
        if (!free_site) continue;
        const double r = s.radius_min + (s.radius_max - s.radius_min) * rng.next();
        const Vec3 j(jitter * (2 * rng.next() - 1), jitter * (2 * rng.next() - 1),
                     jitter * (2 * rng.next() - 1));
        sx.push_back(site + j);
        sr.push_back(r);
      }
  }
}

// The settle world's settings: background damping, the soil's own step (the held plant's small spheres
// do not integrate), no energy tracking, and only the NaN guard of the overlap checks.
dem::WorldSettings settle_settings(const Model& plant, const BinConfig& cfg) {
  const SoilSpec& s = cfg.soil;
  dem::WorldSettings ws;
  ws.global_damping = cfg.settle.damping;
  ws.time_step = soil_time_step(plant, cfg);
  ws.force_time_step = true;  // the held plant's small spheres do not integrate: the soil sets the step
  ws.skin = 0.5 * s.radius_min;
  ws.track_energy = false;
  // The held plant's spheres overlap one another (clump members, bonded neighbours) and, held, never
  // move: the engine's overlap guard would stop at step 0, so only its NaN guard stays on here.
  ws.max_overlap_fraction = 1e9;
  return ws;
}

// Walls, the plant held at `offset`, then the soil spheres (from particle `first` on); returns the
// plant's particle indices.
std::vector<int> fill_settle_world(dem::World& w, const Model& plant, const BinConfig& cfg,
                                   const Vec3& offset, const std::vector<Vec3>& sx,
                                   const std::vector<double>& sr, const std::string& where, int& first) {
  // Settled without cohesion (see soil_bed.hpp): the JKR surface energy acts from the pull on.
  SoilContact settle_contact = cfg.soil.contact;
  settle_contact.surface_energy = 0.0;
  const MaterialMap mats = setup_materials(w, plant, settle_contact, where, cfg.settle.rolling_friction);
  add_trough_walls(w, cfg.trough, mats.steel);
  const std::vector<int> plant_idx = add_plant(w, plant, mats, offset, true, where);
  first = w.particles().size();
  for (size_t i = 0; i < sx.size(); ++i) {
    dem::SphereDef d;
    d.material = mats.soil;
    d.radius = sr[i];
    d.contact_radius = soil_contact_radius(plant, cfg.soil, sr[i]);
    d.position = sx[i];
    w.add_sphere(d);
  }
  w.initialize();
  return plant_idx;
}

// The soil of a settle world running until it is still: kinetic energy over N m g d below the target
// once min_time has passed since the last start (the start of the settle, or the last plant move).
struct Settling {
  dem::World& w;
  const SettleSpec& spec;
  const Progress& say;
  int first = 0, count = 0;
  double scale = 0.0;  // J, N m g d of the mean soil sphere
  std::chrono::steady_clock::time_point last_say;
  double t_start = 0.0;

  // Runs check_interval at a time until still; the final ratio. StageError past max_time.
  double run() {
    double ratio = 1e300;
    while (true) {
      w.run_until(w.time() + spec.check_interval);
      int fast = first;
      ratio = kinetic_ratio(w, first, count, scale, &fast);
      report(ratio, fast);
      if (w.time() - t_start >= spec.min_time && ratio < spec.kinetic_ratio) return ratio;
      if (w.time() > spec.max_time)
        throw StageError("soil bed", "the bed did not settle within " + num(spec.max_time) +
                                         " s (KE / (N m g d) = " + format_number("%.2e", ratio) +
                                         ", target " + format_number("%.0e", spec.kinetic_ratio) +
                                         "); raise SettleSpec::max_time or the damping");
    }
  }

  // A progress line every 5 s of wall time, naming the fastest sphere.
  void report(double ratio, int fast) {
    const auto now = std::chrono::steady_clock::now();
    if (!(std::chrono::duration<double>(now - last_say).count() > 5.0)) return;
    last_say = now;
    const Vec3& xf = w.particles().x[fast];
    say("  settling: t = " + format_number("%.3f", w.time()) + " s, KE / (N m g d) = " +
        format_number("%.2e", ratio) + " (target " + format_number("%.0e", spec.kinetic_ratio) +
        "); fastest sphere " + format_number("%.3g", w.particles().v[fast].norm()) + " m/s at (" +
        format_number("%.0f", xf.x() * 1e3) + ", " + format_number("%.0f", xf.y() * 1e3) + ", " +
        format_number("%.0f", xf.z() * 1e3) + ") mm");
  }
};

void take_soil(const dem::World& w, int first, SettledBed& bed) {
  bed.x.assign(w.particles().x.begin() + first, w.particles().x.end());
  bed.r.assign(w.particles().r.begin() + first, w.particles().r.end());
}

// After the first settle: while the measured surface misses the plant's planting depth by more than the
// tolerance, move the held plant by the miss, slowly, and let the soil settle again.
void meet_the_surface(Settling& settling, const std::vector<int>& plant_idx, const BinConfig& cfg,
                      double rmean, SettledBed& bed) {
  dem::World& w = settling.w;
  for (int k = 0; k < cfg.settle.max_shifts; ++k) {
    const double miss = bed.surface - bed.plant_offset.z();
    if (std::abs(miss) <= cfg.settle.surface_tolerance * 2.0 * rmean) break;
    const long n = std::max(1L, std::lround(std::abs(miss) / (cfg.settle.shift_speed * w.dt())));
    const double v = miss / (static_cast<double>(n) * w.dt());
    settling.say("  surface at " + num(bed.surface * 1e3) + " mm, plant planted for " +
                 num(bed.plant_offset.z() * 1e3) + " mm: moving the plant by " + num(miss * 1e3) + " mm");
    auto& pm = w.particles_mutable();
    for (int i : plant_idx) pm.v[i] = Vec3(0, 0, v);
    w.run_steps(n);
    for (int i : plant_idx) pm.v[i] = Vec3::Zero();
    bed.plant_offset.z() += v * static_cast<double>(n) * w.dt();
    ++bed.shifts;
    settling.t_start = w.time();
    bed.kinetic_ratio = settling.run();
    take_soil(w, settling.first, bed);
    bed.surface = measure_surface(bed.x, bed.r, cfg.trough);
  }
}

}  // namespace

SettledBed prepare_bed(const Model& plant, const BinConfig& cfg, const fs::path& cache_dir,
                       const std::string& where, const Progress& progress, int threads) {
  const Progress say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  check_plant_model(plant, where);
  check_plant_fits(plant, cfg, where);
  SettledBed bed;
  bed.key = bed_key(plant, cfg);
  const fs::path file = cache_dir / ("bed-" + cfg.name + "-" + bed.key + ".txt");
  if (load_bed(file, bed.key, bed)) {
    say("soil bed " + bed.key + ": loaded from " + file.string() + " (" + std::to_string(bed.x.size()) +
        " spheres)");
    return bed;
  }
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  if (ec)
    throw InputError(cache_dir.string(), "cannot create the bed cache folder: " + ec.message(),
                     "pass --bed-cache DIR with a writable folder");

  // The settle world: walls, the plant held, the soil free, background damping.
  const SoilSpec& s = cfg.soil;
  const int count = soil_count(plant, cfg);
  bed.plant_offset = Vec3(0.5 * cfg.trough.length, 0.5 * cfg.trough.width, predicted_surface(plant, cfg));
  std::vector<Vec3> sx;
  std::vector<double> sr;
  place_soil(plant, cfg, bed.plant_offset, count, sx, sr);
  dem::World w(settle_settings(plant, cfg));
  w.set_threads(threads);
  int first = 0;
  const std::vector<int> plant_idx = fill_settle_world(w, plant, cfg, bed.plant_offset, sx, sr, where, first);
  say("soil bed " + bed.key + ": settling " + std::to_string(count) + " spheres around " +
      std::to_string(plant_idx.size()) + " plant particles (dt " + num(w.dt()) + " s)");

  const double rmean = 0.5 * (s.radius_min + s.radius_max);
  const double density = base_material(plant, "soil").density;
  const double scale =
      count * (4.0 / 3.0 * M_PI * mean_cube(s.radius_min, s.radius_max) * density) * 9.81 * 2.0 * rmean;
  const auto wall0 = std::chrono::steady_clock::now();
  Settling settling{w, cfg.settle, say, first, count, scale, wall0, 0.0};
  bed.kinetic_ratio = settling.run();
  take_soil(w, first, bed);
  bed.surface = measure_surface(bed.x, bed.r, cfg.trough);
  meet_the_surface(settling, plant_idx, cfg, rmean, bed);
  bed.settle_time = w.time();
  bed.steps = w.step_count();
  bed.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  bed.file = file;
  save_bed(bed, cfg.name);
  say("soil bed " + bed.key + ": settled in " + format_number("%.3f", bed.settle_time) + " s simulated (" +
      format_number("%.1f", bed.wall_seconds) + " s wall), surface " + num(bed.surface * 1e3) +
      " mm, plant at " + num(bed.plant_offset.z() * 1e3) + " mm; saved " + file.string());
  return bed;
}

}  // namespace plantdem::pull
