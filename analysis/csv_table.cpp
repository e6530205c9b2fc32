#include "analysis/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

#include "solver/error.hpp"

namespace plantdem::analysis {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto p = line.find(',', start);
    out.push_back(trim(line.substr(start, p == std::string::npos ? std::string::npos : p - start)));
    if (p == std::string::npos) break;
    start = p + 1;
  }
  return out;
}

}  // namespace

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t j = 0; j < columns.size(); ++j)
    if (columns[j] == name) return j;
  std::string have;
  for (const auto& c : columns) have += (have.empty() ? "" : ", ") + c;
  throw InputError(source, "missing column '" + name + "' (columns: " + have + ")",
                   "add the column or rename it to '" + name + "'");
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const std::size_t j = column(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& r : rows) v.push_back(r[j]);
  return v;
}

CsvTable read_csv_table(const std::filesystem::path& file) {
  CsvTable t;
  t.source = file.string();
  std::ifstream in(file);
  if (!in) throw InputError(t.source, "cannot open for reading", "check the path");
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    // A UTF-8 byte order mark (spreadsheets write one) is not part of the first line's text.
    if (lineno == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    const std::string s = trim(line);
    if (s.empty()) continue;
    if (s[0] == '#') {
      const auto eq = s.find('=');
      if (eq != std::string::npos) {
        const std::string key = trim(s.substr(1, eq - 1));
        t.conditions[key] = trim(s.substr(eq + 1));
        t.condition_lines[key] = lineno;
      }
      continue;
    }
    const auto cells = split(s);
    const std::string where = t.source + ":" + std::to_string(lineno);
    if (t.columns.empty()) {
      std::set<std::string> seen;
      for (const auto& c : cells)
        if (!seen.insert(c).second)
          throw InputError(where, "column '" + c + "' appears twice in the header", "rename one of them");
      t.columns = cells;
      t.header_line = lineno;
      continue;
    }
    if (cells.size() != t.columns.size())
      throw InputError(where, "row has " + std::to_string(cells.size()) + " cells, the header has " +
                                  std::to_string(t.columns.size()),
                       "give one value per column");
    std::vector<double> row(cells.size());
    for (std::size_t j = 0; j < cells.size(); ++j) {
      const auto& c = cells[j];
      double v = 0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v))
        throw InputError(where, "column '" + t.columns[j] + "': '" + c + "' is not a finite number",
                         "fix or delete the row");
      row[j] = v;
    }
    t.rows.push_back(std::move(row));
    t.row_lines.push_back(lineno);
  }
  if (t.columns.empty() || t.rows.empty())
    throw InputError(t.source, "no data rows", "give a header row and at least one row of numbers");
  return t;
}

}  // namespace plantdem::analysis
