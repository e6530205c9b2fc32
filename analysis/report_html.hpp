#pragma once
// The HTML report of `plantdem compare`: index.html with the metrics and the verdict, and PNG plots
// drawn by gnuplot (overlay, residual, error by phase and condition).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "analysis/compare.hpp"

namespace plantdem::analysis {

/// gnuplot on PATH. Throws InputError("--report", ...) with the fix when it is missing, so the verb can
/// refuse before doing any work.
std::filesystem::path find_gnuplot();

struct ReportInputs {
  std::vector<std::string> runs, measured;  ///< as given on the command line
};

/// Writes `dir`/index.html and its plots. Everything is built in a temporary folder beside `dir`
/// and renamed into place when complete; an earlier report at `dir` is replaced only then.
/// Throws StageError when gnuplot fails (with its message), InputError for an unusable `dir`.
void write_compare_report(const std::filesystem::path& dir, const CompareResult& result,
                          const ReportInputs& inputs, const std::filesystem::path& gnuplot);

/// Builds a folder atomically: build(tmp) fills a fresh temporary folder beside `dir`, which then
/// replaces `dir`. On any exception the temporary folder is removed and `dir` is left as it was.
void write_directory_atomically(const std::filesystem::path& dir,
                                const std::function<void(const std::filesystem::path& tmp)>& build);

}  // namespace plantdem::analysis
