#pragma once
// The simulation options of the verbs that run pulls (pull, synth-bench, diagnose, add-effect): one
// declaration of each flag they share, one parser of the pull speeds, and the translation into
// pull::SimOptions and pull::PullSpec.
//
// Rationale.
// - A verb adds each flag where it lists it, so its --help keeps its order; the help text is the verb's
//   own where the flag means something different to it (a batch of fits shares the pull cache with
//   synth-bench; a pull splits its threads among the speeds), and one shared text where it does not.
// - Speeds are refused one token at a time, with the token in the message: not a number, not a
//   positive finite speed, or given twice (two runs would write the same folder or file).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "pull/protocol.hpp"
#include "pull/simulate.hpp"

namespace plantdem::tools {

/// --quick, --threads, --cache and --bed-cache as given.
struct SimFlags {
  bool quick = false;
  int threads = 0;        ///< 0: every core
  std::string cache;      ///< finished pulls; empty: pull::default_pull_cache()
  std::string bed_cache;  ///< settled soil beds; empty: pull::default_bed_cache()
};

// Help texts: a verb that runs single pulls (pull, synth-bench) or one that runs a batch of fits
// against measured curves (diagnose, add-effect).
inline constexpr const char* kQuickHelp =
    "Quick configuration: smaller trough, larger soil spheres (docs/pull.md)";
inline constexpr const char* kQuickFitHelp =
    "Simulate in the quick configuration (small bin; tests, first looks)";
inline constexpr const char* kBedCacheHelp =
    "Folder of settled soil beds (default: $PLANTDEM_CACHE or ~/.cache/plantdem/beds)";
inline constexpr const char* kBedCacheFitHelp = "Folder of settled soil beds (default: the pull's bed cache)";
inline constexpr const char* kCacheFitHelp =
    "Folder of finished pulls (default: pulls/ in the bed cache, shared with synth-bench)";
inline constexpr const char* kThreadsFitHelp = "Cores for the simulations (0: all)";

void add_quick_flag(CLI::App& cmd, SimFlags& f, const char* help);
void add_threads_option(CLI::App& cmd, SimFlags& f, const char* help);
void add_cache_option(CLI::App& cmd, SimFlags& f, const char* help);
void add_bed_cache_option(CLI::App& cmd, SimFlags& f, const char* help);

/// The bin a configuration runs in: pull::quick_bin() for --quick, else the paper's.
pull::BinConfig bin_config(bool quick);

/// The options of a pull::simulate batch: the flags, the pull cache's default, progress lines to stderr.
pull::SimOptions sim_options(const SimFlags& f);

/// The folder of settled beds: --bed-cache, or pull::default_bed_cache().
std::filesystem::path bed_cache_dir(const SimFlags& f);

/// --clamp-force: absent, the clamp closes until the petiole no longer slips (paper 3.2); given, it
/// holds that force (paper 3.3).
struct ClampFlags {
  double force = 0.0;  ///< N
  CLI::Option* option = nullptr;
  bool fixed() const { return option != nullptr && option->count() > 0; }
};

void add_clamp_force_option(CLI::App& cmd, ClampFlags& c);

/// Sets the spec's clamp mode and force from the flag (the spec's defaults when it was not given).
void apply_clamp(const ClampFlags& c, pull::PullSpec& s);

/// "0.1,0.3,0.5" -> speeds in m/s. InputError("--speed") naming the token for one that is not a number,
/// not positive and finite, above pull::kMaxPullSpeed, or repeated; and for an empty list.
std::vector<double> parse_speeds(const std::string& text);

/// A speed as folder and file names and messages show it ("%g": 0.3, 0.05).
std::string speed_label(double v);

}  // namespace plantdem::tools
