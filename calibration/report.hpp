#pragma once
// The files of a calibration, in its output folder: results.json (the summary, also --json),
// results.csv (every evaluation, Table-5-like), table5.csv (steepest ascent: the climb's steps as the
// paper's Table 5 lists them), and plots/*.png drawn by gnuplot from plots/*.dat and plots/plots.gp:
// single_factor: R_C and R_L against each factor (paper Fig. 7A-E); plackett_burman: the effects on the
// index; steepest_ascent: R_C and R_L against the step with their quadratic and cubic fits (Fig. 7F);
// bobyqa: the index and the best index against the evaluation.
//
// Plots are optional: without gnuplot on PATH the tables and the JSON are still written, and the JSON's
// `plots` list is empty. Every file is written atomically.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/methods.hpp"

namespace plantdem::calibration {

/// gnuplot on PATH, or an empty path.
std::filesystem::path gnuplot_on_path();

/// Writes the tables and plots into plan.output; returns the plot files written (relative to it). The
/// caller adds them to the summary (`plots`) and writes results.json last.
std::vector<std::string> write_report(const Evaluator& ev, const MethodResult& r, const std::filesystem::path& gnuplot);

}  // namespace plantdem::calibration
