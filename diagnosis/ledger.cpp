// The error ledger (see ledger.hpp; format in docs/diagnose.md).
#include "diagnosis/ledger.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"

namespace plantdem::diagnosis {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json entry_json(const LedgerEntry& e) {
  json eff = json::array();
  for (const auto& s : e.effects) eff.push_back({{"name", s.name}, {"params", s.params}});
  json conds = json::array();
  for (const auto& c : e.conditions)
    conds.push_back({{"label", c.label}, {"pull_speed_m_s", c.pull_speed}, {"rmse_N", c.rmse}, {"noise_N", c.noise}});
  return {{"version", e.version},   {"model", e.model},       {"model_sha256", e.model_sha256},
          {"parent", e.parent},     {"added_effect", e.added_effect}, {"effects", eff},
          {"rmse_N", e.rmse},       {"noise_N", e.noise},     {"conditions", conds},
          {"measured", e.measured}, {"date", e.date},         {"command", e.command}};
}

LedgerEntry entry_from(const json& j, const std::string& where) {
  try {
    LedgerEntry e;
    const auto& v = j.at("version");
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1000000)
      throw InputError(where, "version is " + v.dump() + ", not a whole number from 0",
                       "restore the ledger from its last good copy, or remove the entry");
    e.version = v.get<int>();
    e.model = j.at("model").get<std::string>();
    e.model_sha256 = j.value("model_sha256", "");
    e.parent = j.value("parent", "");
    e.added_effect = j.value("added_effect", "");
    for (const auto& s : j.at("effects"))
      e.effects.push_back({s.at("name").get<std::string>(), s.at("params").get<std::map<std::string, double>>()});
    e.rmse = j.at("rmse_N").get<double>();
    e.noise = j.value("noise_N", 0.0);
    for (const auto& c : j.at("conditions"))
      e.conditions.push_back({c.at("label").get<std::string>(), c.at("pull_speed_m_s").get<double>(),
                              c.at("rmse_N").get<double>(), c.value("noise_N", 0.0)});
    e.measured = j.value("measured", std::vector<std::string>{});
    e.date = j.value("date", "");
    e.command = j.value("command", "");
    return e;
  } catch (const json::exception& ex) {
    throw InputError(where, std::string("malformed ledger entry: ") + ex.what(),
                     "restore the ledger from its last good copy, or remove the entry");
  }
}

Ledger parse(const fs::path& file, const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& ex) {  // a syntax error, or a number past double's range (406)
    throw InputError(file.string(), std::string("not JSON: ") + ex.what(), "pass a ledger written by add-effect");
  }
  const auto field = [&](const char* key) -> const json* {
    const auto it = j.is_object() ? j.find(key) : j.end();
    return it == j.end() ? nullptr : &*it;
  };
  const json* format = field("format");
  if (!format || !format->is_string() || format->get<std::string>() != kLedgerFormat)
    throw InputError(file.string(), "not a plantdem ledger (format is not \"" + std::string(kLedgerFormat) + "\")",
                     "pass the ledger.json written beside the models by add-effect");
  const json* version = field("format_version");
  if (!version || !version->is_number_integer() || version->get<long long>() != kLedgerVersion)
    throw InputError(file.string(),
                     "format_version is " + (version ? version->dump() : std::string("missing")) + ", not " +
                         std::to_string(kLedgerVersion),
                     "use the plantdem version that wrote it");
  const json* es = field("entries");
  if (!es || !es->is_array())
    throw InputError(file.string(), std::string("entries ") + (es ? "is not a list" : "is missing"),
                     "restore the ledger from its last good copy (add-effect writes \"entries\": [...])");
  Ledger l;
  l.file = file;
  for (std::size_t i = 0; i < es->size(); ++i)
    l.entries.push_back(entry_from((*es)[i], file.string() + ": entries[" + std::to_string(i) + "]"));
  return l;
}

std::string ledger_text(const Ledger& l) {
  json es = json::array();
  for (const auto& e : l.entries) es.push_back(entry_json(e));
  return json{{"format", kLedgerFormat}, {"format_version", kLedgerVersion},
              {"units", "SI: rmse and noise in N"}, {"entries", es}}
             .dump(2) +
         "\n";
}

/// Holds an exclusive flock on FILE.lock for its lifetime.
class LockFile {
 public:
  explicit LockFile(const fs::path& target) {
    const std::string p = target.string() + ".lock";
    fd_ = ::open(p.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0)
      throw InputError(p, "cannot lock the ledger", "check that its folder is writable");
  }
  ~LockFile() {
    if (fd_ >= 0) {
      ::flock(fd_, LOCK_UN);
      ::close(fd_);
    }
  }
  LockFile(const LockFile&) = delete;
  LockFile& operator=(const LockFile&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

Ledger read_ledger(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot read the ledger", "check the path (add-effect writes ledger.json)");
  std::stringstream s;
  s << in.rdbuf();
  return parse(file, s.str());
}

Ledger append_to_ledger(const fs::path& file, std::vector<LedgerEntry> entries) {
  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  LockFile lock(file);
  Ledger l;
  l.file = file;
  if (fs::exists(file, ec)) l = read_ledger(file);
  for (auto& e : entries) {
    const bool known = std::any_of(l.entries.begin(), l.entries.end(), [&](const LedgerEntry& o) {
      return o.model == e.model && !e.model_sha256.empty() && o.model_sha256 == e.model_sha256;
    });
    if (known) continue;
    e.version = l.entries.empty() ? 0 : l.entries.back().version + 1;
    l.entries.push_back(e);
  }
  write_text_atomically(file, ledger_text(l));
  return l;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

}  // namespace plantdem::diagnosis
