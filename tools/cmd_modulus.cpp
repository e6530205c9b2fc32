// `plantdem modulus CSV --span MM --diameter MM --wall MM`: the elastic modulus of a petiole from a
// measured three-point bending curve (paper eqs 2-3), as the paper did for its 20 petioles.
// The CSV has a deflection column (deflection_mm, deflection_m, displacement_mm, ...) and a force
// column (force_N or force_kN); the unit is read from the column name.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"
#include "analysis/modulus.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

struct Args {
  std::string csv, json_path;
  double span_mm = 0, diameter_mm = 0, wall_mm = 0;
};

/// Finds a column whose name starts with one of `stems` and ends in a known unit; returns the SI scale.
std::pair<std::size_t, double> unit_column(const analysis::CsvTable& t, const std::vector<std::string>& stems,
                                           const std::vector<std::pair<std::string, double>>& units,
                                           const std::string& what) {
  for (std::size_t j = 0; j < t.columns.size(); ++j) {
    const std::string& c = t.columns[j];
    for (const auto& s : stems) {
      if (c.rfind(s, 0) != 0) continue;
      const std::string rest = c.substr(s.size());
      for (const auto& [u, scale] : units)
        if (rest == "_" + u || rest == " [" + u + "]" || rest == "[" + u + "]" || rest == " (" + u + ")")
          return {j, scale};
    }
  }
  throw InputError(t.source, "no " + what + " column with a unit in its name",
                   "name it e.g. '" + stems.front() + "_" + units.front().first + "'");
}

void run(const Args& a) {
  for (auto [v, opt] : {std::pair{a.span_mm, "--span"}, {a.diameter_mm, "--diameter"}, {a.wall_mm, "--wall"}})
    if (!(v > 0)) throw InputError(opt, "must be a positive length in mm", "e.g. --span 40 --diameter 12 --wall 2");
  if (2 * a.wall_mm > a.diameter_mm)
    throw InputError("--wall", "wall thickness exceeds the radius", "give h <= d/2 (h = d/2 is a solid rod)");
  check_outputs({{"CSV", a.csv}}, {{"--json", a.json_path}});
  const auto t = analysis::read_csv_table(a.csv);
  const auto [dcol, dscale] = unit_column(t, {"deflection", "displacement"}, {{"mm", 1e-3}, {"m", 1.0}}, "deflection");
  const auto [fcol, fscale] = unit_column(t, {"force", "load"}, {{"N", 1.0}, {"kN", 1e3}}, "force");
  std::vector<double> s, f;
  for (const auto& r : t.rows) s.push_back(r[dcol] * dscale), f.push_back(r[fcol] * fscale);
  const auto fit = analysis::fit_elastic_slope(s, f, a.csv);
  const double span = a.span_mm * 1e-3;
  const double I = analysis::hollow_circle_second_moment(a.diameter_mm * 1e-3, a.wall_mm * 1e-3);
  const double E = analysis::three_point_bending_modulus(fit.slope, span, I);
  std::cout << "modulus_pa = " << E << "  (slope " << fit.slope << " N/m over samples " << fit.first + 1 << "-"
            << fit.last + 1 << ", R^2 " << fit.r_squared << "; I = " << I << " m^4)\n";
  if (!a.json_path.empty()) {
    const nlohmann::json j = {{"csv", a.csv},
                              {"modulus_pa", E},
                              {"slope_n_per_m", fit.slope},
                              {"r_squared", fit.r_squared},
                              {"window_samples", {fit.first + 1, fit.last + 1}},
                              {"elastic_limit_deflection_mm", fit.elastic_limit_deflection * 1e3},
                              {"peak_force_n", fit.peak_force},
                              {"second_moment_m4", I},
                              {"span_mm", a.span_mm},
                              {"diameter_mm", a.diameter_mm},
                              {"wall_mm", a.wall_mm}};
    write_text_atomically(a.json_path, j.dump(2) + "\n");
  }
}

}  // namespace

void register_modulus(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("modulus", "Elastic modulus from a measured three-point bending curve (paper eq 3)");
  c->add_option("csv", args->csv, "Force-deflection CSV (columns e.g. deflection_mm, force_N)")->required();
  c->add_option("--span", args->span_mm, "Distance between the supports, mm")->required();
  c->add_option("--diameter", args->diameter_mm, "Outer diameter of the petiole, mm")->required();
  c->add_option("--wall", args->wall_mm, "Wall thickness of the petiole, mm")->required();
  c->add_option("--json", args->json_path, "Write the result as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
