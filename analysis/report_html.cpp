// The compare report: plain HTML beside PNG plots drawn by gnuplot, so it opens in any browser and
// can be attached to a lab note without a server or a JavaScript bundle.
//
// gnuplot runs as a child process on data files and one script written into the report's temporary
// folder; the folder is renamed into place only once gnuplot has succeeded and every PNG exists, so a
// reader never sees a report with missing plots. Times are in the simulated run's clock (measured time
// minus the estimated shift), the clock in which repeats of one condition line up.
//
// index.html carries one small script: it counts the plots that decoded and writes the count into
// <body data-plots-loaded>, so a headless-browser check can tell that every image really loaded.
#include "analysis/report_html.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "solver/error.hpp"
#include "solver/find_program.hpp"
#include "support/format.hpp"
#include "support/gnuplot.hpp"

namespace plantdem::analysis {

namespace fs = std::filesystem;
using support::format_number;
using support::gnuplot_string;

namespace {

/// A number for the report: printf form `f`, or "NaN" (what gnuplot's `set datafile missing` reads).
std::string num(double v, const char* f = "%.3g") { return std::isfinite(v) ? format_number(f, v) : "NaN"; }

std::string pct(double v) { return format_number("%+.1f %%", 100.0 * v); }

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

void write_file(const fs::path& f, const std::string& text) {
  std::ofstream out(f, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(f.string(), "write failed", "check free disk space and permissions");
}

std::string read_file(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kPhaseColours[] = {"#e8eef8", "#fbeedd", "#fadede", "#e4f2e4", "#efe8f6"};

/// The channels present in any condition, in the compare order.
std::vector<std::string> channels_of(const CompareResult& r) {
  std::vector<std::string> out;
  for (const auto& c : r.conditions)
    for (const auto& ch : c.channels)
      if (std::find(out.begin(), out.end(), ch.quantity) == out.end()) out.push_back(ch.quantity);
  return out;
}

/// Phase bands of the first repeat of a condition, as gnuplot objects and labels.
std::string phase_bands(const PhaseSegmentation& seg, bool labels) {
  std::string s;
  int k = 1;
  for (const auto& w : seg.windows) {
    if (!w.found) continue;
    const auto i = static_cast<std::size_t>(w.phase);
    s += "set object " + std::to_string(k) + " rect from " + num(w.t_begin, "%.6g") + ", graph 0 to " +
         num(w.t_end, "%.6g") + ", graph 1 behind fillcolor rgb " + gnuplot_string(kPhaseColours[i]) +
         " fillstyle solid 1.0 noborder\n";
    if (labels)
      s += "set label " + std::to_string(k) + " " + gnuplot_string(phase_name(w.phase)) + " at " +
           num(0.5 * (w.t_begin + w.t_end), "%.6g") + ", graph " + (k % 2 ? "0.95" : "0.87") +
           " center front font \",8\"\n";
    ++k;
  }
  return s;
}

struct Plots {
  std::vector<std::string> overlay, residual, error_by_phase;  ///< PNG names
};

// ---- the plots' data files and script ----

/// One data file per channel of condition `ci`: one block per repeat (gnuplot `index`), columns t,
/// measured, simulated, measured - simulated.
void write_condition_data(const fs::path& tmp, const CompareResult& r, std::size_t ci,
                          const std::vector<std::string>& chans) {
  const auto& cond = r.conditions[ci];
  const std::string tag = "c" + std::to_string(ci);
  for (const auto& q : chans) {
    std::ostringstream d;
    d << "# condition " << cond.label << ", channel " << q << "; t_s measured simulated residual\n";
    for (std::size_t k : cond.curves) {
      const auto* ch = r.curves[k].channel(q);
      d << "# " << r.curves[k].measured_source << "\n";
      if (ch)
        for (std::size_t i = 0; i < ch->measured.t.size(); ++i)
          d << num(ch->measured.t[i], "%.6g") << ' ' << num(ch->measured.y[i], "%.6g") << ' '
            << num(ch->simulated.y[i], "%.6g") << ' ' << num(ch->measured.y[i] - ch->simulated.y[i], "%.6g")
            << '\n';
      else
        d << "NaN NaN NaN NaN\n";
      d << "\n\n";
    }
    write_file(tmp / (tag + "_" + q + ".dat"), d.str());
  }
}

/// The script of condition `ci`'s overlay (measured and simulated) or residual plot, one panel per
/// channel; its PNG name is appended to `plots`.
std::string condition_plot(const CompareResult& r, std::size_t ci, const std::vector<std::string>& chans,
                           bool resid, Plots& plots) {
  const auto& cond = r.conditions[ci];
  const auto& first = r.curves[cond.curves.front()];
  const std::string tag = "c" + std::to_string(ci);
  const std::string png = (resid ? "residual_" : "overlay_") + tag + ".png";
  (resid ? plots.residual : plots.overlay).push_back(png);
  std::string gp = "set output " + gnuplot_string(png) + "\n";
  gp += "set multiplot layout " + std::to_string(chans.size()) + ",1 title " +
        gnuplot_string(cond.label + (resid ? ": measured - simulated" : ": measured and simulated") +
                       " (phases from the first repeat)") +
        "\n";
  for (std::size_t qi = 0; qi < chans.size(); ++qi) {
    const auto& q = chans[qi];
    const auto* sum = cond.channel(q);
    gp += phase_bands(first.phases, qi == 0);
    gp +=
        "set xlabel " + gnuplot_string(qi + 1 == chans.size() ? "time, simulated run clock (s)" : "") + "\n";
    gp += "set ylabel " + gnuplot_string(q + (resid ? " residual (N)" : " (N)")) + "\n";
    const std::string dat = gnuplot_string(tag + "_" + q + ".dat");
    std::string plot = "plot ";
    for (std::size_t k = 0; k < cond.curves.size(); ++k) {
      const std::string name = fs::path(r.curves[cond.curves[k]].measured_source).filename().string();
      plot += dat + " index " + std::to_string(k) + " using 1:" + (resid ? "4" : "2") +
              " with lines lw 1 lc rgb " +
              gnuplot_string(k == 0   ? "#4477aa"
                             : k == 1 ? "#66ccee"
                                      : "#888888") +
              " title " + gnuplot_string((resid ? "residual " : "measured ") + name) + ", ";
    }
    if (resid) {
      const double band = sum ? 2.0 * sum->noise : 0.0;
      plot += num(band, "%.6g") + " with lines dt 2 lc rgb \"#555555\" title \"+-2 sigma bench noise\", " +
              num(-band, "%.6g") +
              " with lines dt 2 lc rgb \"#555555\" notitle, 0 with lines lc rgb \"#000000\" notitle";
    } else {
      plot += dat + " index 0 using 1:3 with lines lw 2.5 lc rgb \"#cc3311\" title \"simulated\"";
    }
    gp += plot + "\n";
    gp += "unset object\nunset label\n";
  }
  gp += "unset multiplot\n";
  return gp;
}

/// One data block of channel `q`'s error by phase: a row per phase, a column per condition, each
/// `value(error, summary)` in % where the phase was found and the channel has a scale, NaN elsewhere.
void phase_error_block(std::ostringstream& d, const CompareResult& r, const std::string& q,
                       double (*value)(const PhaseError&, const ChannelSummary&)) {
  d << "phase";
  for (const auto& c : r.conditions) d << " \"" << c.label << "\"";
  d << "\n";
  for (Phase p : kPhases) {
    d << phase_name(p);
    for (const auto& c : r.conditions) {
      const auto* s = c.channel(q);
      const PhaseError* e = nullptr;
      if (s)
        for (const auto& pe : s->phases)
          if (pe.phase == p) e = &pe;
      d << ' ' << (e && s->scale > 0 ? num(value(*e, *s), "%.4g") : "NaN");
    }
    d << "\n";
  }
}

double rmse_percent(const PhaseError& e, const ChannelSummary& s) { return 100.0 * e.rmse / s.scale; }

/// The breakout's peak error, the other phases' mean error, in % (of the measured peak, of the scale).
double signed_percent(const PhaseError& e, const ChannelSummary& s) {
  return e.phase == Phase::breakout ? 100.0 * e.peak_error : 100.0 * e.bias / s.scale;
}

/// Channel `q`'s error by phase and condition: the data file (RMSE block, signed block) and the script
/// of its two bar charts; its PNG name is appended to `plots`.
std::string error_by_phase_plot(const fs::path& tmp, const CompareResult& r, const std::string& q,
                                Plots& plots) {
  std::ostringstream d;
  phase_error_block(d, r, q, rmse_percent);
  d << "\n\n";
  phase_error_block(d, r, q, signed_percent);
  const std::string dat = "error_by_phase_" + q + ".dat";
  write_file(tmp / dat, d.str());
  const std::string png = "error_by_phase_" + q + ".png";
  plots.error_by_phase.push_back(png);
  const std::string ncol = std::to_string(r.conditions.size() + 1);
  std::string gp = "set terminal pngcairo size 960,720 font \"DejaVu Sans,10\" noenhanced\nset output " +
                   gnuplot_string(png) + "\n";
  gp += "set multiplot layout 2,1 title " + gnuplot_string(q + ": error by phase and condition") + "\n";
  gp +=
      "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.85 border -1\n"
      "set key outside right top\nset xlabel \"\"\nset yrange [0:*]\n";
  gp += "set ylabel " + gnuplot_string("RMSE in phase (% of peak " + q + ")") + "\n";
  gp += "plot for [i=2:" + ncol + "] " + gnuplot_string(dat) +
        " index 0 using i:xtic(1) title columnheader(i)\n";
  gp += "set yrange [*:*]\nset ylabel \"signed error, sim - meas (%)\"\n";
  gp += "set xlabel \"breakout: peak error (% of measured peak); other phases: mean error (% of peak " + q +
        ")\"\n";
  gp += "plot for [i=2:" + ncol + "] " + gnuplot_string(dat) +
        " index 1 using i:xtic(1) title columnheader(i), 0 with lines lc rgb \"#000000\" notitle\n";
  gp += "unset multiplot\nset yrange [*:*]\n";
  return gp;
}

/// Every data file and plots.gp in `tmp`; returns the PNG names the script draws.
Plots write_plot_inputs(const fs::path& tmp, const CompareResult& r) {
  Plots plots;
  const auto chans = channels_of(r);
  std::string gp;
  gp += "set terminal pngcairo size 960,";
  gp += chans.size() > 1 ? "720" : "420";
  gp += " font \"DejaVu Sans,10\" noenhanced\n";
  gp += "set datafile missing \"NaN\"\nset grid back lc rgb \"#dddddd\"\nset key top right opaque\n";
  for (std::size_t ci = 0; ci < r.conditions.size(); ++ci) {
    write_condition_data(tmp, r, ci, chans);
    for (const bool resid : {false, true}) gp += condition_plot(r, ci, chans, resid, plots);
  }
  for (const auto& q : chans) gp += error_by_phase_plot(tmp, r, q, plots);
  write_file(tmp / "plots.gp", gp);
  return plots;
}

/// gnuplot on plots.gp in the report's temporary folder (gnuplot.log beside it).
void run_gnuplot(const fs::path& gnuplot, const fs::path& dir) {
  try {
    support::run_gnuplot(gnuplot, dir, "plots.gp", "gnuplot.log");
  } catch (const support::GnuplotError& e) {
    if (!e.ran()) throw StageError("report", e.what());
    throw StageError("report", std::string(e.what()) + ": " + e.log().substr(0, 600));
  }
}

// ---- index.html, section by section ----

std::string metrics_row(const ChannelSummary* s) {
  if (!s) return "<td colspan=\"5\">-</td>";
  return "<td>" + num(s->pearson_r, "%.3f") + "</td><td>" + num(s->rmse, "%.3g") + "</td><td>" +
         num(100.0 * s->nrmse, "%.1f") + " %</td><td>" + pct(s->peak_error) + "</td><td>" +
         pct(s->impulse_error) + "</td>";
}

void html_head(std::ostringstream& h, std::size_t n_img) {
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>plantdem compare</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1000px;margin:1em auto;padding:0 1em;color:#222}"
       "table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #ccc;padding:2px "
       "6px;text-align:right}"
       "th{background:#f2f2f2}td.l,th.l{text-align:left}.verdict{font-size:1.25em;background:#fff4e0;"
       "border-left:5px solid #e08a00;padding:.5em 1em}img{max-width:100%;border:1px solid #eee}"
       "code{font-size:.9em}</style>\n</head>\n<body data-plots=\""
    << n_img << "\" data-plots-loaded=\"0\">\n";
}

/// The verdict, how to read the signs, and the largest errors.
void verdict_section(std::ostringstream& h, const CompareResult& r) {
  h << "<h1>Simulated against measured pull curves</h1>\n";
  h << "<p class=\"verdict\"><b>Where it fails:</b> " << html_escape(r.verdict) << "</p>\n";
  h << "<p>Signs are simulated - measured (\"low\": the model reads less than the bench). Times are in the "
       "simulated run's clock (measured time minus the estimated start-of-pull shift). A phase fails only "
       "where "
       "its RMSE exceeds twice the bench noise.</p>\n";
  if (!r.failures.empty()) {
    h << "<h2>Largest errors</h2>\n<ol>\n";
    for (std::size_t i = 0; i < std::min<std::size_t>(5, r.failures.size()); ++i) {
      const auto& f = r.failures[i];
      h << "<li>" << html_escape(f.text) << " (RMSE " << num(f.rmse) << ", " << num(100.0 * f.score, "%.1f")
        << " % of scale" << (f.beyond_noise ? "" : ", within noise") << ")</li>\n";
    }
    h << "</ol>\n";
  }
}

void condition_table(std::ostringstream& h, const CompareResult& r, const std::vector<std::string>& chans) {
  h << "<h2>Per condition</h2>\n<table><tr><th class=\"l\">condition</th><th>repeats</th>";
  for (const auto& q : chans)
    h << "<th>R (" << q << ")</th><th>RMSE " << q
      << " (N)</th><th>NRMSE</th><th>peak error</th><th>impulse error</th>";
  h << "</tr>\n";
  for (const auto& c : r.conditions) {
    h << "<tr><td class=\"l\">" << html_escape(c.label) << "</td><td>" << c.curves.size() << "</td>";
    for (const auto& q : chans) h << metrics_row(c.channel(q));
    h << "</tr>\n";
  }
  h << "</table>\n<p>R is Pearson's r (the paper's R_L on F_L, R_C on F_C, eqs 18-19).</p>\n";
}

/// One condition: its sources, its overlay and residual plots, and its errors by phase.
void condition_section(std::ostringstream& h, const CompareResult& r, std::size_t ci, const Plots& plots) {
  const auto& c = r.conditions[ci];
  h << "<h2>" << html_escape(c.label) << "</h2>\n<p>simulated: <code>" << html_escape(c.simulated_source)
    << "</code>; measured:";
  for (auto k : c.curves) h << " <code>" << html_escape(r.curves[k].measured_source) << "</code>";
  h << "</p>\n<p><img src=\"" << plots.overlay[ci] << "\" alt=\"overlay " << html_escape(c.label)
    << "\"></p>\n";
  h << "<p><img src=\"" << plots.residual[ci] << "\" alt=\"residual " << html_escape(c.label) << "\"></p>\n";
  h << "<table><tr><th class=\"l\">channel</th><th class=\"l\">phase</th><th>window (s)</th><th>RMSE</th>"
       "<th>mean error</th><th>relative mean</th><th>peak error</th></tr>\n";
  for (const auto& s : c.channels)
    for (const auto& e : s.phases)
      h << "<tr><td class=\"l\">" << s.quantity << "</td><td class=\"l\">" << phase_name(e.phase)
        << "</td><td>" << num(e.t_begin, "%.3f") << "-" << num(e.t_end, "%.3f") << "</td><td>" << num(e.rmse)
        << "</td><td>" << num(e.bias, "%+.3g") << "</td><td>" << pct(e.relative_bias) << "</td><td>"
        << pct(e.peak_error) << "</td></tr>\n";
  h << "</table>\n";
}

void curve_table(std::ostringstream& h, const CompareResult& r, const std::vector<std::string>& chans) {
  h << "<h2>Per curve</h2>\n<table><tr><th class=\"l\">measured</th><th class=\"l\">condition</th><th>shift "
       "(s)</th>";
  for (const auto& q : chans)
    h << "<th>offset " << q << " (N)</th><th>R (" << q << ")</th><th>RMSE " << q << "</th>";
  h << "<th class=\"l\">slip rule</th></tr>\n";
  for (const auto& cv : r.curves) {
    h << "<tr><td class=\"l\"><code>" << html_escape(fs::path(cv.measured_source).filename().string())
      << "</code></td><td class=\"l\">" << html_escape(cv.condition.label(true)) << "</td><td>"
      << num(cv.shift, "%.3f") << "</td>";
    for (const auto& q : chans) {
      const auto* ch = cv.channel(q);
      if (ch)
        h << "<td>" << num(ch->metrics.offset) << "</td><td>" << num(ch->metrics.pearson_r, "%.3f")
          << "</td><td>" << num(ch->metrics.rmse) << "</td>";
      else
        h << "<td colspan=\"3\">-</td>";
    }
    h << "<td class=\"l\">" << html_escape(cv.phases.slip_rule) << "</td></tr>\n";
  }
  h << "</table>\n";
}

/// Unused runs, the inputs as given, and the script that counts the decoded plots.
void inputs_section(std::ostringstream& h, const CompareResult& r, const ReportInputs& in) {
  if (!r.unused_runs.empty()) {
    h << "<p>Runs no measured curve asked for:";
    for (const auto& u : r.unused_runs) h << " <code>" << html_escape(u) << "</code>";
    h << "</p>\n";
  }
  h << "<h2>Inputs</h2>\n<p>runs:";
  for (const auto& s : in.runs) h << " <code>" << html_escape(s) << "</code>";
  h << "<br>measured:";
  for (const auto& s : in.measured) h << " <code>" << html_escape(s) << "</code>";
  h << "</p>\n<p>Plots drawn with gnuplot from the <code>.dat</code> files and <code>plots.gp</code> in this "
       "folder.</p>\n";
  h << "<script>\nwindow.addEventListener('load', function () {\n"
       "  var n = 0;\n  document.querySelectorAll('img').forEach(function (i) {\n"
       "    if (i.complete && i.naturalWidth > 0) n++;\n  });\n"
       "  document.body.setAttribute('data-plots-loaded', String(n));\n});\n</script>\n";
}

std::string index_html(const CompareResult& r, const ReportInputs& in, const Plots& plots) {
  const auto chans = channels_of(r);
  std::ostringstream h;
  html_head(h, plots.overlay.size() + plots.residual.size() + plots.error_by_phase.size());
  verdict_section(h, r);
  condition_table(h, r, chans);
  h << "<h2>Error by phase and condition</h2>\n";
  for (const auto& png : plots.error_by_phase)
    h << "<p><img src=\"" << png << "\" alt=\"" << png << "\"></p>\n";
  for (std::size_t ci = 0; ci < r.conditions.size(); ++ci) condition_section(h, r, ci, plots);
  curve_table(h, r, chans);
  inputs_section(h, r, in);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

fs::path find_gnuplot() {
  if (auto g = find_program("gnuplot"); !g.empty()) return g;
  throw InputError("--report", "gnuplot not found on PATH; the report's plots are drawn with it",
                   "install gnuplot (apt-get install gnuplot-nox) or leave out --report");
}

void write_directory_atomically(const fs::path& dir_in, const std::function<void(const fs::path&)>& build) {
  fs::path dir = dir_in.lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "out/" names the folder "out"
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError(dir_in.string(), "folder '" + parent.string() + "' does not exist",
                     "create it first or choose another report folder");
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError(dir_in.string(), "exists and is not a folder", "choose another report folder");
  std::random_device rd;
  const std::string stem = "." + dir.filename().string() + ".";
  const fs::path tmp = parent / (stem + "tmp" + std::to_string(rd()));
  fs::create_directory(tmp, ec);
  if (ec) throw InputError(dir_in.string(), "cannot create a folder beside it", "check the permissions");
  try {
    build(tmp);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // A folder cannot be renamed over a non-empty one: move the old report aside first, then drop it.
  fs::path old;
  if (fs::exists(dir, ec)) {
    old = parent / (stem + "old" + std::to_string(rd()));
    fs::rename(dir, old, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      throw InputError(dir_in.string(), "cannot move the earlier report aside", "check the permissions");
    }
  }
  fs::rename(tmp, dir, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, dir, ec);
    fs::remove_all(tmp, ec);
    throw InputError(dir_in.string(), "cannot rename the finished report into place",
                     "check the permissions");
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

void write_compare_report(const fs::path& dir, const CompareResult& result, const ReportInputs& inputs,
                          const fs::path& gnuplot) {
  write_directory_atomically(dir, [&](const fs::path& tmp) {
    const Plots plots = write_plot_inputs(tmp, result);
    run_gnuplot(gnuplot, tmp);
    for (const auto* list : {&plots.overlay, &plots.residual, &plots.error_by_phase})
      for (const auto& png : *list) {
        std::error_code ec;
        if (!fs::is_regular_file(tmp / png, ec) || fs::file_size(tmp / png, ec) == 0)
          throw StageError("report",
                           "gnuplot wrote no " + png + ": " + read_file(tmp / "gnuplot.log").substr(0, 600));
      }
    write_file(tmp / "index.html", index_html(result, inputs, plots));
  });
}

}  // namespace plantdem::analysis
