// `plantdem calibrate --evaluations CSV`: the steepest-ascent analysis of a calibration climb from
// evaluations already made (e.g. the paper's Table 5), without running a simulation. Columns:
// step, X1..X5 (SI; X5 as printed), F_C, R_C, F_L, R_L.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "analysis/csv_table.hpp"
#include "analysis/steepest_ascent.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

using nlohmann::json;

struct Args {
  std::string evaluations, json_path, fit = "quadratic";
};

const std::vector<std::string> kParams = {"X1", "X2", "X3", "X4", "X5"};
const std::vector<std::string> kIndices = {"R_C", "R_L"};

json fit_json(const analysis::PolyFit& f, double optimum) {
  return {{"coefficients_from_constant", std::vector<double>(f.coeffs.data(), f.coeffs.data() + f.coeffs.size())},
          {"r_squared", f.r_squared},
          {"optimum_step", optimum},
          {"index_at_optimum", f.eval(optimum)}};
}

void run(const Args& a) {
  analysis::FitDegree degree;
  if (a.fit == "quadratic") degree = analysis::FitDegree::quadratic;
  else if (a.fit == "cubic") degree = analysis::FitDegree::cubic;
  else throw InputError("--fit", "'" + a.fit + "' is not a fit", "use quadratic or cubic");

  const auto table = analysis::read_csv_table(a.evaluations);
  const std::size_t step_col = table.column("step");
  std::vector<std::size_t> pcols, icols;
  for (const auto& p : kParams) pcols.push_back(table.column(p));
  for (const auto& i : kIndices) icols.push_back(table.column(i));
  std::vector<analysis::ClimbRow> rows;
  for (const auto& r : table.rows) {
    analysis::ClimbRow row{r[step_col], {}, {}};
    for (auto c : pcols) row.params.push_back(r[c]);
    for (auto c : icols) row.indices.push_back(r[c]);
    rows.push_back(std::move(row));
  }
  const auto res = analysis::analyse_climb(rows, kIndices, degree, a.evaluations);

  json fits = json::object();
  for (const auto& f : res.fits)
    fits[f.name] = {{"quadratic", fit_json(f.quadratic, f.quadratic_optimum)},
                    {"cubic", fit_json(f.cubic, f.cubic_optimum)}};
  json params = json::object();
  for (std::size_t k = 0; k < kParams.size(); ++k) params[kParams[k]] = res.optimum_params[k];
  json indices = json::object();
  for (std::size_t k = 0; k < kIndices.size(); ++k) indices[kIndices[k]] = res.optimum_indices[k];
  const json out = {{"method", "steepest-ascent"},
                    {"evaluations", a.evaluations},
                    {"steps", rows.size()},
                    {"fit_used", a.fit},
                    {"fits", fits},
                    {"optimum", {{"step", res.optimum_step}, {"params", params}, {"indices", indices}}}};

  std::cout << "steepest ascent over " << rows.size() << " steps (" << a.evaluations << ")\n";
  for (const auto& f : res.fits)
    std::cout << "  " << f.name << ": quadratic peak at step " << f.quadratic_optimum << " (R^2 "
              << f.quadratic.r_squared << "), cubic peak at step " << f.cubic_optimum << " (R^2 "
              << f.cubic.r_squared << ")\n";
  std::cout << "optimum (" << a.fit << " fits, mean step) x = " << res.optimum_step << ":";
  for (std::size_t k = 0; k < kParams.size(); ++k) std::cout << " " << kParams[k] << "=" << res.optimum_params[k];
  std::cout << "\n";
  if (!a.json_path.empty()) write_text_atomically(a.json_path, out.dump(2) + "\n");
}

}  // namespace

void register_calibrate(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("calibrate", "Calibration analysis (steepest ascent of a climb of evaluations)");
  c->add_option("--evaluations", args->evaluations,
                "CSV of evaluations: step,X1,X2,X3,X4,X5,F_C,R_C,F_L,R_L (SI units)")
      ->required();
  c->add_option("--fit", args->fit, "Fit whose optima define the optimum step: quadratic (paper's text) or cubic");
  c->add_option("--json", args->json_path, "Write the analysis as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
