#include "solver/output_paths.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include "solver/error.hpp"

namespace plantdem {

namespace fs = std::filesystem;

namespace {

/// The absolute, lexically normal form of `p`, with its folder's links resolved where the folder exists.
fs::path normal_form(const fs::path& p) {
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec).lexically_normal();
  const fs::path dir = abs.parent_path();
  const fs::path real_dir = fs::weakly_canonical(dir, ec);
  return ec ? abs : real_dir / abs.filename();
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  return normal_form(a) == normal_form(b);
}

std::string shown(const NamedPath& n) { return n.option + " " + n.path.string(); }

void refuse_same(const NamedPath& out, const NamedPath& other, const char* what) {
  throw InputError(out.path.string(),
                   "the output (" + shown(out) + ") is the same file as " + what + " " + shown(other),
                   "choose another path for " + out.option);
}

/// The folder that will hold `p` must exist and take a new file: a probe file is made there and removed.
void check_folder_writable(const NamedPath& out, const fs::path& folder_of) {
  std::error_code ec;
  const fs::path dir = folder_of.empty() ? fs::path(".") : folder_of;
  if (!fs::exists(dir, ec)) {
    throw InputError(out.path.string(), "the folder of " + out.option + " ('" + dir.string() + "') does not exist",
                     "create it first or choose another path for " + out.option);
  }
  if (!fs::is_directory(dir, ec)) {
    throw InputError(out.path.string(), "'" + dir.string() + "' in the path of " + out.option + " is not a folder",
                     "choose another path for " + out.option);
  }
  const fs::path probe = dir / (".plantdem-write-probe." + std::to_string(::getpid()));
  {
    std::ofstream f(probe, std::ios::binary);
    if (!f) {
      throw InputError(out.path.string(), "the folder '" + dir.string() + "' of " + out.option + " is not writable",
                       "check its permissions or choose another path for " + out.option);
    }
  }
  fs::remove(probe, ec);
}

}  // namespace

void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& file_outputs,
                   const std::vector<NamedPath>& dir_outputs) {
  std::vector<const NamedPath*> outs;
  for (const auto& o : file_outputs)
    if (!o.path.empty()) outs.push_back(&o);
  for (const auto& o : dir_outputs)
    if (!o.path.empty()) outs.push_back(&o);
  for (const NamedPath* o : outs) {
    for (const auto& in : inputs)
      if (!in.path.empty() && same_file(o->path, in.path)) refuse_same(*o, in, "the input");
  }
  for (std::size_t i = 0; i < outs.size(); ++i)
    for (std::size_t j = i + 1; j < outs.size(); ++j)
      if (same_file(outs[i]->path, outs[j]->path)) refuse_same(*outs[j], *outs[i], "the output");
  std::error_code ec;
  for (const auto& o : file_outputs) {
    if (o.path.empty()) continue;
    if (fs::is_directory(o.path, ec)) {
      throw InputError(o.path.string(), o.option + " names a folder, where a file is written",
                       "give a file name for " + o.option);
    }
    check_folder_writable(o, normal_form(o.path).parent_path());
  }
  for (const auto& o : dir_outputs) {
    if (o.path.empty()) continue;
    if (fs::exists(o.path, ec) && !fs::is_directory(o.path, ec)) {
      throw InputError(o.path.string(), o.option + " names a file, where a run folder is written",
                       "give a folder path for " + o.option);
    }
    if (fs::is_directory(o.path, ec)) {
      check_folder_writable(o, o.path);
      continue;
    }
    // A run folder is made with its missing parents: the nearest folder that exists must take them.
    fs::path up = normal_form(o.path).parent_path();
    while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
    check_folder_writable(o, up);
  }
}

void check_not_inputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& files) {
  for (const auto& f : files) {
    if (f.path.empty()) continue;
    for (const auto& in : inputs)
      if (!in.path.empty() && same_file(f.path, in.path)) refuse_same(f, in, "the input");
  }
}

std::vector<NamedPath> files_in(const NamedPath& folder, const std::vector<std::string>& names) {
  std::vector<NamedPath> out;
  if (folder.path.empty()) return out;
  for (const auto& n : names) out.push_back({folder.option + " (" + n + " in it)", folder.path / n});
  return out;
}

void check_inputs_outside(const std::vector<NamedPath>& inputs, const NamedPath& replaced) {
  if (replaced.path.empty()) return;
  std::error_code ec;
  const fs::path folder = fs::weakly_canonical(fs::absolute(replaced.path, ec), ec);
  if (ec) return;
  for (const auto& in : inputs) {
    if (in.path.empty()) continue;
    std::error_code ic;
    const fs::path p = fs::weakly_canonical(fs::absolute(in.path, ic), ic);
    if (ic) continue;
    // Inside: the folder's components are a prefix of the input's.
    auto f = folder.begin(), q = p.begin();
    for (; f != folder.end() && q != p.end() && *f == *q; ++f, ++q) {
    }
    if (f == folder.end() || (std::next(f) == folder.end() && f->empty())) {
      throw InputError(replaced.path.string(),
                       "the folder of " + replaced.option + " is written anew as a whole, and it holds the input " +
                           shown(in),
                       "choose a folder for " + replaced.option + " that holds none of the inputs");
    }
  }
}

bool exists_or_why(const fs::path& p, std::string& why) {
  std::error_code ec;
  const bool found = fs::exists(p, ec);
  why = found || !ec ? std::string() : ec.message();
  return found;
}

int remove_stale_temporaries(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".tmp";
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    bool stale = false;
    if (rest[0] == '.') {
      // ".tmp.PID.N": stale once process PID has gone (kill(pid, 0) answers ESRCH).
      const std::size_t dot = rest.find('.', 1);
      const std::string pid_text = rest.substr(1, dot == std::string::npos ? std::string::npos : dot - 1);
      if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
      const long pid = std::stol(pid_text);
      stale = pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
    } else {
      // ".tmpN": the form of versions that did not record the writer; no such writer runs any more.
      stale = rest.find_first_not_of("0123456789") == std::string::npos;
    }
    std::error_code rm;
    if (stale && fs::remove(it->path(), rm)) ++removed;
  }
  return removed;
}

}  // namespace plantdem
