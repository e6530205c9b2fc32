#pragma once
// Errors that reach the user. Every bad-input error names the file (or option), the field and the fix,
// so the command line can print it as one line and exit non-zero.
//
// Rationale: the readers of this toolbox (strict TOML, raw binary state) report bad input the same way
// the engine and the pipeline do, so the error types live here, below everything that throws them;
// solver/error.hpp names them in `plantdem` for the code above.
#include <stdexcept>
#include <string>

namespace plantdem::support {

/// Bad input: a file, an option or a parameter the user can correct.
class InputError : public std::runtime_error {
 public:
  /// @param where  file path or option name ("scan.stl", "--density", "recipe.toml:12")
  /// @param problem what is wrong ("binary STL truncated: 84 bytes of 10084")
  /// @param fix     what to do about it ("re-export the scan" / "pass --units m")
  InputError(std::string where, std::string problem, std::string fix)
      : std::runtime_error(where + ": " + problem + (fix.empty() ? "" : "; " + fix)),
        where_(std::move(where)),
        problem_(std::move(problem)),
        fix_(std::move(fix)) {}
  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }
  const std::string& fix() const { return fix_; }

 private:
  std::string where_, problem_, fix_;
};

/// A processing stage could not reach its guarantee (e.g. the cleaned mesh is not closed).
class StageError : public std::runtime_error {
 public:
  StageError(std::string stage, const std::string& why)
      : std::runtime_error(stage + ": " + why), stage_(std::move(stage)) {}
  const std::string& stage() const { return stage_; }

 private:
  std::string stage_;
};

}  // namespace plantdem::support
