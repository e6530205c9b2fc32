// `plantdem history LEDGER [--json F] [--plot PNG]`: every model version of a ledger (diagnosis/ledger)
// with its effects and its errors per condition, and a plot of the error falling (gnuplot, run on a
// data file and a script in a temporary folder; the PNG is renamed into place once gnuplot succeeded).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "diagnosis/ledger.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "tools/commands.hpp"
#include "tools/report_compare.hpp"

namespace plantdem::tools {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string ledger, json_path, plot;
};

std::string f(const char* fm, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fm, v);
  return b;
}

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

std::string gp_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

void write_plot(const diagnosis::Ledger& l, const fs::path& png, const fs::path& gnuplot) {
  const auto labels = labels_of(l);
  const fs::path tmp = fs::temp_directory_path() / ("plantdem_history_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{tmp};
  {
    std::ofstream d(tmp / "history.dat");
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
  }
  std::string xt;
  for (const auto& e : l.entries)
    xt += (xt.empty() ? "" : ", ") + gp_string(std::to_string(e.version) + ": " + effects_text(e)) + " " +
          std::to_string(e.version);
  const fs::path out_tmp = tmp / "history.png";
  std::string gp = "set terminal pngcairo size 900,520 font \"DejaVu Sans,10\" noenhanced\n";
  gp += "set output " + gp_string(out_tmp.string()) + "\n";
  gp += "set datafile missing \"NaN\"\nset grid\nset key top right\n";
  gp += "set title " + gp_string("error per model version: " + l.file.filename().string()) + "\n";
  gp += "set xlabel \"model version (effects carried)\"\nset ylabel \"RMSE of the pull curves (N)\"\n";
  gp += "set xtics (" + xt + ") rotate by -20\nset yrange [0:*]\nset offsets 0.2, 0.2, 0, 0\n";
  std::string plot = "plot " + gp_string((tmp / "history.dat").string()) +
                     " using 1:2 with linespoints lw 2.5 pt 7 lc rgb \"#cc3311\" title \"all curves\", '' using 1:3 "
                     "with lines dt 2 lc rgb \"#555555\" title \"bench noise\"";
  for (std::size_t i = 0; i < labels.size(); ++i)
    plot += ", '' using 1:" + std::to_string(4 + i) + " with linespoints lw 1 pt 6 title " + gp_string(labels[i]);
  gp += plot + "\n";
  {
    std::ofstream s(tmp / "history.gp");
    s << gp;
  }
  const std::string cmd = "'" + gnuplot.string() + "' '" + (tmp / "history.gp").string() + "' 2> '" +
                          (tmp / "err.txt").string() + "'";
  if (std::system(cmd.c_str()) != 0 || !fs::exists(out_tmp)) {
    std::ifstream e(tmp / "err.txt");
    std::string msg((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
    throw StageError("history --plot", "gnuplot failed: " + msg);
  }
  write_atomically(png, [&](const fs::path& t) { fs::copy_file(out_tmp, t, fs::copy_options::overwrite_existing); });
}

void run(const Args& a) {
  fs::path gnuplot;
  if (!a.plot.empty()) gnuplot = find_gnuplot();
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
