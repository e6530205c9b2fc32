#include "support/gnuplot.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <system_error>

namespace plantdem::support {

namespace fs = std::filesystem;

namespace {

std::string read_log(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& f, const std::string& text) {
  std::ofstream out(f, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(f.string() + ": write failed (check free disk space and permissions)");
}

/// A fresh folder under the system's temporary folder, removed with everything in it at scope exit.
struct TempFolder {
  fs::path path;
  TempFolder() {
    static std::atomic<unsigned> counter{0};
    path = fs::temp_directory_path() /
           ("plantdem_gnuplot_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::error_code ec;
    fs::remove_all(path, ec);
    fs::create_directories(path, ec);
    if (ec) throw std::runtime_error(path.string() + ": cannot create a temporary folder: " + ec.message());
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

}  // namespace

std::string gnuplot_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

void run_gnuplot(const fs::path& gnuplot, const fs::path& dir_in, const std::string& script,
                 const std::string& log_name) {
  const fs::path dir = fs::absolute(dir_in);  // the child changes directory before opening the log
  const fs::path log = dir / log_name;
  const pid_t pid = ::fork();
  if (pid < 0) throw GnuplotError("cannot start gnuplot (fork failed)", false, -1, "");
  if (pid == 0) {
    // Child: run in the script's folder so the script's relative names land there.
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    const std::string exe = gnuplot.string();
    char* argv[] = {const_cast<char*>(exe.c_str()), const_cast<char*>(script.c_str()), nullptr};
    ::execv(exe.c_str(), argv);
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) throw GnuplotError("lost the gnuplot process", false, -1, "");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw GnuplotError("gnuplot failed (exit " + std::to_string(code) + ")", true, code, read_log(log));
  }
}

void draw_png(const fs::path& gnuplot, const std::string& script,
              const std::vector<std::pair<std::string, std::string>>& data, const std::string& png_name,
              const std::function<void(const fs::path& drawn)>& place) {
  const TempFolder tmp;
  for (const auto& [name, text] : data) write_text(tmp.path / name, text);
  write_text(tmp.path / "plot.gp", script);
  run_gnuplot(gnuplot, tmp.path, "plot.gp");
  const fs::path drawn = tmp.path / png_name;
  std::error_code ec;
  if (!fs::is_regular_file(drawn, ec))
    throw GnuplotError("gnuplot wrote no " + png_name, true, 0, read_log(tmp.path / "gnuplot.log"));
  place(drawn);
}

}  // namespace plantdem::support
