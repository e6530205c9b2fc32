// The result cache's file format (pull/result_cache.hpp).
#include "pull/result_cache.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "plantdem/version.hpp"

namespace plantdem::pull {

namespace {

using nlohmann::json;

json json_number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double get(const json& j, const char* k) {
  const json& x = j.at(k);
  return x.is_null() ? std::nan("") : x.get<double>();
}

}  // namespace

std::filesystem::path default_pull_cache() { return default_bed_cache() / "pulls"; }

std::filesystem::path result_cache_file(const std::filesystem::path& dir, const std::string& key) {
  return dir / (key + ".json");
}

std::string result_cache_text(const PullResult& r, const std::string& key) {
  json j;
  j["format"] = kCacheFormat;
  j["format_version"] = kCacheVersion;
  j["plantdem_version"] = kVersion;
  j["key"] = key;
  j["config"] = r.config;
  j["pull_speed_m_s"] = r.spec.speed;
  for (const auto& [name, v] :
       std::initializer_list<std::pair<const char*, double>>{{"t_touch", r.t_touch},
                                                             {"t_pull_start", r.t_pull_start},
                                                             {"t_slip_stop", r.t_slip_stop},
                                                             {"f_c_slip_stop", r.f_c_slip_stop},
                                                             {"f_l_peak", r.f_l_peak},
                                                             {"t_peak", r.t_peak},
                                                             {"t_detach", r.t_detach},
                                                             {"f_l_hang", r.f_l_hang},
                                                             {"plant_mass", r.plant_mass},
                                                             {"carried_soil_mass", r.carried_soil_mass},
                                                             {"hanging_weight", r.hanging_weight},
                                                             {"mass_start", r.mass_start},
                                                             {"mass_end", r.mass_end},
                                                             {"energy_kinetic_end", r.energy_kinetic_end},
                                                             {"energy_elastic_end", r.energy_elastic_end},
                                                             {"dt", r.dt},
                                                             {"rayleigh", r.rayleigh},
                                                             {"wall_seconds", r.wall_seconds},
                                                             {"surface", r.surface}})
    j[name] = json_number(v);
  j["detached"] = r.detached;
  j["ledger_consistent"] = r.ledger_consistent;
  j["carried_soil"] = r.carried_soil;
  j["soil_particles"] = r.soil_particles;
  j["plant_particles"] = r.plant_particles;
  j["particles_start"] = r.particles_start;
  j["particles_end"] = r.particles_end;
  j["particles_outside"] = r.particles_outside;
  j["steps"] = r.steps;
  j["notes"] = r.notes;
  json bonds = json::array();
  for (const BondTally& b : r.bonds)
    bonds.push_back({{"kind", b.kind}, {"formed", b.formed}, {"broken", b.broken}});
  j["bonds"] = bonds;
  // Samples as columns: compact, and each column reads back into one vector.
  json cols;
  auto column = [&](const char* name, auto field) {
    json c = json::array();
    for (const Sample& s : r.samples) c.push_back(json_number(static_cast<double>(field(s))));
    cols[name] = std::move(c);
  };
  column("t", [](const Sample& s) { return s.t; });
  column("f_l1", [](const Sample& s) { return s.f_l1; });
  column("f_l2", [](const Sample& s) { return s.f_l2; });
  column("f_c", [](const Sample& s) { return s.f_c; });
  column("eta", [](const Sample& s) { return s.eta; });
  column("v_plate", [](const Sample& s) { return s.v_plate; });
  column("v_plant", [](const Sample& s) { return s.v_plant; });
  column("rise", [](const Sample& s) { return s.rise; });
  column("gap", [](const Sample& s) { return s.gap; });
  column("corm_bottom", [](const Sample& s) { return s.corm_bottom; });
  column("soil_bonds", [](const Sample& s) { return s.soil_bonds; });
  column("anchoring_bonds", [](const Sample& s) { return s.anchoring_bonds; });
  j["samples"] = cols;
  j["complete"] = true;
  return j.dump() + "\n";
}

std::optional<PullResult> parse_result_cache(const std::string& text, const std::string& key,
                                             const PullSpec& spec) {
  try {
    const json j = json::parse(text);
    if (j.at("format") != kCacheFormat || j.at("format_version") != kCacheVersion || j.at("key") != key ||
        j.at("complete") != true)
      return std::nullopt;
    PullResult r;
    r.spec = spec;
    r.config = j.at("config").get<std::string>();
    r.t_touch = get(j, "t_touch");
    r.t_pull_start = get(j, "t_pull_start");
    r.t_slip_stop = get(j, "t_slip_stop");
    r.f_c_slip_stop = get(j, "f_c_slip_stop");
    r.f_l_peak = get(j, "f_l_peak");
    r.t_peak = get(j, "t_peak");
    r.t_detach = get(j, "t_detach");
    r.f_l_hang = get(j, "f_l_hang");
    r.plant_mass = get(j, "plant_mass");
    r.carried_soil_mass = get(j, "carried_soil_mass");
    r.hanging_weight = get(j, "hanging_weight");
    r.mass_start = get(j, "mass_start");
    r.mass_end = get(j, "mass_end");
    r.energy_kinetic_end = get(j, "energy_kinetic_end");
    r.energy_elastic_end = get(j, "energy_elastic_end");
    r.dt = get(j, "dt");
    r.rayleigh = get(j, "rayleigh");
    r.wall_seconds = get(j, "wall_seconds");
    r.surface = get(j, "surface");
    r.detached = j.at("detached").get<bool>();
    r.ledger_consistent = j.at("ledger_consistent").get<bool>();
    r.carried_soil = j.at("carried_soil").get<int>();
    r.soil_particles = j.at("soil_particles").get<int>();
    r.plant_particles = j.at("plant_particles").get<int>();
    r.particles_start = j.at("particles_start").get<int>();
    r.particles_end = j.at("particles_end").get<int>();
    r.particles_outside = j.at("particles_outside").get<int>();
    r.steps = j.at("steps").get<long>();
    r.notes = j.at("notes").get<std::vector<std::string>>();
    for (const json& b : j.at("bonds"))
      r.bonds.push_back(
          {b.at("kind").get<std::string>(), b.at("formed").get<int>(), b.at("broken").get<int>()});
    const json& c = j.at("samples");
    const std::size_t n = c.at("t").size();
    auto col = [&](const char* name) {
      const json& v = c.at(name);
      if (v.size() != n) throw std::runtime_error("column length");
      std::vector<double> out;
      out.reserve(n);
      for (const json& x : v) out.push_back(x.is_null() ? std::nan("") : x.get<double>());
      return out;
    };
    const auto t = col("t"), l1 = col("f_l1"), l2 = col("f_l2"), fc = col("f_c"), eta = col("eta"),
               vp = col("v_plate"), vq = col("v_plant"), rise = col("rise"), gap = col("gap"),
               cb = col("corm_bottom"), sb = col("soil_bonds"), ab = col("anchoring_bonds");
    r.samples.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      Sample& s = r.samples[i];
      s.t = t[i];
      s.f_l1 = l1[i];
      s.f_l2 = l2[i];
      s.f_c = fc[i];
      s.eta = eta[i];
      s.v_plate = vp[i];
      s.v_plant = vq[i];
      s.rise = rise[i];
      s.gap = gap[i];
      s.corm_bottom = cb[i];
      s.soil_bonds = static_cast<int>(sb[i]);
      s.anchoring_bonds = static_cast<int>(ab[i]);
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace plantdem::pull
