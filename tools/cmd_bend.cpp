// `plantdem bend PLANT.h5|RECIPE.toml [--span MM] [--speed MM_PER_MIN] [--json F]`: the paper's
// three-point bending test of a petiole (section 2.1.2, eqs 2-3) run in the bundled solver on a segment
// of the plant's petiole (builder/bend_test.hpp, docs/bend.md). Prints the modulus and the target; the
// JSON has the whole test, the curve included.
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "builder/bend_test.hpp"
#include "builder/recipe.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/io/model_file.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "tools/bend_report.hpp"
#include "tools/commands.hpp"
#include "tools/plant_job.hpp"

namespace plantdem::tools {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct BendArgs {
  std::string input, petiole, json_path, curve_path;
  double span_mm = 40.0, length_mm = 50.0, speed_mm_min = 60.0, deflection_mm = 0.0, periods = 40.0;
  double support_friction = 0.0;
  double target = 0.0;
  bool has_target = false;  ///< --target-modulus given
  bool quiet = false;
};

std::string num(double v, const char* f = "%.6g") { return support::format_number(f, v); }

}  // namespace

json bend_report_json(const builder::BendSetup& s, const builder::BendOptions& o, const builder::BendResult& r,
                      bool with_curve) {
  json j = {
      {"source", s.source},
      {"petiole", s.petiole_name},
      {"modulus_pa", r.modulus},
      {"target_modulus_pa", s.target_modulus},
      {"target_source", s.target_source},
      {"relative_error", r.modulus / s.target_modulus - 1.0},
      {"span_mm", r.span * 1e3},
      {"span_source", "assumption: the paper prints no span; its specimens were the 50 mm piece cut 5-10 cm above "
                      "the soil, so 40 mm leaves 5 mm over each support"},
      {"segment_length_mm", r.segment_length * 1e3},
      {"diameter_mm", s.diameter * 1e3},
      {"wall_mm", s.wall * 1e3},
      {"second_moment_m4", r.second_moment},
      {"particle_radius_mm", s.particle_radius * 1e3},
      {"contact_radius_factor", s.contact_radius_factor},
      {"particles", r.particles},
      {"bonds", {{"count", r.bonds}, {"broken", r.broken_bonds}}},
      {"bond",
       {{"normal_stiffness_n_m3", s.bond.normal_stiffness},
        {"shear_stiffness_n_m3", s.bond.shear_stiffness},
        {"normal_strength_pa", s.bond.normal_strength},
        {"shear_strength_pa", s.bond.shear_strength}}},
      {"bond_bending_stiffness_n_m2", r.bond_bending_stiffness},
      {"slope_n_per_m", r.slope},
      {"r_squared", r.r_squared},
      {"fit_window_samples", {r.fit_first, r.fit_last}},
      {"fit_window_deflection_mm", {r.curve[r.fit_first].deflection * 1e3, r.curve[r.fit_last].deflection * 1e3}},
      {"peak_force_n", r.peak_force},
      {"max_deflection_mm", r.max_deflection * 1e3},
      {"rig_speed_mm_per_min", r.rig_speed * 6e4},
      {"simulated_speed_mm_per_min", r.simulated_speed * 6e4},
      {"quasi_static",
       {{"first_bending_period_s", r.first_period},
        {"loading_time_s", r.loading_time},
        {"loading_time_over_period", r.loading_time / r.first_period},
        {"loading_periods_planned", o.loading_periods},
        {"kinetic_to_elastic_max_in_fit", r.kinetic_to_elastic_max},
        {"kinetic_to_elastic_at_end", r.kinetic_to_elastic_end},
        {"global_damping_per_s", r.damping},
        {"damping_ratio_first_mode", o.damping_ratio}}},
      {"support_friction", o.support_friction},
      {"time_step_s", r.time_step},
      {"steps", r.steps},
  };
  if (with_curve) {
    json c = {{"time_s", json::array()},        {"nose_travel_mm", json::array()}, {"deflection_mm", json::array()},
              {"force_n", json::array()},       {"support_force_n", json::array()}, {"kinetic_j", json::array()},
              {"elastic_j", json::array()},     {"broken_bonds", json::array()}};
    for (const auto& p : r.curve) {
      c["time_s"].push_back(p.time);
      c["nose_travel_mm"].push_back(p.nose_travel * 1e3);
      c["deflection_mm"].push_back(p.deflection * 1e3);
      c["force_n"].push_back(p.force);
      c["support_force_n"].push_back(p.support_force);
      c["kinetic_j"].push_back(p.kinetic);
      c["elastic_j"].push_back(p.elastic);
      c["broken_bonds"].push_back(p.broken_bonds);
    }
    j["curve"] = c;
  }
  return j;
}

