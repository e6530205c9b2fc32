#pragma once
// The result cache: one JSON file per finished pull of a batch, named by its key (pull/cache_key.hpp),
// so an interrupted loop resumes from the pulls already done and the same variant is never simulated
// twice.
//
// Rationale.
// - A file holds the summary scalars and the sample columns; doubles round-trip exactly (nlohmann's
//   shortest exact form; a non-finite value is written as null and read back as NaN).
// - A file that does not parse as a complete entry of this key and format is simulated again. An
//   interrupted write cannot leave one: files are written atomically, and "complete" is the last field.
// - kCacheFormat and kCacheVersion are part of every key, so a change of the format never reads an old
//   entry as a new one.
#include <filesystem>
#include <optional>
#include <string>

#include "pull/protocol.hpp"

namespace plantdem::pull {

inline constexpr const char* kCacheFormat = "plantdem-pull-result";
inline constexpr int kCacheVersion = 1;

/// The default folder of finished pulls: pulls/ inside default_bed_cache().
std::filesystem::path default_pull_cache();

/// The cache file's text of a finished pull (JSON: summary scalars and the sample columns; doubles
/// round-trip exactly) and its reading back. `spec` is the job's spec (the key already fixes it);
/// parse_result returns nullopt for a file that is not a complete cache entry of this format.
std::string result_cache_text(const PullResult& r, const std::string& key);
std::optional<PullResult> parse_result_cache(const std::string& text, const std::string& key,
                                             const PullSpec& spec);

/// The file of the pull with key `key` in the cache folder `dir`.
std::filesystem::path result_cache_file(const std::filesystem::path& dir, const std::string& key);

}  // namespace plantdem::pull
