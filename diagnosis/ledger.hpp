#pragma once
// The error ledger: one JSON file beside the models (default ledger.json in the new model's folder)
// that keeps every model version add-effect wrote, with its parent, its effects and their parameters,
// and its errors against the measured curves per condition, so `plantdem history` can show the error
// falling. Format: docs/diagnose.md.
//
// Rationale: JSON (not CSV) because an entry holds nested effects and per-condition rows; one file per
// lineage folder, appended by rewriting it atomically (solver/atomic_file) under an exclusive lock
// (flock on LEDGER.lock), so a reader never sees half an entry and two concurrent add-effects cannot
// lose each other's entry.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pull/effect_hooks.hpp"

namespace plantdem::diagnosis {

inline constexpr const char* kLedgerFormat = "plantdem-ledger";
inline constexpr int kLedgerVersion = 1;

struct LedgerCondition {
  std::string label;             ///< "0.3 m/s"
  double pull_speed = 0.0;       ///< m/s
  double rmse = 0.0;             ///< N
  double noise = 0.0;            ///< N, measured noise sigma
};

struct LedgerEntry {
  int version = 0;               ///< 0, 1, 2, ... in the order appended
  std::string model;             ///< file path as given
  std::string model_sha256;      ///< of the file's content ("" when it was not readable)
  std::string parent;            ///< the model it was made from ("" for the first)
  std::string added_effect;      ///< effect added in this version ("" for the first)
  std::vector<pull::EffectSetting> effects;  ///< every effect the version carries, with parameters
  double rmse = 0.0;             ///< N, over all measured curves
  double noise = 0.0;            ///< N
  std::vector<LedgerCondition> conditions;
  std::vector<std::string> measured;  ///< bench files the errors were computed against
  std::string date;              ///< UTC, ISO 8601
  std::string command;           ///< the command line that made the entry
};

struct Ledger {
  std::filesystem::path file;
  std::vector<LedgerEntry> entries;
};

/// Reads a ledger; InputError naming the file and the entry for a file that is not one.
Ledger read_ledger(const std::filesystem::path& file);

/// Appends entries (the parent first when the ledger does not hold it yet) under the lock, rewriting the
/// file atomically. Version numbers are assigned here. Returns the ledger as written.
Ledger append_to_ledger(const std::filesystem::path& file, std::vector<LedgerEntry> entries);

/// Now, UTC, ISO 8601 ("2026-12-17T08:15:00Z").
std::string utc_now();

}  // namespace plantdem::diagnosis
