#include "tools/sim_options.hpp"

#include <cmath>
#include <iostream>
#include <sstream>

#include "pull/soil_bed.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::tools {

void add_quick_flag(CLI::App& cmd, SimFlags& f, const char* help) { cmd.add_flag("--quick", f.quick, help); }

void add_threads_option(CLI::App& cmd, SimFlags& f, const char* help) {
  cmd.add_option("--threads", f.threads, help);
}

void add_cache_option(CLI::App& cmd, SimFlags& f, const char* help) {
  cmd.add_option("--cache", f.cache, help);
}

void add_bed_cache_option(CLI::App& cmd, SimFlags& f, const char* help) {
  cmd.add_option("--bed-cache", f.bed_cache, help);
}

pull::BinConfig bin_config(bool quick) { return quick ? pull::quick_bin() : pull::paper_bin(); }

pull::SimOptions sim_options(const SimFlags& f) {
  pull::SimOptions so;
  so.quick = f.quick;
  so.threads = f.threads;
  so.bed_cache = f.bed_cache;
  so.cache_dir = f.cache.empty() ? pull::default_pull_cache() : std::filesystem::path(f.cache);
  so.progress = [](const std::string& s) { std::cerr << s << "\n"; };
  return so;
}

std::filesystem::path bed_cache_dir(const SimFlags& f) {
  return f.bed_cache.empty() ? pull::default_bed_cache() : std::filesystem::path(f.bed_cache);
}

void add_clamp_force_option(CLI::App& cmd, ClampFlags& c) {
  c.option =
      cmd.add_option("--clamp-force", c.force,
                     "Hold this clamp force, N (paper 3.3: 300); default: close until no slip (paper 3.2)");
}

void apply_clamp(const ClampFlags& c, pull::PullSpec& s) {
  if (!c.fixed()) return;
  s.mode = pull::ClampMode::fixed_force;
  s.clamp_force = c.force;
}

std::vector<double> parse_speeds(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double s = 0.0;
    try {
      std::size_t used = 0;
      s = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError("--speed", "'" + item + "' is not a number",
                       "give speeds in m/s, e.g. --speed 0.1,0.3,0.5");
    }
    if (!(s > 0.0) || !std::isfinite(s))
      throw InputError("--speed", "pull speed " + item + " m/s is not positive",
                       "give speeds above 0 m/s, e.g. 0.3");
    if (s > pull::kMaxPullSpeed)
      throw InputError("--speed",
                       "pull speed " + item + " m/s is above " + support::format_number("%g", pull::kMaxPullSpeed) +
                           " m/s, the fastest the simulated bench resolves (allowed range (0, " +
                           support::format_number("%g", pull::kMaxPullSpeed) + "] m/s)",
                       "give the platform's rise speed in m/s, e.g. 0.3 (paper: 0.1-0.5)");
    for (double w : v)
      if (w == s) throw InputError("--speed", "speed " + item + " m/s given twice", "give each speed once");
    v.push_back(s);
  }
  if (v.empty()) throw InputError("--speed", "no speed given", "e.g. --speed 0.1,0.3,0.5");
  return v;
}

std::string speed_label(double v) { return support::format_number("%g", v); }

}  // namespace plantdem::tools