void write_bend_curve_csv(const fs::path& file, const builder::BendSetup& s, const builder::BendResult& r) {
  std::string t = "# synthetic: virtual three-point bending test (plantdem bend), not a measurement\n"
                  "# the loading branch the modulus fit used (after the start-up, deflection rising)\n";
  t += "# source = " + s.source + "\n# petiole = " + s.petiole_name + "\n# span_mm = " + num(r.span * 1e3) +
       "\n# diameter_mm = " + num(s.diameter * 1e3) + "\n# wall_mm = " + num(s.wall * 1e3) +
       "\n# simulated_speed_mm_per_min = " + num(r.simulated_speed * 6e4) + "\n";
  t += "time_s,nose_travel_mm,deflection_mm,force_N,support_force_N,kinetic_J,elastic_J,broken_bonds\n";
  for (std::size_t k : r.fit_samples) {
    const builder::BendSample& p = r.curve[k];
    t += num(p.time, "%.9g") + "," + num(p.nose_travel * 1e3, "%.9g") + "," + num(p.deflection * 1e3, "%.9g") + "," +
         num(p.force, "%.9g") + "," + num(p.support_force, "%.9g") + "," + num(p.kinetic, "%.9g") + "," +
         num(p.elastic, "%.9g") + "," + std::to_string(p.broken_bonds) + "\n";
  }
  write_text_atomically(file, t);
}

void check_target_modulus(double target, const std::string& fix) {
  if (!(target > 0.0)) throw InputError("--target-modulus", "must be a positive modulus in Pa", fix);
}

void set_target_modulus(builder::BendSetup& setup, double target) {
  setup.target_modulus = target;
  setup.target_source = "--target-modulus";
}

