#pragma once
// The plantdem executable run as a user runs it, for the e2e tests: one command line through the shell,
// its exit code and what it printed on stdout and stderr.
//
// stdout and stderr are captured in files under the system's temporary folder and removed once read,
// never in a test's own folder: several tests check that a failed command left nothing there.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace plantdem::e2e {

struct CliRun {
  int code = -1;  ///< exit code; -1 when the process did not exit normally
  std::string out, err;
};

/// The whole of a file (empty when it cannot be read).
inline std::string slurp(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The exit code of a std::system status; -1 when the command did not exit normally.
inline int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

/// Runs `command` through the shell and captures its stdout and stderr.
inline CliRun run_shell(const std::string& command) {
  static int calls = 0;
  const std::string stem = "plantdem_e2e_" + std::to_string(::getpid()) + "_" + std::to_string(calls++);
  const std::filesystem::path out = std::filesystem::temp_directory_path() / (stem + ".stdout");
  const std::filesystem::path err = std::filesystem::temp_directory_path() / (stem + ".stderr");
  const int status = std::system((command + " > " + out.string() + " 2> " + err.string()).c_str());
  CliRun r{exit_code(status), slurp(out), slurp(err)};
  std::error_code ec;
  std::filesystem::remove(out, ec);
  std::filesystem::remove(err, ec);
  return r;
}

/// The plantdem command line: `prefix` first when given (environment assignments such as
/// "PLANTDEM_CACHE=DIR", or a launcher such as "mpirun -np 2"), then the executable and `args`.
inline std::string plantdem_command(const std::string& args, const std::string& prefix = "") {
  return (prefix.empty() ? "" : prefix + " ") + std::string(PLANTDEM_EXE) + " " + args;
}

/// Runs plantdem with `args` (see plantdem_command for `prefix`).
inline CliRun run_plantdem(const std::string& args, const std::string& prefix = "") {
  return run_shell(plantdem_command(args, prefix));
}

/// Runs plantdem with stdout and stderr both written to `log`, which is kept (a long run's progress,
/// shown when it fails); returns the exit code.
inline int run_plantdem_logged(const std::string& args, const std::filesystem::path& log,
                               const std::string& prefix = "") {
  return exit_code(std::system((plantdem_command(args, prefix) + " > " + log.string() + " 2>&1").c_str()));
}

/// A fresh, empty folder "plantdem_<group>_<name>_<pid>" under the system's temporary folder.
inline std::filesystem::path fresh_dir(const std::string& group, const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("plantdem_" + group + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace plantdem::e2e
