#pragma once
// Numeric CSV tables in the project's measured-data format: `# key = value` header lines carry
// conditions, other `#` lines are comments, then one header row of column names (units in the names)
// and one row of numbers per sample. The only place that knows this format. A UTF-8 byte order mark at
// the start of the file (spreadsheets write one) is read past, not taken for part of the first line.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace plantdem::analysis {

struct CsvTable {
  std::string source;                              ///< file path, for error messages
  std::map<std::string, std::string> conditions;   ///< from `# key = value` lines
  std::map<std::string, int> condition_lines;      ///< file line of each condition (1-based)
  int header_line = 0;                             ///< file line of the column-name row (1-based)
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;           ///< rows[i][j]: sample i, column j
  std::vector<int> row_lines;                      ///< file line number of each row (1-based)

  /// Index of a column; throws InputError naming the file and the missing column.
  std::size_t column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
};

/// Throws InputError naming the file and line for a ragged row, a non-numeric or NaN cell, an empty
/// table, or a duplicated column name.
CsvTable read_csv_table(const std::filesystem::path& file);

}  // namespace plantdem::analysis
