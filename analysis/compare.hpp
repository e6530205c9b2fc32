#pragma once
// Comparison of simulated pull runs with measured bench curves: reading both in the measured-data
// format with checked units, pairing each measured curve with the run of the same conditions, aligning
// them (analysis/metrics), metrics per curve, per condition and per phase (analysis/phases), and the
// answer to "where does the model fail", in words. Plotting and file output live in tools/.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/metrics.hpp"
#include "analysis/phases.hpp"
#include "support/recorded_series.hpp"

namespace plantdem::analysis {

// ---------------------------------------------------------------------------------------------------
// Units from column names

enum class Dimension { time, force, length, velocity, pressure, frequency, dimensionless };
const char* dimension_name(Dimension d);

/// A column or condition name split into quantity and unit: "F_L_kN" -> {"F_L", "kN", force, 1e3}.
struct NamedUnit {
  std::string quantity;  ///< name without the unit suffix
  std::string unit;      ///< as written ("" for a dimensionless name such as eta)
  Dimension dimension = Dimension::dimensionless;
  double to_si = 1.0;    ///< SI value = written value * to_si
};

/// Splits a name at its unit suffix (the longest known suffix after an underscore: N, kN, mN, s, ms,
/// m, cm, mm, m_s, mm_s, Pa, kPa, MPa, Hz, or 1 for dimensionless). Names without a suffix are
/// accepted only when they are known to be dimensionless (eta). Throws InputError(where, ...) naming
/// the column and the accepted units otherwise.
NamedUnit parse_unit_name(const std::string& name, const std::string& where);

// ---------------------------------------------------------------------------------------------------
// Recordings: one CSV of sensors, measured or simulated

// The recorded-series types live below the pull and the analysis (support/recorded_series.hpp), so the
// pull can hand over a Recording without depending on the comparison; their names stay here.
using ClampMode = support::ClampMode;
using PullCondition = support::PullCondition;
using Recording = support::Recording;

/// Reads one sensors/bench CSV. `role` ("measured", "simulated") goes into messages. Throws InputError
/// naming file:line and the fix for: unknown unit suffix, a quantity in two units, a force column in a
/// non-force unit, no time or F_L column, time not strictly increasing, NaN or empty cells, a missing
/// or non-numeric pull speed, an unknown clamp mode.
Recording load_recording(const std::filesystem::path& csv, const std::string& role);

/// Every quantity must be written in one unit across all files (a file in kN among files in N is more
/// often a mislabelled column than a deliberate choice). Throws InputError naming the odd file's header.
void check_consistent_units(const std::vector<const Recording*>& recordings);

/// The distinct conditions of `recordings`, sorted: one simulation each, whatever the repeats.
std::vector<PullCondition> conditions_of(const std::vector<Recording>& recordings);

// ---------------------------------------------------------------------------------------------------
// Comparison

struct CompareOptions {
  AlignOptions align{};          ///< max_shift used; offsets are found as below, not by baseline_samples
  double offset_window_s = 0.05; ///< s: start of the overlap where measured and simulated must agree
                                 ///< (the zero offset of the load cell is their median difference)
  PhaseOptions phases{};
  double noise_factor = 2.0;     ///< a phase fails only where its RMSE exceeds this many noise sigmas
  double min_score = 0.005;      ///< and exceeds this fraction of the channel's scale (noise-free data)
  std::vector<std::string> channels = {"F_L", "F_C"};  ///< compared where both recordings have them
};

/// Errors of one channel inside one phase window. Signs: simulated - measured.
struct PhaseError {
  Phase phase = Phase::clamping;
  double t_begin = 0.0, t_end = 0.0;  ///< s, simulated-run clock
  std::size_t samples = 0;
  double bias = 0.0;             ///< mean (sim - meas), channel unit
  double rmse = 0.0;             ///< channel unit
  double mean_measured = 0.0;    ///< mean |measured|, channel unit
  double peak_measured = 0.0, peak_simulated = 0.0;  ///< smoothed maxima in the window
  double peak_error = 0.0;       ///< relative
  double relative_bias = 0.0;    ///< bias / mean |measured|
};

struct ChannelComparison {
  std::string quantity;          ///< "F_L", "F_C"
  CurveMetrics metrics;          ///< times in the simulated-run clock; peaks of the smoothed curves
  /// Aligned curves on the measured sample times inside the overlap, in the simulated-run clock
  /// (measured time - shift), measured offset removed.
  Series measured, simulated;
  double noise = 0.0;            ///< measured noise sigma, channel unit
  double scale = 0.0;            ///< max |measured|: normaliser of errors across channels
  std::vector<PhaseError> phases;  ///< found phases only
};

struct CurveComparison {
  std::string measured_source, simulated_source;
  PullCondition condition;
  double shift = 0.0;            ///< s: measured time = simulated time + shift (from F_L, all channels)
  PhaseSegmentation phases;      ///< from the measured curves, simulated-run clock
  std::vector<ChannelComparison> channels;
  const ChannelComparison* channel(const std::string& q) const;
};

/// Aggregates over the repeats of one condition (pooled RMSE, mean of the rest).
struct ChannelSummary {
  std::string quantity;
  std::size_t curves = 0;
  double pearson_r = 0.0, rmse = 0.0, nrmse = 0.0, peak_error = 0.0, impulse_error = 0.0;
  double t_peak_measured = 0.0, t_peak_simulated = 0.0;  ///< s, simulated-run clock
  double noise = 0.0, scale = 0.0;
  std::vector<PhaseError> phases;  ///< pooled per phase; windows averaged over repeats
};

struct ConditionSummary {
  PullCondition condition;
  std::string label;
  std::vector<std::size_t> curves;  ///< indices into CompareResult::curves
  std::string simulated_source;
  std::vector<ChannelSummary> channels;
  const ChannelSummary* channel(const std::string& q) const;
};

/// One candidate answer to "where does it fail": a condition, a channel and a phase.
struct Failure {
  std::size_t condition = 0;     ///< index into CompareResult::conditions
  std::string quantity;
  Phase phase = Phase::clamping;
  double t_begin = 0.0, t_end = 0.0;  ///< s, simulated-run clock
  std::string measure;           ///< "peak", "mean" (relative) or "mean_abs" (in the channel unit)
  double error = 0.0;            ///< signed (sim - meas): relative for peak/mean, channel unit for mean_abs
  double rmse = 0.0;             ///< channel unit
  double score = 0.0;            ///< rmse / channel scale: the ranking key
  bool beyond_noise = false;     ///< rmse > noise_factor * noise
  std::string text;              ///< "breakout peak 23 % low at 0.5 m/s, 0.21-0.34 s"
};

struct CompareResult {
  std::vector<CurveComparison> curves;
  std::vector<ConditionSummary> conditions;
  std::vector<Failure> failures;          ///< worst first
  std::vector<std::string> unused_runs;   ///< simulated runs no measured curve asked for
  std::string verdict;                    ///< one line
};

/// Pairs every measured recording with the simulated one of the same condition and compares them.
/// Throws InputError naming the measured file and its condition line when no run has its condition,
/// and the second run when two runs share one condition.
CompareResult compare_recordings(const std::vector<Recording>& measured, const std::vector<Recording>& simulated,
                                 const CompareOptions& opt);

/// One measured curve against one simulated run.
CurveComparison compare_curve(const Recording& measured, const Recording& simulated, const CompareOptions& opt);

}  // namespace plantdem::analysis
