#pragma once
// The run folder of one pull: sensors.csv in the measured-data format (docs/pull.md; read by
// analysis/compare), summary.json, and a plot of F_C and F_L against time (PNG via gnuplot).
//
// Rationale: the CSV is the contract with `plantdem compare`: `time_s` first, every column with its unit
// in the name (eta has none, soil_bonds_1 is a count), and `# key = value` conditions before the header
// (pull_speed_m_s, clamp_mode, clamp_force_N in fixed-force mode, sample_rate_Hz, plant, quick), plus the
// provenance of the bed and the quick configuration's scaling rules as `#` comment lines. The plot is
// optional: without gnuplot the run still succeeds and the summary says the plot is missing.
#include <filesystem>
#include <string>

#include "pull/protocol.hpp"

namespace plantdem::pull {

struct RunInfo {
  std::string plant;      ///< the plant model as given (file path or name)
  std::string plant_id;   ///< content fingerprint or checksum of the plant
  std::string command;    ///< command line, for provenance
};

/// The sensors CSV text.
std::string sensors_csv(const PullResult& r, const SettledBed& bed, const BinConfig& cfg, const RunInfo& info);
/// The JSON summary text (keys: F_C_N, F_L_peak_N, t_peak_s, t_detach_s, hanging_weight_N, ...).
std::string summary_json(const PullResult& r, const SettledBed& bed, const BinConfig& cfg, const RunInfo& info,
                         bool plot_written);
/// Writes sensors.csv, the plot (pull.png) and summary.json into `dir` (created); returns true when
/// the plot was written.
bool write_run(const std::filesystem::path& dir, const PullResult& r, const SettledBed& bed, const BinConfig& cfg,
               const RunInfo& info);

}  // namespace plantdem::pull
