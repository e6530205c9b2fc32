#include "solver/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <random>
#include <system_error>

#include "solver/error.hpp"
#include "solver/output_paths.hpp"

namespace plantdem {

namespace fs = std::filesystem;

void write_atomically(const fs::path& target, const std::function<void(const fs::path&)>& write) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(target.string(), "output folder '" + dir.string() + "' does not exist",
                     "create it first or choose another output path");
  }
  // A temporary of a killed earlier write goes first; this one carries the writer's process id, so the
  // next write can tell a stale temporary from one a running process is still writing.
  remove_stale_temporaries(target);
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                              std::to_string(rd()));
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(target.string(), "cannot rename the finished output into place",
                     "check the folder's permissions");
  }
}

void write_text_atomically(const fs::path& target, const std::string& text) {
  write_atomically(target, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw InputError(target.string(), "write failed", "check free disk space and permissions");
  });
}

}  // namespace plantdem
