// The run folder of a pull; see pull_output.hpp.
#include "pull/pull_output.hpp"

#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "plantdem/version.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/find_program.hpp"
#include "support/format.hpp"
#include "support/gnuplot.hpp"

namespace plantdem::pull {

namespace fs = std::filesystem;

namespace {
// Nine significant digits: the measured-data files' precision.
std::string g(double v) { return support::format_number("%.9g", v); }
}  // namespace

std::string sensors_csv(const PullResult& r, const SettledBed& bed, const BinConfig& cfg,
                        const RunInfo& info) {
  std::ostringstream o;
  o << "# plantdem pull: simulated clamp-and-pull bench (paper 2.3), " << cfg.name << " configuration\n";
  o << "# pull_speed_m_s = " << g(r.spec.speed) << "\n";
  o << "# clamp_mode = " << clamp_mode_name(r.spec.mode) << "\n";
  if (r.spec.mode == ClampMode::fixed_force) o << "# clamp_force_N = " << g(r.spec.clamp_force) << "\n";
  o << "# sample_rate_Hz = " << g(1.0 / r.spec.sample_interval) << "\n";
  o << "# plant = " << info.plant << "\n";
  if (!info.plant_id.empty()) o << "# plant_id = " << info.plant_id << "\n";
  o << "# quick = " << (cfg.name == "quick" ? "true" : "false") << "\n";
  o << "# simulated = true\n";
  o << "# clamp_speed_m_s = " << g(r.spec.clamp_speed) << "\n";
  o << "# plate_bottom_m = " << g(r.spec.plates.bottom) << "\n";
  if (r.t_slip_stop >= 0) o << "# F_C_at_slip_stop_N = " << g(r.f_c_slip_stop) << "\n";
  o << "# t_pull_start_s = " << g(r.t_pull_start) << "\n";
  if (r.t_slip_stop >= 0) o << "# t_slip_stop_s = " << g(r.t_slip_stop) << "\n";
  if (r.detached) o << "# t_detach_s = " << g(r.t_detach) << "\n";
  o << "# time_step_s = " << g(r.dt) << "\n";
  o << "# critical_bond_step_s = " << g(r.bond_step) << "\n";
  o << "# soil_bed = " << bed.key << "\n";
  o << "# soil_spheres = " << r.soil_particles << "\n";
  o << "# soil_surface_energy_J_m2 = " << g(cfg.soil.contact.surface_energy) << "\n";
  o << "# soil_bond_stiffness_N_m3 = " << g(cfg.soil.contact.bond_stiffness) << "\n";
  o << "# soil_bond_strength_Pa = " << g(cfg.soil.contact.bond_strength) << "\n";
  o << "# plantdem_version = " << kVersion << "\n";
  for (const std::string& s : cfg.scaling) o << "# scaling: " << s << "\n";
  for (const std::string& s : r.notes) o << "# note: " << s << "\n";
  o << "# forces and speeds are means over each sample interval; F_L1, F_L2: z force on the left and right "
       "plate\n";
  o << "time_s,F_L1_N,F_L2_N,F_L_N,F_C_N,eta,V_plate_m_s,V_plant_m_s,plate_rise_m,plate_gap_m,corm_bottom_m,"
       "soil_bonds_1,anchoring_bonds_1\n";
  for (const Sample& s : r.samples)
    o << g(s.t) << ',' << g(s.f_l1) << ',' << g(s.f_l2) << ',' << g(s.f_l1 + s.f_l2) << ',' << g(s.f_c) << ','
      << g(s.eta) << ',' << g(s.v_plate) << ',' << g(s.v_plant) << ',' << g(s.rise) << ',' << g(s.gap) << ','
      << g(s.corm_bottom) << ',' << s.soil_bonds << ',' << s.anchoring_bonds << '\n';
  return o.str();
}

std::string summary_json(const PullResult& r, const SettledBed& bed, const BinConfig& cfg,
                         const RunInfo& info, bool plot_written) {
  nlohmann::json j;
  j["plant"] = info.plant;
  j["plant_id"] = info.plant_id;
  j["config"] = cfg.name;
  j["pull_speed_m_s"] = r.spec.speed;
  j["clamp_mode"] = clamp_mode_name(r.spec.mode);
  if (r.spec.mode == ClampMode::fixed_force) j["clamp_force_N"] = r.spec.clamp_force;
  j["F_C_N"] = r.f_c_slip_stop;
  j["t_touch_s"] = r.t_touch;
  j["t_pull_start_s"] = r.t_pull_start;
  j["t_slip_stop_s"] = r.t_slip_stop >= 0 ? nlohmann::json(r.t_slip_stop) : nlohmann::json(nullptr);
  j["F_L_peak_N"] = r.f_l_peak;
  j["t_peak_s"] = r.t_peak;
  j["detached"] = r.detached;
  j["t_detach_s"] = r.detached ? nlohmann::json(r.t_detach) : nlohmann::json(nullptr);
  j["F_L_hang_N"] = r.f_l_hang;
  j["hanging_weight_N"] = r.hanging_weight;
  j["plant_mass_kg"] = r.plant_mass;
  j["carried_soil_kg"] = r.carried_soil_mass;
  j["carried_soil_spheres"] = r.carried_soil;
  nlohmann::json bonds = nlohmann::json::object();
  for (const BondTally& b : r.bonds) bonds[b.kind] = {{"formed", b.formed}, {"broken", b.broken}};
  j["bonds"] = bonds;
  j["bond_ledger_consistent"] = r.ledger_consistent;
  j["particles"] = {{"soil", r.soil_particles},
                    {"plant", r.plant_particles},
                    {"start", r.particles_start},
                    {"end", r.particles_end},
                    {"outside_trough", r.particles_outside}};
  j["mass_kg"] = {{"start", r.mass_start}, {"end", r.mass_end}};
  j["energy_end_J"] = {{"kinetic", r.energy_kinetic_end}, {"elastic", r.energy_elastic_end}};
  j["steps"] = r.steps;
  j["time_step_s"] = r.dt;
  j["rayleigh_step_s"] = r.rayleigh;
  j["bond_step_s"] = r.bond_step;
  j["simulated_s"] = r.samples.empty() ? 0.0 : r.samples.back().t;
  j["wall_s"] = r.wall_seconds;
  j["soil_bed"] = {{"key", bed.key},
                   {"file", bed.file.string()},
                   {"from_cache", bed.from_cache},
                   {"surface_m", bed.surface},
                   {"plant_surface_m", bed.plant_offset.z()},
                   {"settle_simulated_s", bed.settle_time},
                   {"settle_wall_s", bed.wall_seconds},
                   {"shifts", bed.shifts}};
  j["scaling"] = cfg.scaling;
  j["notes"] = r.notes;
  j["plot"] = plot_written ? nlohmann::json("pull.png") : nlohmann::json(nullptr);
  j["plantdem_version"] = kVersion;
  j["command"] = info.command;
  return j.dump(2) + "\n";
}

bool write_run(const fs::path& dir, const PullResult& r, const SettledBed& bed, const BinConfig& cfg,
               const RunInfo& info) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw InputError(dir.string(), "cannot create the run folder: " + ec.message(), "choose another -o");
  const std::string csv = sensors_csv(r, bed, cfg, info);
  write_text_atomically(dir / "sensors.csv", csv);
  // Plot: F_L and F_C against time, phase times as vertical lines. The plot is optional: without gnuplot,
  // or when it fails or its PNG cannot be placed, the run folder has no pull.png and summary.json says so.
  bool plotted = false;
  if (const fs::path gnuplot = find_program("gnuplot"); !gnuplot.empty()) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 1000,600\nset output 'pull.png'\n";
    gp << "set datafile separator ','\nset key top right noenhanced\nset grid\nset termoption noenhanced\n";
    gp << "set title 'pull " << g(r.spec.speed) << " m/s, " << clamp_mode_name(r.spec.mode) << " ("
       << cfg.name << " configuration)'\n";
    gp << "set xlabel 'time (s)'\nset ylabel 'force (N)'\n";
    if (r.t_pull_start >= 0)
      gp << "set arrow from " << g(r.t_pull_start) << ", graph 0 to " << g(r.t_pull_start)
         << ", graph 1 nohead dt 2\n";
    if (r.t_slip_stop >= 0)
      gp << "set arrow from " << g(r.t_slip_stop) << ", graph 0 to " << g(r.t_slip_stop)
         << ", graph 1 nohead dt 3\n";
    if (r.detached)
      gp << "set arrow from " << g(r.t_detach) << ", graph 0 to " << g(r.t_detach)
         << ", graph 1 nohead dt 4\n";
    gp << "plot 'sensors.csv' using 1:4 with lines lw 2 title 'F_L (pull)', "
       << "'' using 1:5 with lines lw 2 title 'F_C (clamp)', " << g(r.hanging_weight)
       << " with lines dt 2 title 'plant + carried soil weight'\n";
    try {
      support::draw_png(gnuplot, gp.str(), {{"sensors.csv", csv}}, "pull.png", [&](const fs::path& drawn) {
        write_atomically(dir / "pull.png", [&](const fs::path& t) {
          fs::copy_file(drawn, t, fs::copy_options::overwrite_existing);
        });
      });
      plotted = true;
    } catch (const std::runtime_error&) {
      // GnuplotError, or a temporary or the PNG that could not be written: the run stands without a plot.
    }
  }
  write_text_atomically(dir / "summary.json", summary_json(r, bed, cfg, info, plotted));
  return plotted;
}

}  // namespace plantdem::pull
