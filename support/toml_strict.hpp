#pragma once
// Strict reading of a TOML input file (scenarios, recipes, calibration plans): every key is asked for
// by name, a key nobody asked for is an error, and a wrong type or a missing table names the file
// and the key.
//
// Rationale.
// - A misspelt key silently ignored is a wrong simulation: each table remembers the keys it was
//   asked for, so the rest can be reported as unknown.
// - Each file format keeps its own words: the getters take the problem text (and fix) a format uses for
//   a wrong type, and a table names a key's place by its key path ("run.toml: simulation.skin"), by its
//   line ("recipe.toml:12") or by its line, table and key ("plan.toml:7 [method] steps"). The errors are
//   InputError (where, problem, fix).
// - A value copied in from another file (a library's [vary] value put into its base recipe) has lost
//   its source region: the table can be given the places of such keys, and errors about them name the
//   other file's line.
// - Values a format reads element by element (vectors, index lists) come as the checked toml::array,
//   so the format words an element's problem itself.
#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace plantdem::support {

/// How an error names the place of a key.
enum class TomlPlace {
  key_path,  ///< "FILE: path.key"
  line,      ///< "FILE:LINE" of the key's value (the file alone when toml++ knows no line)
  /// "FILE:LINE [path] key", LINE of the key's value or, for an absent key, of the table ("FILE [path] key"
  /// when toml++ knows no line); the table itself is "FILE:LINE [path]".
  line_table_key,
};

/// One TOML table being read.
class TomlTable {
 public:
  /// `path`: the table's dotted path from the root ("" for the root, "geometries[2]" for an element).
  TomlTable(const toml::table& t, std::string path, std::string file, TomlPlace place = TomlPlace::key_path);

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  /// "path.key", or "key" at the root.
  std::string dotted(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  /// Where an error about `key` points (the table itself for an empty key).
  std::string where(const std::string& key) const;
  /// Where an error about node `n` at `dotted_path` points (a place given by set_places first).
  std::string where_node(const std::string& dotted_path, const toml::node* n) const;
  /// Places that replace the node's own, by dotted path from the root ("corm.scan" -> "lib.toml:7");
  /// the map must outlive this table and the tables read from it, which share it.
  void set_places(const std::map<std::string, std::string>* places) { places_ = places; }
  [[noreturn]] void fail(const std::string& key, const std::string& problem,
                         const std::string& fix = "") const;

  /// Whether `key` is present; the key counts as known from now on.
  bool has(const std::string& key);
  /// The node of `key` (nullptr when absent); the key counts as known from now on.
  const toml::node* get(const std::string& key);

  // Typed values: std::nullopt when the key is absent, fail(key, problem, fix) when it holds another type.
  /// Any TOML number (an integer reads as a double).
  std::optional<double> number(const std::string& key, const std::string& problem = "is not a number",
                               const std::string& fix = "");
  /// A TOML integer, or a float with a whole value (3.0 reads as 3).
  std::optional<std::int64_t> integer(const std::string& key,
                                      const std::string& problem = "is not an integer",
                                      const std::string& fix = "");
  /// A TOML integer as written: 3.0 and true are not integers here.
  std::optional<std::int64_t> exact_integer(const std::string& key,
                                            const std::string& problem = "is not an integer",
                                            const std::string& fix = "");
  std::optional<bool> boolean(const std::string& key, const std::string& problem = "is not true or false",
                              const std::string& fix = "");
  std::optional<std::string> string(const std::string& key, const std::string& problem = "is not a string",
                                    const std::string& fix = "");
  /// An array, of exactly `size` elements unless `size` is 0; fail(key, problem, fix) otherwise.
  const toml::array* array(const std::string& key, const std::string& problem, std::size_t size = 0,
                           const std::string& fix = "");
  /// A sub-table; fail(key, problem) when `key` holds something else.
  std::optional<TomlTable> table(const std::string& key, const std::string& problem = "is not a table",
                                 const std::string& fix = "");
  /// An array of tables ([[key]] sections), empty when absent: fail(key, problem, fix) when `key` is not
  /// an array, and "PLACE: path.key[i]: is not a table" for an element that is not a table.
  std::vector<TomlTable> tables(const std::string& key, const std::string& problem, const std::string& fix);

  /// All keys of this table, in the table's order (for tables whose keys are names).
  std::vector<std::string> keys() const;
  /// The keys of this table nobody asked for, in the table's order.
  std::vector<std::string> unknown_keys() const;
  /// The keys asked for so far, sorted (for a "known keys here" hint).
  const std::set<std::string>& known_keys() const { return used_; }
  /// Throws fail(first unknown key, problem, fix) when a key nobody asked for is present.
  void finish(const std::string& problem, const std::string& fix) const;

 private:
  /// Where an error about `key` of the table at `table_path` points (the table itself for an empty key;
  /// a place given by set_places first); `n` gives the line.
  std::string where_node(const std::string& table_path, const std::string& key, const toml::node* n) const;

  const toml::table* t_;
  std::string path_, file_;
  TomlPlace place_;
  const std::map<std::string, std::string>* places_ = nullptr;
  std::set<std::string> used_;
};

/// Parses TOML text; a syntax error throws InputError("FILE:LINE", problem_prefix + toml++'s
/// description, fix). `file` names the source in errors and in the nodes' source regions.
toml::table parse_toml_text(const std::string& text, const std::string& file,
                            const std::string& problem_prefix, const std::string& fix);

/// An interval a number must lie in, written as messages quote it: "(0, inf)", "[0, 1]".
struct Range {
  double lo = 0.0, hi = 0.0;
  bool lo_open = true, hi_open = true;
  /// Whether `v` lies in the interval (never for NaN). An infinite bound is no bound: (0, inf) takes
  /// every positive number, inf too, as a check `v > 0` does.
  bool contains(double v) const;
  /// "(0, inf)", "[0, 1]": the bounds as "%.6g", an infinite one as "inf".
  std::string text() const;
  /// "is V UNIT; allowed range TEXT" (no unit: "is V; allowed range TEXT").
  std::string problem(double v, const std::string& unit = "") const;
};

}  // namespace plantdem::support
