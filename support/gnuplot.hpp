#pragma once
// gnuplot as a child process: one way to run it, quote for it and place what it drew.
//
// Rationale.
// - Plots are PNGs drawn by gnuplot from a script and data files, so a report opens anywhere and its
//   plots can be redrawn by hand from the same files.
// - gnuplot runs with the script's folder as its working folder, so relative names in the script (data
//   files, `set output`) land there; its stdout and stderr go to a log file in that folder.
// - A failure (cannot start, non-zero exit, no PNG) is a GnuplotError carrying gnuplot's own words, which
//   the caller turns into its stage's error.
// - A single plot is drawn in a temporary folder that is removed afterwards; the caller places the
//   finished PNG (atomically, with its own error for an unusable target), so a reader never meets a
//   partial plot.
// The caller finds the program (PATH search) and passes its path: nothing here knows where it is.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace plantdem::support {

/// gnuplot could not be started, exited with an error, or left out a PNG it was asked for.
class GnuplotError : public std::runtime_error {
 public:
  GnuplotError(const std::string& what, bool ran, int exit_code, std::string log)
      : std::runtime_error(what), ran_(ran), exit_code_(exit_code), log_(std::move(log)) {}
  /// false when gnuplot never ran (the process could not be started or was lost): no log then.
  bool ran() const { return ran_; }
  /// gnuplot's exit status; -1 when it did not exit normally.
  int exit_code() const { return exit_code_; }
  /// What gnuplot wrote to stdout and stderr.
  const std::string& log() const { return log_; }

 private:
  bool ran_;
  int exit_code_;
  std::string log_;
};

/// A string literal for a gnuplot script: double quotes, with '"' and '\' escaped by a backslash.
std::string gnuplot_string(const std::string& s);

/// Runs `gnuplot` on the script file `script` (a name relative to `dir`) with `dir` as the working
/// folder, its stdout and stderr written to `dir`/`log_name`. Throws GnuplotError ("gnuplot failed
/// (exit N)") when it cannot be started or exits non-zero.
void run_gnuplot(const std::filesystem::path& gnuplot, const std::filesystem::path& dir,
                 const std::string& script, const std::string& log_name = "gnuplot.log");

/// Draws one PNG: the data files (name, text) and `script` are written into a fresh temporary folder,
/// gnuplot runs there, and once the PNG the script writes to `png_name` exists, `place(drawn)` is called
/// with its path to move or copy it where it belongs. The temporary folder is removed in every case.
/// Throws GnuplotError when gnuplot fails or writes no PNG, std::runtime_error when a file cannot be
/// written.
void draw_png(const std::filesystem::path& gnuplot, const std::string& script,
              const std::vector<std::pair<std::string, std::string>>& data, const std::string& png_name,
              const std::function<void(const std::filesystem::path& drawn)>& place);

}  // namespace plantdem::support
