// `plantdem history LEDGER [--json F] [--plot PNG]`: every model version of a ledger (diagnosis/ledger)
// with its effects and its errors per condition, and a plot of the error falling (support/gnuplot:
// drawn in a temporary folder, the PNG renamed into place once gnuplot succeeded).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "analysis/report_html.hpp"
#include "diagnosis/ledger.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "support/gnuplot.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string ledger, json_path, plot;
};

std::string f(const char* fm, double v) { return support::format_number(fm, v); }

std::string effects_text(const diagnosis::LedgerEntry& e) {
  if (e.effects.empty()) return "-";
  std::string s;
  for (const auto& x : e.effects) s += (s.empty() ? "" : "+") + x.name;
  return s;
}

std::vector<std::string> labels_of(const diagnosis::Ledger& l) {
  std::vector<std::string> out;
  for (const auto& e : l.entries)
    for (const auto& c : e.conditions)
      if (std::find(out.begin(), out.end(), c.label) == out.end()) out.push_back(c.label);
  return out;
}

double rmse_at(const diagnosis::LedgerEntry& e, const std::string& label) {
  for (const auto& c : e.conditions)
    if (c.label == label) return c.rmse;
  return std::nan("");
}

/// The plot's data: one row per version, its RMSE, the noise and the RMSE of each condition.
std::string history_data(const diagnosis::Ledger& l, const std::vector<std::string>& labels) {
  std::ostringstream d;
  d << "# version rmse_N noise_N";
  for (const auto& s : labels) d << " \"" << s << "\"";
  d << "\n";
  for (const auto& e : l.entries) {
    d << e.version << ' ' << f("%.6g", e.rmse) << ' ' << f("%.6g", e.noise);
    for (const auto& s : labels) {
      const double v = rmse_at(e, s);
      d << ' ' << (std::isfinite(v) ? f("%.6g", v) : "NaN");
    }
    d << "\n";
  }
  return d.str();
}

void write_plot(const diagnosis::Ledger& l, const fs::path& png, const fs::path& gnuplot) {
  using support::gnuplot_string;
  const auto labels = labels_of(l);
  std::string xt;
  for (const auto& e : l.entries)
    xt += (xt.empty() ? "" : ", ") + gnuplot_string(std::to_string(e.version) + ": " + effects_text(e)) +
          " " + std::to_string(e.version);
  std::string gp = "set terminal pngcairo size 900,520 font \"DejaVu Sans,10\" noenhanced\n";
  gp += "set output \"history.png\"\n";
  gp += "set datafile missing \"NaN\"\nset grid\nset key top right\n";
  gp += "set title " + gnuplot_string("error per model version: " + l.file.filename().string()) + "\n";
  gp += "set xlabel \"model version (effects carried)\"\nset ylabel \"RMSE of the pull curves (N)\"\n";
  gp += "set xtics (" + xt + ") rotate by -20\nset yrange [0:*]\nset offsets 0.2, 0.2, 0, 0\n";
  std::string plot =
      "plot \"history.dat\" using 1:2 with linespoints lw 2.5 pt 7 lc rgb \"#cc3311\" title \"all "
      "curves\", '' using 1:3 with lines dt 2 lc rgb \"#555555\" title \"bench noise\"";
  for (std::size_t i = 0; i < labels.size(); ++i)
    plot += ", '' using 1:" + std::to_string(4 + i) + " with linespoints lw 1 pt 6 title " +
            gnuplot_string(labels[i]);
  gp += plot + "\n";
  try {
    support::draw_png(
        gnuplot, gp, {{"history.dat", history_data(l, labels)}}, "history.png", [&](const fs::path& drawn) {
          write_atomically(
              png, [&](const fs::path& t) { fs::copy_file(drawn, t, fs::copy_options::overwrite_existing); });
        });
  } catch (const support::GnuplotError& e) {
    throw StageError("history --plot", "gnuplot failed: " + e.log());
  }
}

void run(const Args& a) {
  // Neither the JSON nor the plot may replace the ledger (or each other), and both must be writable.
  check_outputs({{"LEDGER", a.ledger}}, {{"--json", a.json_path}, {"--plot", a.plot}});
  fs::path gnuplot;
  if (!a.plot.empty()) gnuplot = analysis::find_gnuplot();
  const auto l = diagnosis::read_ledger(a.ledger);
  if (l.entries.empty()) throw InputError(a.ledger, "the ledger holds no version", "run add-effect first");
  const auto labels = labels_of(l);
  std::cout << "ledger " << a.ledger << ": " << l.entries.size() << " model version(s); RMSE in N\n";
  std::string head = "  ver  model                          effects                          all      noise";
  for (const auto& s : labels) head += "  " + s;
  std::cout << head << "\n";
  for (const auto& e : l.entries) {
    char line[512];
    std::snprintf(line, sizeof line, "  %3d  %-30s %-30s %8.4g %8.3g", e.version, e.model.c_str(), effects_text(e).c_str(),
                  e.rmse, e.noise);
    std::string s = line;
    for (const auto& lb : labels) {
      const double v = rmse_at(e, lb);
      char c[64];
      std::snprintf(c, sizeof c, "  %*s", static_cast<int>(lb.size()), std::isfinite(v) ? f("%.4g", v).c_str() : "-");
      s += c;
    }
    std::cout << s << "\n";
  }
  const auto& first = l.entries.front();
  const auto& last = l.entries.back();
  if (l.entries.size() > 1 && first.rmse > 0)
    std::cout << "error fell from " << f("%.4g", first.rmse) << " N to " << f("%.4g", last.rmse) << " N ("
              << f("%+.1f", 100 * (last.rmse / first.rmse - 1)) << " %) over " << l.entries.size() - 1
              << " version(s); the bench noise is " << f("%.3g", last.noise) << " N\n";
  if (!a.plot.empty()) {
    write_plot(l, a.plot, gnuplot);
    std::cout << "plot: " << a.plot << "\n";
  }
  if (!a.json_path.empty()) {
    json es = json::array();
    for (const auto& e : l.entries) {
      json conds = json::array();
      for (const auto& c : e.conditions)
        conds.push_back({{"label", c.label}, {"pull_speed_m_s", c.pull_speed}, {"rmse_N", c.rmse}, {"noise_N", c.noise}});
      json eff = json::array();
      for (const auto& x : e.effects) eff.push_back({{"name", x.name}, {"params", x.params}});
      es.push_back({{"version", e.version}, {"model", e.model}, {"parent", e.parent}, {"added_effect", e.added_effect},
                    {"effects", eff}, {"rmse_N", e.rmse}, {"noise_N", e.noise}, {"conditions", conds}, {"date", e.date}});
    }
    write_text_atomically(a.json_path, json{{"ledger", a.ledger}, {"versions", es}}.dump(2) + "\n");
  }
}

}  // namespace

void register_history(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("history", "The error ledger: every model version's errors, and a plot of their fall");
  c->add_option("ledger", args->ledger, "Ledger file written by add-effect (ledger.json beside the models)")->required();
  c->add_option("--json", args->json_path, "Write the versions as JSON");
  c->add_option("--plot", args->plot, "Plot the error per version to this PNG (gnuplot)");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