namespace {

void run_bend(const BendArgs& a) {
  // Options first: a bad value fails before any file is read.
  if (!(a.speed_mm_min > 0.0))
    throw InputError("--speed", "is " + num(a.speed_mm_min) + " mm/min; the loading speed must be positive",
                     "e.g. --speed 60 (the paper's 60 mm/min)");
  if (!(a.span_mm > 0.0)) throw InputError("--span", "must be a positive length in mm", "e.g. --span 40");
  if (!(a.length_mm > 0.0)) throw InputError("--length", "must be a positive length in mm", "e.g. --length 50");
  if (a.support_friction < 0.0)
    throw InputError("--support-friction", "must not be negative", "0 for rollers, e.g. 0.6135 (Table 2, petiole-steel)");
  if (a.deflection_mm < 0.0) throw InputError("--deflection", "must not be negative", "e.g. --deflection 0.08");
  if (a.span_mm > a.length_mm)
    throw InputError("--span", "span " + num(a.span_mm) + " mm is longer than the segment (--length " +
                     num(a.length_mm) + " mm)", "give a span shorter than the segment, e.g. --span 40 --length 50");
  if (a.has_target) check_target_modulus(a.target, "e.g. --target-modulus 1.67e8");
  const fs::path in(a.input);
  const std::string ext = in.extension().string();
  if (ext != ".h5" && ext != ".toml")
    throw InputError(a.input, "unknown file type '" + ext + "'",
                     "give a plant model (.h5, from plantdem build) or a plant recipe (.toml)");
  std::string why;
  if (!exists_or_why(in, why)) throw InputError(a.input, why.empty() ? "no such file" : why, "check the path");
  // Neither output may be the input (or a corm file its recipe reads) or the other, and both must be
  // writable, before the test runs.
  std::vector<NamedPath> inputs = {{"INPUT", in}};
  std::optional<builder::PlantRecipe> recipe;
  if (ext == ".toml") {
    recipe = builder::parse_recipe(in);
    for (auto& r : recipe_inputs(*recipe)) inputs.push_back(std::move(r));
  }
  check_outputs(inputs, {{"--curve", a.curve_path}, {"--json", a.json_path}});
  builder::BendSetup s = recipe ? builder::bend_setup_from_recipe(*recipe, a.petiole)
                                : builder::bend_setup_from_model(io::read_model(in), a.input, a.petiole);
  if (a.has_target) set_target_modulus(s, a.target);
  builder::BendOptions o;
  o.span = a.span_mm * 1e-3;
  o.segment_length = a.length_mm * 1e-3;
  o.rig_speed = a.speed_mm_min / 6e4;
  o.max_deflection = a.deflection_mm * 1e-3;
  o.loading_periods = a.periods;
  o.support_friction = a.support_friction;
  const builder::PetioleSegment seg = builder::make_petiole_segment(s, o.segment_length);
  if (!a.quiet)
    std::cerr << "bend: " << s.petiole_name << " segment, " << seg.particles.size() << " particles, "
              << seg.bonds.size() << " bonds, d " << s.diameter * 1e3 << " mm, wall " << s.wall * 1e3 << " mm, span "
              << a.span_mm << " mm\n";
  const builder::BendResult r = builder::run_bend_test(s, seg, o);
  std::cout << "modulus_pa = " << num(r.modulus) << "  (target " << num(s.target_modulus) << " Pa, "
            << num(100.0 * (r.modulus / s.target_modulus - 1.0), "%+.2f") << " %; slope " << num(r.slope)
            << " N/m, R^2 " << num(r.r_squared, "%.4f") << "; " << r.broken_bonds << " of " << r.bonds
            << " bonds broken; simulated at " << num(r.simulated_speed * 6e4) << " mm/min, loading "
            << num(r.loading_time / r.first_period, "%.0f") << " first periods, E_kin/E_el <= "
            << num(r.kinetic_to_elastic_max, "%.2g") << ")\n";
  if (!a.curve_path.empty()) write_bend_curve_csv(a.curve_path, s, r);
  if (!a.json_path.empty()) write_text_atomically(a.json_path, bend_report_json(s, o, r, true).dump(2) + "\n");
}

}  // namespace

void register_bend(CLI::App& app) {
  auto args = std::make_shared<BendArgs>();
  CLI::App* c = app.add_subcommand("bend", "Virtual three-point bending test of a petiole segment (paper eq 3)");
  c->add_option("input", args->input, "Plant model (.h5, from plantdem build) or plant recipe (.toml)")->required();
  c->add_option("--petiole", args->petiole, "Petiole to cut the segment from (default: the first, the main petiole)");
  c->add_option("--span", args->span_mm, "Support span, mm (default 40: the paper prints none, see docs/bend.md)");
  c->add_option("--length", args->length_mm, "Segment length, mm (default 50: the paper's 5-10 cm piece)");
  c->add_option("--speed", args->speed_mm_min,
                "Loading speed of the rig, mm/min (default 60, the paper's); the solver runs at a quasi-static "
                "rate no slower than needed, and reports it");
  c->add_option("--deflection", args->deflection_mm, "End the test at this midspan deflection, mm (default span/500)");
  c->add_option("--target-modulus", args->target,
                "Modulus the test is compared with, Pa (default: the petiole material's, Table 1's 1.67e8)");
  c->add_option("--periods", args->periods, "Loading time in first bending periods (default 40)");
  c->add_option("--support-friction", args->support_friction,
                "Petiole-support friction coefficient (default 0: rollers, the simply supported beam of eq 3)");
  c->add_option("--curve", args->curve_path, "Write the load-deflection curve as CSV (readable by plantdem modulus)");
  c->add_option("--json", args->json_path, "Write the result, curve included, as JSON");
  c->add_flag("-q,--quiet", args->quiet, "No progress lines");
  c->callback([args, c] {
    args->has_target = c->count("--target-modulus") > 0;
    run_bend(*args);
  });
}

}  // namespace plantdem::tools
