#include "calibration/report.hpp"

#include <cmath>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/find_program.hpp"
#include "support/format.hpp"
#include "support/gnuplot.hpp"

namespace plantdem::calibration {

namespace fs = std::filesystem;
using nlohmann::json;
using support::gnuplot_string;

namespace {

/// Nine significant digits: what the tables and plot data files have always carried.
std::string num9(double v) { return support::format_number("%.9g", v); }

struct Plot {
  std::string name;    ///< PNG file name without extension
  std::string script;  ///< gnuplot commands after `set output`
};

std::string poly_expr(const json& coeffs) {
  std::string e;
  for (std::size_t k = 0; k < coeffs.size(); ++k)
    e += (k ? "+" : "") + std::string("(") + num9(coeffs[k].get<double>()) + ")*x**" + std::to_string(k);
  return e;
}

std::vector<Plot> plots_for(const Evaluator& ev, const MethodResult& r, const fs::path& dir) {
  const Plan& plan = ev.plan();
  std::vector<Plot> plots;
  switch (plan.method) {
    case Method::single_factor: {
      for (const auto& f : r.result["factors"]) {
        const std::string name = f["name"].get<std::string>();
        std::ostringstream d;
        d << "# level R_C R_L index\n";
        double lo = 1e300, hi = 0;
        for (const auto& l : f["levels"]) {
          const double v = l["value"].get<double>();
          lo = std::min(lo, v), hi = std::max(hi, v);
          d << num9(v) << " " << num9(l["R_C"].get<double>()) << " " << num9(l["R_L"].get<double>()) << " "
            << num9(l["index"].get<double>()) << "\n";
        }
        write_text_atomically(dir / ("single_factor_" + name + ".dat"), d.str());
        std::string s = "set xlabel " + gnuplot_string(name + " (" + f["unit"].get<std::string>() + ")") +
                        "\nset ylabel \"correlation coefficient\"\nset key bottom right\nset grid\n";
        if (lo > 0 && hi / lo > 20) s += "set logscale x\n";
        s += "plot " + gnuplot_string("single_factor_" + name + ".dat") +
             " u 1:2 w lp pt 7 t \"R_C\", \"\" u 1:3 w lp pt 5 t \"R_L\"\n";
        plots.push_back({"single_factor_" + name, s});
      }
      break;
    }
    case Method::plackett_burman: {
      std::ostringstream d;
      d << "# factor effect_on_index significant\n";
      int k = 0;
      for (const auto& e : r.result["effects"]["index"])
        d << k++ << " " << gnuplot_string(e["name"].get<std::string>()) << " "
          << num9(e["effect"].get<double>()) << " " << (e["significant"].get<bool>() ? 1 : 0) << "\n";
      write_text_atomically(dir / "plackett_burman_effects.dat", d.str());
      plots.push_back(
          {"plackett_burman_effects",
           "set style fill solid 0.6\nset boxwidth 0.6\nset ylabel \"effect on the index (high - low)\"\n"
           "set grid ytics\nset xzeroaxis\nplot \"plackett_burman_effects.dat\" u 1:3:xtic(2) w boxes "
           "t \"effect (alpha " +
               num9(plan.alpha) + ")\"\n"});
      break;
    }
    case Method::steepest_ascent: {
      std::ostringstream d;
      d << "# step R_C R_L\n";
      for (const auto& s : r.result["steps"])
        d << s["step"].get<int>() << " " << num9(s["R_C"].get<double>()) << " "
          << num9(s["R_L"].get<double>()) << "\n";
      write_text_atomically(dir / "steepest_ascent.dat", d.str());
      const auto& f = r.result["fits"];
      std::string s = "set xlabel \"step order x\"\nset ylabel \"correlation coefficient\"\nset key bottom center\nset grid\n";
      s += "set xrange [1:" + std::to_string(plan.steps) + "]\n";
      s += "qc(x)=" + poly_expr(f["R_C"]["quadratic"]["coefficients_from_constant"]) + "\n";
      s += "cc(x)=" + poly_expr(f["R_C"]["cubic"]["coefficients_from_constant"]) + "\n";
      s += "ql(x)=" + poly_expr(f["R_L"]["quadratic"]["coefficients_from_constant"]) + "\n";
      s += "cl(x)=" + poly_expr(f["R_L"]["cubic"]["coefficients_from_constant"]) + "\n";
      if (r.optimum_step)
        s += "set arrow from " + num9(*r.optimum_step) + ", graph 0 to " + num9(*r.optimum_step) +
             ", graph 1 nohead dt 2\n";
      s += "plot \"steepest_ascent.dat\" u 1:2 w p pt 7 t \"R_C\", \"\" u 1:3 w p pt 5 t \"R_L\", qc(x) t \"R_C quadratic\", "
           "cc(x) dt 2 t \"R_C cubic\", ql(x) t \"R_L quadratic\", cl(x) dt 2 t \"R_L cubic\"\n";
      plots.push_back({"steepest_ascent", s});
      break;
    }
    case Method::bobyqa: {
      std::ostringstream d;
      d << "# call index best\n";
      for (const auto& t : r.result["trace"])
        d << t["call"].get<int>() << " " << num9(t["index"].get<double>()) << " "
          << num9(t["best"].get<double>()) << "\n";
      write_text_atomically(dir / "bobyqa.dat", d.str());
      plots.push_back(
          {"bobyqa",
           "set xlabel \"evaluation\"\nset ylabel " +
               gnuplot_string(std::string("index (") + index_name(plan.index.kind) + ")") +
               "\nset key bottom right\nset grid\nplot \"bobyqa.dat\" u 1:2 w p pt 7 t \"index\", \"\" u 1:3 "
               "w l lw 2 t \"best so far\"\n"});
      break;
    }
  }
  return plots;
}

}  // namespace

fs::path gnuplot_on_path() { return find_program("gnuplot"); }

std::vector<std::string> write_report(const Evaluator& ev, const MethodResult& r, const fs::path& gnuplot) {
  const Plan& plan = ev.plan();
  fs::create_directories(plan.output);
  write_text_atomically(plan.output / "results.csv", evaluations_csv(ev));
  if (plan.method == Method::steepest_ascent) {
    // The paper's Table 5 columns, one row per step.
    std::ostringstream t;
    t << "step";
    for (const auto& p : plan.params) t << "," << p.name;
    t << ",F_C,R_C,F_L,R_L\n";
    for (const auto& s : r.result["steps"]) {
      t << s["step"].get<int>();
      for (const auto& p : plan.params) t << "," << num9(s["params"][p.name].get<double>());
      t << "," << num9(s["F_C"].get<double>()) << "," << num9(s["R_C"].get<double>()) << ","
        << num9(s["F_L"].get<double>()) << "," << num9(s["R_L"].get<double>()) << "\n";
    }
    write_text_atomically(plan.output / "table5.csv", t.str());
  }
  const fs::path dir = plan.output / "plots";
  fs::create_directories(dir);
  const auto plots = plots_for(ev, r, dir);
  if (gnuplot.empty()) return {};
  std::string gp;
  for (const auto& p : plots)
    gp += "reset\nset terminal pngcairo size 900,600 noenhanced\nset output " +
          gnuplot_string(p.name + ".png.part") + "\n" + p.script + "unset output\n";
  write_text_atomically(dir / "plots.gp", gp);
  try {
    support::run_gnuplot(gnuplot, dir, "plots.gp", "gnuplot.log");
  } catch (const support::GnuplotError&) {
    // gnuplot's own words are in gnuplot.log beside the script, where the message points.
    throw StageError("calibrate", "gnuplot failed on " + (dir / "plots.gp").string() + " (see " +
                                      (dir / "gnuplot.log").string() + ")");
  }
  std::vector<std::string> out;
  for (const auto& p : plots) {
    fs::rename(dir / (p.name + ".png.part"), dir / (p.name + ".png"));
    out.push_back("plots/" + p.name + ".png");
  }
  return out;
}

}  // namespace plantdem::calibration
